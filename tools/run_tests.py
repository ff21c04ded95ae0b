#!/usr/bin/python3
"""`make test`: every test stage of the package, one summary, non-zero exit on any failure or when nothing ran.

Stages: ROS-free unit tests (pytest, test/unit), interface tests that need the built messages (pytest, test/ros),
integration tests (rostest, each test/integration/*.test with its own roscore), the RViz screenshot test
(tools/rviz_screenshot.py: the simulation with RViz under Xvfb; the screenshot stays in output/test/), the same
unit tests under Python 3.8 with Ubuntu 20.04's numpy/OpenCV/scipy/matplotlib (when a Python 3.8 is present), a
Python 3.8 syntax check of every Python file, and ruff; `--only acceptance` runs test/acceptance/*.test (issue
targets not met yet, listed as ABSENT in make test's summary). The summary gives passed/failed/skipped per stage;
a stage whose tests were all skipped is SKIPPED and one that cannot run here (no Python 3.8) ABSENT, never passed.
The Python 3.8 stages and ruff run beside the unit tests and the lanes (a second core; they share no process,
port or file with them); the interface tests, the rostests and the RViz test then run two at a time (`--lanes`):
the interface tests and the mission rostests first. Run with the ROS interpreter; `make test` does.
"""

import argparse
import glob
import os
import re
import subprocess
import sys
import threading
import time

import tools_venv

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


_PRINT = threading.Lock()  # two stages run at once: each command's output is printed as one block


def run(cmd, env=None, timeout=None):
    line = "$ " + " ".join(cmd)
    line = line if len(line) < 300 else line[:300] + " ... (%d arguments)" % len(cmd)
    with _PRINT:
        print(line, flush=True)
    start = time.time()
    try:
        proc = subprocess.run(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
        output, code = proc.stdout.decode(errors="replace"), proc.returncode
    except subprocess.TimeoutExpired as err:
        output, code = (err.stdout or b"").decode(errors="replace") + "\nTIMEOUT after %ss" % timeout, 124
    with _PRINT:
        print("---- output of %s" % line)
        sys.stdout.write(output)
        print("  (%.1f s, exit %d)" % (time.time() - start, code), flush=True)
    return code, output


class Stage:
    """One line of the summary. Its status says what happened: a stage where every test was skipped, or that could
    not run on this machine (ABSENT), is never shown as passed."""

    def __init__(self, name, passed=0, failed=0, skipped=0, absent=None):
        self.name, self.passed, self.failed, self.skipped, self.absent = name, passed, failed, skipped, absent

    @property
    def status(self):
        if self.absent:
            return "ABSENT"
        if self.failed:
            return "FAILED"
        if self.passed:
            return "passed"
        return "SKIPPED" if self.skipped else "NOTHING RAN"

    def line(self):
        note = " (%s)" % self.absent if self.absent else ""
        return "%-58s %4d passed %3d failed %3d skipped  %s%s" % (
            self.name,
            self.passed,
            self.failed,
            self.skipped,
            self.status,
            note,
        )


def pytest_stage(name, code, output):
    """A stage from pytest's closing line and exit code (5: nothing collected, a failure here)."""
    tail = output.strip().splitlines()[-1] if output.strip() else ""
    count = {key: sum(int(n) for n in re.findall(r"(\d+) %s\b" % key, tail)) for key in _PYTEST_KEYS}
    stage = Stage(name, count["passed"], count["failed"] + count["error"] + count["errors"], count["skipped"])
    if code != 0 and not stage.failed:
        stage.failed = 1
    return stage


_PYTEST_KEYS = ("passed", "failed", "error", "errors", "skipped")


def rostest_stage(name, code, output):
    tests = re.findall(r"\* TESTS: (\d+)", output)
    errors = re.findall(r"\* ERRORS: (\d+)", output)
    failures = re.findall(r"\* FAILURES: (\d+)", output)
    if not tests:
        return Stage(name, 0, 1)
    total, bad = int(tests[-1]), int(errors[-1]) + int(failures[-1])
    return Stage(name, total - bad, bad or int(code != 0))


def print_summary(results):
    """Print one line per stage and the closing line; 1 when anything failed or no test ran at all."""
    print("\n==================== make test summary ====================")
    for stage in results:
        print(stage.line())
    total_passed = sum(stage.passed for stage in results)
    total_failed = sum(stage.failed for stage in results)
    total_skipped = sum(stage.skipped for stage in results)
    not_run = [stage.name for stage in results if stage.status in ("SKIPPED", "ABSENT", "NOTHING RAN")]
    if not_run:
        print("stages that did not run a test: %s" % "; ".join(not_run))
    if total_passed == 0:
        print("no test ran: failing")
        total_failed = max(total_failed, 1)
    print("summary: %d passed, %d failed, %d skipped" % (total_passed, total_failed, total_skipped))
    return 1 if total_failed else 0


#: why the acceptance rostests are not part of `make test`
ACCEPTANCE_NOTE = "not part of make test: issue targets these tests assert are not met yet, see test/acceptance"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--only",
        action="append",
        choices=["unit", "ros", "integration", "rviz", "py38", "lint", "acceptance"],
        help="run only these stages (repeatable)",
    )
    parser.add_argument("-k", dest="pattern", help="integration: only .test files whose name contains this")
    parser.add_argument(
        "--lanes",
        type=int,
        default=os.environ.get("PF_TEST_LANES", str(min(2, os.cpu_count() or 1))),
        help="rostests run at once (default: 2 on a machine with 2 or more cores, or $PF_TEST_LANES)",
    )
    args = parser.parse_args()
    if args.lanes < 1:
        parser.error("--lanes (or PF_TEST_LANES) must be >= 1, got %d" % args.lanes)
    stages = args.only or ["unit", "ros", "integration", "rviz", "py38", "lint"]
    env = ros_env()
    results = {}
    # The Python 3.8 and lint stages share nothing with the unit and interface stages (no ROS, no ports, their own
    # interpreter): they run beside them on a second core. Each stage's output is printed whole when it ends.
    side = threading.Thread(target=lambda: results.update(side_stages(stages)), name="py38-and-lint", daemon=True)
    side.start()
    if "unit" in stages:
        code, out = run(
            [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "test/unit"],
            env=dict(env, PYTHONPATH=os.path.join(REPO, "src")),
        )
        results["unit"] = [pytest_stage("unit (pytest, ROS interpreter)", code, out)]

    jobs = []  # (stage key, name, command, timeout, how to read the result)
    if "ros" in stages:
        cmd = [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "test/ros"]
        jobs.append(
            ("ros", "test/ros", cmd, 1800, lambda code, out: pytest_stage("ros interfaces (pytest)", code, out))
        )
    for stage, timeout in (("integration", 900), ("acceptance", 1900)):
        if stage not in stages:
            continue
        names = [os.path.basename(f) for f in glob.glob(os.path.join(REPO, "test", stage, "*.test"))]
        for name in sorted(n for n in names if not args.pattern or args.pattern in n):
            cmd = ["rostest", "--text", "perception_formation", name]
            jobs.append(
                (stage, name, cmd, timeout, lambda code, out, name=name: rostest_stage("rostest " + name, code, out))
            )
    if "acceptance" not in stages and not args.only:
        results["acceptance"] = [Stage("acceptance (test/acceptance, `make acceptance`)", absent=ACCEPTANCE_NOTE)]
    if "rviz" in stages:
        shot = os.path.join(REPO, "output", "test", "rviz_screenshot.png")
        os.makedirs(os.path.dirname(shot), exist_ok=True)
        cmd = [sys.executable, os.path.join(REPO, "tools", "rviz_screenshot.py"), "--out", shot]
        label = "rviz screenshot under Xvfb (%s)" % os.path.relpath(shot, REPO)
        jobs.append(("rviz", "rviz", cmd, 900, lambda code, out: Stage(label, int(code == 0), int(code != 0))))
    laned = {}
    for key, name, stage in run_in_lanes(jobs, env, args.lanes):
        laned.setdefault(key, []).append((name, stage))
    side.join()
    for key, stages_of_key in laned.items():
        results[key] = [stage for _, stage in sorted(stages_of_key, key=lambda item: item[0])]

    order = ("unit", "ros", "integration", "acceptance", "rviz", "py38", "lint")
    return print_summary([stage for key in order for stage in results.get(key, ())])


def run_in_lanes(jobs, env, lanes):
    """Run the interface tests, the rostests and the RViz test, `lanes` at a time: [(stage key, name, Stage)].

    The interface tests (test/ros, mostly waiting for launches) start first, the mission rostests (the longest)
    next, the short rostests and the RViz test last. Every rostest and every launch of test/ros starts its own
    master on a free port, so two never share a graph. The mission rostests run in lockstep (the simulated clock
    waits for every camera's frame and every control tick), so what they assert in simulated time does not depend
    on the load beside them; one alone keeps about 1.5 of 2 cores busy, waiting on the lockstep."""
    pending = sorted(jobs, key=lambda job: (job[0] != "ros", not job[1].startswith("mission"), job[1]))
    done = []
    lock = threading.Lock()

    def lane():
        while True:
            with lock:
                if not pending:
                    return
                key, name, cmd, timeout, read = pending.pop(0)
                position = len(jobs) - len(pending)
            with _PRINT:
                print("[%d/%d] %s started" % (position, len(jobs), name), flush=True)
            code, out = run(cmd, env=env, timeout=timeout)
            with lock:
                done.append((key, name, read(code, out)))

    threads = [threading.Thread(target=lane, name="lane-%d" % i, daemon=True) for i in range(max(1, lanes))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return done


def side_stages(stages):
    """{"py38": [...], "lint": [...]}: the stages that need neither ROS nor the built workspace's processes. A stage
    that raises is a failed stage, never a missing one."""
    results = {}
    for key, name, stage in (("py38", "python 3.8", py38_stages), ("lint", "ruff", lint_stages)):
        if key not in stages:
            continue
        try:
            results[key] = stage()
        except Exception as err:  # noqa: BLE001 - reported as the stage's failure in the summary
            with _PRINT:
                print("%s stage could not run: %r" % (name, err), flush=True)
            results[key] = [Stage("%s (could not run: %s)" % (name, err), 0, 1)]
    return results


def lint_stages():
    ruff = tools_venv.executable("ruff")
    code_check, _ = run([ruff, "check", "."])
    code_format, _ = run([ruff, "format", "--check", "."])
    passed = int(code_check == 0) + int(code_format == 0)
    return [Stage("ruff check + format --check", passed, 2 - passed)]


def py38_stages():
    code, out = run(["bash", os.path.join(REPO, "tools", "setup_py38.sh")], timeout=1200)
    if code == 3:
        return [Stage("python 3.8 (Ubuntu 20.04 libs)", absent="no Python 3.8 on this machine")]
    if code != 0:
        return [Stage("python 3.8 venv set-up (could not create .venv38)", 0, 1)]
    py38 = os.path.join(REPO, ".venv38", "bin", "python")
    files = [
        f
        for f in glob.glob(os.path.join(REPO, "**", "*.py"), recursive=True)
        if "/.catkin_ws/" not in f and "/.venv" not in f
    ]
    files += [f for f in glob.glob(os.path.join(REPO, "scripts", "*")) if os.path.isfile(f)]
    code, out = run([py38, os.path.join(REPO, "tools", "py38_syntax_check.py")] + files)
    syntax = Stage("python 3.8 syntax of %d files" % len(files), len(files) if code == 0 else 0, int(code != 0))
    unit_env = {k: v for k, v in os.environ.items() if not k.startswith(("ROS", "PYTHON", "CMAKE"))}
    unit_env["PYTHONPATH"] = os.path.join(REPO, "src")
    unit_env["PYTHONDONTWRITEBYTECODE"] = "1"
    code, out = run([py38, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "test/unit"], env=unit_env)
    return [syntax, pytest_stage("unit, python 3.8 + Ubuntu 20.04's numpy/OpenCV/scipy/mpl", code, out)]


if __name__ == "__main__":
    sys.exit(main())
