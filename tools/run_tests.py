#!/usr/bin/python3
"""`make test`: every test stage of the package, one summary, non-zero exit on any failure or when nothing ran.

Stages: ROS-free unit tests (pytest, test/unit), interface tests that need the built messages (pytest, test/ros),
integration tests (rostest, each test/integration/*.test with its own roscore), the same unit tests under Python 3.8
with Ubuntu 20.04's numpy/OpenCV/scipy (when a Python 3.8 is present), a Python 3.8 syntax check of every Python
file, and ruff. Run with the ROS interpreter; `make test` does.
"""

import argparse
import glob
import os
import re
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WS = os.environ.get("PF_WS", os.path.join(REPO, ".catkin_ws"))


def ros_env():
    """The environment of `source devel/setup.bash`, with the ROS interpreter first on the PATH."""
    out = subprocess.run(
        ["bash", "-c", "source %s/devel/setup.bash && env -0" % WS], check=True, stdout=subprocess.PIPE
    ).stdout
    env = dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def run(cmd, env=None, timeout=None):
    print("$ " + " ".join(cmd), flush=True)
    start = time.time()
    try:
        proc = subprocess.run(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
        output, code = proc.stdout.decode(errors="replace"), proc.returncode
    except subprocess.TimeoutExpired as err:
        output, code = (err.stdout or b"").decode(errors="replace") + "\nTIMEOUT after %ss" % timeout, 124
    sys.stdout.write(output)
    print("  (%.1f s, exit %d)" % (time.time() - start, code), flush=True)
    return code, output


def pytest_counts(output):
    """(passed, failed) from pytest's closing line."""
    tail = output.strip().splitlines()[-1] if output.strip() else ""
    passed = sum(int(n) for n in re.findall(r"(\d+) passed", tail))
    failed = sum(int(n) for n in re.findall(r"(\d+) (?:failed|error|errors)\b", tail))
    return passed, failed


def rostest_counts(output):
    tests = re.findall(r"\* TESTS: (\d+)", output)
    errors = re.findall(r"\* ERRORS: (\d+)", output)
    failures = re.findall(r"\* FAILURES: (\d+)", output)
    if not tests:
        return 0, 1
    total, bad = int(tests[-1]), int(errors[-1]) + int(failures[-1])
    return total - bad, bad


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--only",
        action="append",
        choices=["unit", "ros", "integration", "py38", "lint"],
        help="run only these stages (repeatable)",
    )
    parser.add_argument("-k", dest="pattern", help="integration: only .test files whose name contains this")
    args = parser.parse_args()
    stages = args.only or ["unit", "ros", "integration", "py38", "lint"]
    env = ros_env()
    results = []  # (stage, passed, failed, note)

    if "unit" in stages:
        code, out = run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test/unit"],
            env=dict(env, PYTHONPATH=os.path.join(REPO, "src")),
        )
        passed, failed = pytest_counts(out)
        results.append(("unit (pytest, ROS interpreter)", passed, failed or int(code not in (0,)), ""))

    if "ros" in stages:
        code, out = run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test/ros"], env=env)
        passed, failed = pytest_counts(out)
        results.append(("ros interfaces (pytest)", passed, failed or int(code != 0), ""))

    if "integration" in stages:
        for test_file in sorted(glob.glob(os.path.join(REPO, "test", "integration", "*.test"))):
            name = os.path.basename(test_file)
            if args.pattern and args.pattern not in name:
                continue
            code, out = run(["rostest", "--text", "perception_formation", name], env=env, timeout=900)
            passed, failed = rostest_counts(out)
            if code != 0 and failed == 0:
                failed = 1
            results.append(("rostest " + name, passed, failed, ""))

    if "py38" in stages:
        code, out = run(["bash", os.path.join(REPO, "tools", "setup_py38.sh")], timeout=1200)
        if code == 3:
            results.append(("python 3.8 (Ubuntu 20.04 libs)", 0, 0, "ABSENT: no Python 3.8 on this machine"))
        elif code != 0:
            results.append(("python 3.8 venv set-up", 0, 1, "could not create .venv38"))
        else:
            py38 = os.path.join(REPO, ".venv38", "bin", "python")
            files = [
                f
                for f in glob.glob(os.path.join(REPO, "**", "*.py"), recursive=True)
                if "/.catkin_ws/" not in f and "/.venv" not in f
            ]
            files += [f for f in glob.glob(os.path.join(REPO, "scripts", "*")) if os.path.isfile(f)]
            code, out = run([py38, os.path.join(REPO, "tools", "py38_syntax_check.py")] + files)
            results.append(
                ("python 3.8 syntax of %d files" % len(files), len(files) if code == 0 else 0, int(code != 0), "")
            )
            unit_env = {k: v for k, v in os.environ.items() if not k.startswith(("ROS", "PYTHON", "CMAKE"))}
            unit_env["PYTHONPATH"] = os.path.join(REPO, "src")
            unit_env["PYTHONDONTWRITEBYTECODE"] = "1"
            code, out = run([py38, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test/unit"], env=unit_env)
            passed, failed = pytest_counts(out)
            results.append(
                ("unit under python 3.8 + numpy 1.17/OpenCV 4.2/scipy 1.3", passed, failed or int(code != 0), "")
            )

    if "lint" in stages:
        ruff = os.path.join(WS, "tools-venv", "bin", "ruff")
        if not os.path.exists(ruff):
            run([sys.executable, "-m", "venv", os.path.join(WS, "tools-venv")])
            run(
                [
                    os.path.join(WS, "tools-venv", "bin", "pip"),
                    "install",
                    "-q",
                    "--disable-pip-version-check",
                    "ruff==0.8.6",
                ]
            )
        code_check, _ = run([ruff, "check", "."])
        code_format, _ = run([ruff, "format", "--check", "."])
        results.append(
            (
                "ruff check + format --check",
                int(code_check == 0) + int(code_format == 0),
                int(code_check != 0) + int(code_format != 0),
                "",
            )
        )

    print("\n==================== make test summary ====================")
    total_passed = total_failed = 0
    for stage, passed, failed, note in results:
        total_passed += passed
        total_failed += failed
        print("%-62s %4d passed %3d failed  %s" % (stage, passed, failed, note))
    if total_passed == 0:
        print("no test ran: failing")
        total_failed = max(total_failed, 1)
    print("summary: %d passed, %d failed" % (total_passed, total_failed))
    return 1 if total_failed else 0


if __name__ == "__main__":
    sys.exit(main())
