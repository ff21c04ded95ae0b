#!/usr/bin/python3
"""`make bench`: runs every bench/bench_<name>.py, prints its figures, writes bench/results/latest.json.

`run_all.py NAME...` runs only those benchmarks, in that order, and merges their sections into latest.json: the
other sections stay as they were. The file is written after every section, so a run stopped half-way keeps what it
measured. `runs` in the JSON says, for every section, when and on what machine (load average at its start and end)
it was measured, since the sections of one file may come from different runs.

Each module exposes run() -> {figure: value}. Benchmarks print numbers; they never pass or fail on time. Every
micro-benchmark runs twice, quiet and with two busy processes beside it (bench/load.py), and each figure X is also
reported as X_loaded and X_loaded_ratio; a module with LOADED = False (bench_system and bench_search, which load
the machine themselves) runs once. Like every node, the benchmarks use one BLAS thread
(perception_formation.blas_threads).
"""

import datetime
import importlib.util
import json
import os
import platform
import sys
import time
import traceback

import perception_formation.blas_threads  # noqa: F401  (before numpy)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from load import busy, with_loaded  # noqa: E402


def machine():
    info = {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "processor": platform.processor(),
        "load_average_at_start": os.getloadavg()[0],
    }
    try:
        with open("/proc/cpuinfo") as handle:
            names = [line.split(":", 1)[1].strip() for line in handle if line.startswith("model name")]
        info["cpu_model"] = names[0] if names else ""
    except OSError:
        pass
    try:
        import cv2
        import numpy

        info["numpy"], info["opencv"] = numpy.__version__, cv2.__version__
    except ImportError:
        pass
    return info


def available():
    """{benchmark name: file name} of bench/bench_<name>.py."""
    return {
        name[len("bench_") : -3]: name
        for name in sorted(os.listdir(HERE))
        if name.startswith("bench_") and name.endswith(".py")
    }


def load_previous(path):
    """The committed results, each section given its own `runs` entry (files older than `runs` had one date and
    machine for all sections); {} when there is none."""
    try:
        with open(path) as handle:
            previous = json.load(handle)
    except (OSError, ValueError):
        return {}
    runs = previous.setdefault("runs", {})
    for key, value in previous.items():
        if key not in ("machine", "date", "runs") and isinstance(value, dict) and key not in runs:
            runs[key] = {"date": previous.get("date"), "machine": previous.get("machine")}
    return previous


def write(path, results):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as handle:
        json.dump(results, handle, indent=2, sort_keys=True)
    os.replace(path + ".tmp", path)


def run_one(key, file_name):
    """Figures of one benchmark module (quiet, then loaded unless LOADED = False)."""
    spec = importlib.util.spec_from_file_location("bench_" + key, os.path.join(HERE, file_name))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    figures = module.run()
    if getattr(module, "LOADED", True):
        with busy(2):
            loaded = module.run()
        figures = with_loaded(figures, loaded)
    return figures


def main(argv):
    benchmarks = available()
    wanted = argv[1:]
    unknown = [name for name in wanted if name not in benchmarks]
    if unknown:
        print("unknown benchmark(s) %s; available: %s" % (", ".join(unknown), ", ".join(benchmarks)))
        return 2
    path = os.path.join(HERE, "results", "latest.json")
    results = load_previous(path)
    results.setdefault("runs", {})
    failed = []
    for key in wanted or list(benchmarks):  # in the order asked for
        file_name = benchmarks[key]
        print("== %s" % key, flush=True)
        start, info = time.time(), machine()
        try:
            figures = run_one(key, file_name)
        except Exception:
            traceback.print_exc()
            failed.append(key)
            continue
        for figure, value in figures.items():
            print("   %-28s %s" % (figure, value))
        print("   (%.1f s)" % (time.time() - start), flush=True)
        info["load_average_at_end"] = os.getloadavg()[0]
        info["duration_s"] = round(time.time() - start, 1)
        results[key] = figures
        results["runs"][key] = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": info}
        results["machine"], results["date"] = info, results["runs"][key]["date"]  # of the newest section
        write(path, results)  # after every section: a run stopped later keeps what it measured
    print("wrote %s" % path)
    if failed:
        print("benchmarks that raised: %s" % ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
