"""`catkin build` (catkin_tools) in a fresh workspace that contains the package builds it, as a ROS user would."""

import os
import shutil
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.mark.skipif(shutil.which("catkin") is None, reason="catkin_tools is not installed")
def test_catkin_build_in_fresh_workspace(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    os.symlink(REPO, str(src / "perception_formation"))
    os.symlink(os.path.join(REPO, "compat", "mrs_msgs"), str(src / "mrs_msgs"))
    env = {k: v for k, v in os.environ.items() if k not in ("CMAKE_PREFIX_PATH", "ROS_PACKAGE_PATH", "PYTHONPATH")}

    def run(*cmd):
        return subprocess.run(
            cmd, cwd=str(tmp_path), env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=600
        )

    assert run("catkin", "init").returncode == 0
    assert run("catkin", "config", "--cmake-args", "-DPYTHON_EXECUTABLE=/usr/bin/python3").returncode == 0
    build = run("catkin", "build", "--no-status", "--no-notify")
    assert build.returncode == 0, build.stdout.decode()[-3000:]
    devel = tmp_path / "devel"
    assert (devel / "lib" / "perception_formation" / "mission").exists()
    probe = subprocess.run(
        [
            "bash",
            "-c",
            "source devel/setup.bash && /usr/bin/python3 -c "
            "'import perception_formation.msg, mrs_msgs.srv; print(mrs_msgs.srv.ReferenceStampedSrv._md5sum)'",
        ],
        cwd=str(tmp_path),
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        timeout=60,
    )
    assert probe.stdout.decode().strip().endswith("28cdbf41a017795fe55f4fe1bc97170e"), probe.stdout.decode()


def test_executables_start_with_the_ros_interpreter():
    """The devel-space relays name the ROS interpreter, so a pyenv python3 first in PATH cannot take over."""
    devel_bin = os.path.join(
        os.environ.get("PF_WS", os.path.join(REPO, ".catkin_ws")), "devel", "lib", "perception_formation"
    )
    scripts = sorted(os.listdir(os.path.join(REPO, "scripts")))
    assert scripts
    for name in scripts:
        with open(os.path.join(devel_bin, name)) as handle:
            assert handle.readline().strip() == "#!/usr/bin/python3", name
        assert not os.access(os.path.join(REPO, "scripts", name), os.X_OK), (
            "scripts/%s is executable: rosrun would find two candidates" % name
        )
