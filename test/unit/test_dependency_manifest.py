"""tools/dependencies.tsv names everything the repository starts or imports, so a fresh machine gets all of it.

A green test run on a used machine cannot show a missing install step (rosrun was missing on a fresh Debian 12
while every test passed here): this test reads what the Makefile, tmux sessions, launch files, scripts, tools,
benches and tests start and fails on anything the manifest, and so tools/bootstrap.sh, lacks.
"""

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(REPO, "tools"))

import dependency_scan  # noqa: E402
import shell_commands  # noqa: E402

ROWS = dependency_scan.read_manifest()


def _names(uses):
    return sorted({(u.kind, u.name) for u in uses})


def test_every_command_module_and_ros_package_used_is_in_the_manifest():
    uses = dependency_scan.scan(REPO)
    assert len(uses) > 100, "the scanner found almost nothing: %d uses" % len(uses)
    found = {(u.kind, u.name) for u in uses}
    for expected in [
        ("command", "rosrun"),
        ("command", "tmuxinator"),
        ("ros-node", "rosbag/record"),
        ("module", "cv2"),
    ]:
        assert expected in found, "the scanner no longer sees %s %s" % expected
    lacking = dependency_scan.missing(uses, ROWS)
    assert not lacking, "used but not in tools/dependencies.tsv (add a row, then bootstrap installs it):\n" + "\n".join(
        "  %s %s  (%s)" % (u.kind, u.name, u.where) for u in lacking
    )


def test_manifest_rows_are_complete_and_unique():
    seen = set()
    for row in ROWS:
        where = "tools/dependencies.tsv:%d" % row["line"]
        assert row["kind"] in dependency_scan.KINDS, where
        assert row["scope"] in dependency_scan.SCOPES, where
        assert (row["kind"], row["name"]) not in seen, "%s: %s %s twice" % (where, row["kind"], row["name"])
        seen.add((row["kind"], row["name"]))
        assert row["used_for"].strip() and row["used_for"] != "-", where
        if row["scope"] == "core" and "-" in (row["debian12"], row["ubuntu2004"]):
            assert "built from" in row["used_for"], "%s: a core row without a package must say what builds it" % where
        if row["scope"] == "pypi":
            assert re.match(r"^[A-Za-z0-9_.-]+==[0-9][0-9.]*$", row["debian12"]), "%s: pin it: name==version" % where


def _package_xml_keys():
    root = ElementTree.parse(os.path.join(REPO, "package.xml")).getroot()
    tags = ("depend", "build_depend", "buildtool_depend", "exec_depend", "test_depend", "build_export_depend")
    return {element.text.strip() for tag in tags for element in root.iter(tag)}


def test_package_xml_names_exactly_the_manifest_rosdep_keys():
    manifest_keys = {row["rosdep"] for row in ROWS if row["rosdep"] != "-"}
    xml_keys = _package_xml_keys()
    assert sorted(manifest_keys - xml_keys) == [], "in the manifest, not in package.xml"
    assert sorted(xml_keys - manifest_keys) == [], "in package.xml, not in the manifest"


@pytest.mark.parametrize("system, column", [("debian12", "debian12"), ("ubuntu2004", "ubuntu2004")])
def test_bootstrap_installs_every_core_package_of_the_manifest(system, column):
    listed = subprocess.run(
        ["bash", os.path.join(REPO, "tools", "bootstrap.sh"), "--list", system],
        stdout=subprocess.PIPE,
        check=True,
    ).stdout.split()
    expected = {p for row in ROWS if row["scope"] == "core" and row[column] != "-" for p in row[column].split()}
    assert {p.decode() for p in listed} == expected
    assert b"rosbash" in listed or b"ros-noetic-rosbash" in listed


def test_shell_scanner_sees_commands_behind_prefixes_substitutions_and_case_patterns():
    script = """
x=$(dirname "$0")
case "$1" in
  output|--foo) continue ;;
  *) exec tmuxinator start ;;
esac
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y pkg
tool=(ip netns)
"${tool[@]}" add ns1 2>/dev/null && timeout 5 env -u A FOO=1 xvfb-run -a rosrun rviz rviz -d x.rviz
echo "(not a command)" >&2; [ -f x ] || `hostname` | wc -l
"""
    uses = shell_commands.shell_uses(script, "snippet")
    commands = [u.name for u in uses if u.kind == "command"]
    assert sorted(set(commands)) == sorted(
        ["dirname", "tmuxinator", "apt-get", "ip", "timeout", "env", "xvfb-run", "rosrun", "hostname", "wc"]
    )
    assert ("ros-node", "rviz/rviz") in _names(uses) and ("ros-package", "rviz") in _names(uses)
    assert "snippet:9" in [u.where for u in uses if u.name == "timeout"]


def test_python_and_launch_scanners_see_started_programs():
    source = """
import subprocess, numpy
from sensor_msgs.msg import Image
base = ["tmux", "-L", "sock"]
cmd = ["roslaunch", "-p", str(1), "--screen", "some_pkg", "x.launch"]
subprocess.Popen(cmd)
subprocess.check_output(base + ["list-windows"])
subprocess.run(["bash", "-c", "source x && rostopic echo /a"])
run("catkin", "build")
"""
    names = _names(dependency_scan.python_uses(source, "snippet.py"))
    for expected in [
        ("command", "tmux"),
        ("command", "roslaunch"),
        ("ros-package", "some_pkg"),
        ("command", "rostopic"),
        ("command", "catkin"),
        ("module", "numpy"),
        ("module", "sensor_msgs"),
    ]:
        assert expected in names
    launch = '<launch><node pkg="rqt_graph" type="rqt_graph" name="g"/><include file="$(find other_pkg)/a.launch"/>'
    launch += '<node pkg="perception_formation" type="stub_sim" name="s" launch-prefix="valgrind"/></launch>'
    names = _names(dependency_scan.launch_uses(launch, "x.launch"))
    assert names == [
        ("command", "valgrind"),
        ("ros-node", "rqt_graph/rqt_graph"),
        ("ros-package", "other_pkg"),
        ("ros-package", "rqt_graph"),
    ]


def test_missing_reports_a_use_the_manifest_lacks():
    uses = shell_commands.shell_uses("rosrun perception_formation mission; gnuplot -p x", "Makefile:1")
    assert [(u.kind, u.name) for u in dependency_scan.missing(uses, ROWS)] == [("command", "gnuplot")]
