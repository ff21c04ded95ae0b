"""bench/system_run.py refuses bad options at start, naming the option, before it launches anything."""

import importlib.util
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _system_run():
    spec = importlib.util.spec_from_file_location("system_run", os.path.join(ROOT, "bench", "system_run.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "argv, option",
    [
        (["--rtf", "nan"], "--rtf"),
        (["--rtf", "-1"], "--rtf"),
        (["--uavs", "0"], "--uavs"),
        (["--sim-seconds", "inf"], "--sim-seconds"),
        (["--timeout", "0"], "--timeout"),
        (["--camera-rate", "-30"], "--camera-rate"),
        (["--rate", "0"], "--rate"),
        (["--profile", "/tmp/profiles", "--py-spy", "/nonexistent/py-spy"], "--profile"),
    ],
)
def test_a_bad_option_stops_the_run_naming_it(argv, option, capsys, monkeypatch):
    module = _system_run()
    monkeypatch.setattr(module, "measure", lambda args: pytest.fail("measured despite %r" % (argv,)))
    with pytest.raises(SystemExit) as stop:
        module.main(argv)
    assert stop.value.code == 2
    assert option in capsys.readouterr().err
