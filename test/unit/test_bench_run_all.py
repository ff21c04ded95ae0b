"""bench/run_all.py: running some benchmarks merges their sections into latest.json and keeps the others."""

import importlib.util
import json
import os

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def load_run_all():
    spec = importlib.util.spec_from_file_location("run_all", os.path.join(ROOT, "bench", "run_all.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fake_bench(tmp_path, name, figures):
    (tmp_path / ("bench_%s.py" % name)).write_text("LOADED = False\n\ndef run():\n    return %r\n" % (figures,))


def test_a_subset_merges_into_the_committed_results(tmp_path):
    run_all = load_run_all()
    run_all.HERE = str(tmp_path)
    fake_bench(tmp_path, "alpha", {"x": 1.5})
    fake_bench(tmp_path, "beta", {"y": 2.0})
    (tmp_path / "results").mkdir()
    latest = tmp_path / "results" / "latest.json"
    old_machine = {"cpu_count": 2, "load_average_at_start": 9.0}
    latest.write_text(json.dumps({"machine": old_machine, "date": "2026-01-01T00:00:00", "beta": {"y": 1.0},
                                  "search": {"s": 3.0}}))  # fmt: skip

    assert run_all.main(["run_all.py", "alpha"]) == 0
    results = json.loads(latest.read_text())
    assert results["alpha"] == {"x": 1.5}
    assert results["beta"] == {"y": 1.0}  # not run: kept as it was
    assert results["search"] == {"s": 3.0}  # a section without a module here is kept too
    assert results["runs"]["beta"] == {"date": "2026-01-01T00:00:00", "machine": old_machine}
    assert results["runs"]["search"]["date"] == "2026-01-01T00:00:00"
    alpha_run = results["runs"]["alpha"]
    assert alpha_run["date"] > "2026-01-01T00:00:00"
    assert {"load_average_at_start", "load_average_at_end", "cpu_count", "duration_s"} <= set(alpha_run["machine"])

    assert run_all.main(["run_all.py", "beta"]) == 0
    results = json.loads(latest.read_text())
    assert results["beta"] == {"y": 2.0} and results["alpha"] == {"x": 1.5}
    assert results["runs"]["beta"]["date"] > "2026-01-01T00:00:00"
    assert results["runs"]["alpha"] == alpha_run


def test_an_unknown_benchmark_is_refused_and_the_file_left_alone(tmp_path):
    run_all = load_run_all()
    run_all.HERE = str(tmp_path)
    fake_bench(tmp_path, "alpha", {"x": 1.5})
    (tmp_path / "results").mkdir()
    latest = tmp_path / "results" / "latest.json"
    latest.write_text('{"alpha": {"x": 0.5}}')
    assert run_all.main(["run_all.py", "alpah"]) == 2
    assert latest.read_text() == '{"alpha": {"x": 0.5}}'
