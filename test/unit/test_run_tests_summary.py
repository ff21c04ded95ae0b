"""The `make test` summary is honest: a stage whose tests were all skipped, or that could not run here, is never
shown as passed, and the closing line stays 'summary: N passed, M failed, K skipped' (CI reads it)."""

import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))

import run_tests  # noqa: E402


def test_pytest_stage_counts_passed_failed_and_skipped():
    stage = run_tests.pytest_stage("unit", 0, "....s\n12 passed, 3 skipped in 1.2s\n")
    assert (stage.passed, stage.failed, stage.skipped, stage.status) == (12, 0, 3, "passed")
    stage = run_tests.pytest_stage("unit", 1, "1 failed, 2 passed, 1 error in 3.0s")
    assert (stage.passed, stage.failed, stage.status) == (2, 2, "FAILED")


def test_a_stage_where_everything_was_skipped_is_shown_as_skipped():
    stage = run_tests.pytest_stage("ros", 0, "sss\n3 skipped in 0.1s\n")
    assert stage.status == "SKIPPED"
    assert stage.line().endswith("3 skipped  SKIPPED")


def test_no_tests_collected_or_a_crash_is_a_failure():
    assert run_tests.pytest_stage("unit", 5, "no tests ran in 0.01s").status == "FAILED"
    assert run_tests.pytest_stage("unit", 2, "Interrupted: 1 error during collection").failed >= 1
    assert run_tests.rostest_stage("rostest x.test", 1, "roslaunch died").status == "FAILED"


def test_rostest_stage_reads_the_summary():
    out = "SUMMARY\n * RESULT: FAIL\n * TESTS: 4\n * ERRORS: 0\n * FAILURES: 1\n"
    stage = run_tests.rostest_stage("rostest a.test", 1, out)
    assert (stage.passed, stage.failed) == (3, 1)


def test_an_absent_stage_is_shown_as_absent_with_its_reason():
    stage = run_tests.Stage("python 3.8", absent="no Python 3.8 on this machine")
    assert stage.status == "ABSENT"
    assert re.search(r"0 passed\s+0 failed\s+0 skipped\s+ABSENT \(no Python 3.8 on this machine\)$", stage.line())


def test_summary_closing_line_and_exit_status(capsys):
    stages = [run_tests.Stage("a", 5, 0, 1), run_tests.Stage("b", 0, 0, 4), run_tests.Stage("c", absent="why")]
    assert run_tests.print_summary(stages) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out[-1] == "summary: 5 passed, 0 failed, 5 skipped"
    assert "b; c" in out[-2]
    assert run_tests.print_summary([run_tests.Stage("a", 5, 1)]) == 1
    assert run_tests.print_summary([run_tests.Stage("a", 0, 0, 3)]) == 1  # nothing ran
    assert capsys.readouterr().out.strip().splitlines()[-1] == "summary: 0 passed, 1 failed, 3 skipped"


def test_a_side_stage_that_cannot_run_is_a_failed_stage_not_a_missing_one(monkeypatch):
    """The Python 3.8 and lint stages run in a second thread: an exception there must still fail make test."""

    def broken():
        raise RuntimeError("no ruff")

    monkeypatch.setattr(run_tests, "lint_stages", broken)
    results = run_tests.side_stages(["lint"])
    (stage,) = results["lint"]
    assert stage.status == "FAILED" and "no ruff" in stage.name
    assert run_tests.print_summary([stage]) == 1


def test_lanes_run_every_job_missions_first_and_keep_a_failure(monkeypatch, capsys):
    started = []

    def fake_run(cmd, env=None, timeout=None):
        started.append(cmd[-1])
        return (1, "boom") if cmd[-1] == "b.test" else (0, "ok")

    monkeypatch.setattr(run_tests, "run", fake_run)
    read = lambda code, out: run_tests.Stage("x", int(code == 0), int(code != 0))  # noqa: E731
    jobs = [("integration", n, ["rostest", n], 10, read) for n in ("b.test", "mission_a.test", "a.test")]
    jobs.append(("ros", "test/ros", ["pytest", "test/ros"], 10, read))
    done = run_tests.run_in_lanes(jobs, env={}, lanes=1)
    assert started == ["test/ros", "mission_a.test", "a.test", "b.test"]
    assert {name: stage.status for _, name, stage in done} == {
        "test/ros": "passed",
        "mission_a.test": "passed",
        "a.test": "passed",
        "b.test": "FAILED",
    }
    started.clear()
    done = run_tests.run_in_lanes(jobs, env={}, lanes=2)
    assert sorted(started) == ["a.test", "b.test", "mission_a.test", "test/ros"] and len(done) == 4
    out = capsys.readouterr().out
    assert "[1/4] test/ros started" in out and "[2/4] mission_a.test started" in out


def test_make_test_runs_every_stage_through_the_lanes_and_keeps_the_absent_acceptance(monkeypatch, capsys):
    # the whole of main() with the commands faked: the acceptance stage (ABSENT, not run in a lane) must not be
    # mistaken for a lane's result when the lanes' results are put in order (it was, in the first CI of the lanes)
    def fake_run(cmd, env=None, timeout=None):
        if cmd[0] == "rostest":
            return 0, " * RESULT: SUCCESS\n * TESTS: 1\n * ERRORS: 0\n * FAILURES: 0\n"
        return 0, "3 passed in 0.1s"

    monkeypatch.setattr(run_tests, "run", fake_run)
    monkeypatch.setattr(run_tests, "ros_env", lambda: {})
    monkeypatch.setattr(run_tests, "py38_stages", lambda: [run_tests.Stage("python 3.8", 1)])
    monkeypatch.setattr(run_tests, "lint_stages", lambda: [run_tests.Stage("ruff", 2)])
    monkeypatch.setattr(sys, "argv", ["run_tests.py", "--lanes", "2"])
    assert run_tests.main() == 0
    out = capsys.readouterr().out
    summary = out[out.index("make test summary") :]
    assert "acceptance (test/acceptance, `make acceptance`)" in summary and "ABSENT" in summary
    assert "ros interfaces (pytest)" in summary and "rostest mission.test" in summary and "rviz screenshot" in summary
    rostests = [line.split()[1] for line in summary.splitlines() if line.startswith("rostest ")]
    assert rostests == sorted(rostests) and len(rostests) >= 10
