#!/usr/bin/python3
"""`make bench`: runs every bench/bench_<name>.py, prints its figures, writes bench/results/latest.json.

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


def main(argv):
    wanted = set(argv[1:])
    results = {"machine": machine(), "date": datetime.datetime.now().isoformat(timespec="seconds")}
    failed = []
    for name in sorted(os.listdir(HERE)):
        if not (name.startswith("bench_") and name.endswith(".py")):
            continue
        key = name[len("bench_") : -3]
        if wanted and key not in wanted:
            continue
        print("== %s" % key, flush=True)
        spec = importlib.util.spec_from_file_location("bench_" + key, os.path.join(HERE, name))
        module = importlib.util.module_from_spec(spec)
        start = time.time()
        try:
            spec.loader.exec_module(module)
            figures = module.run()
            if getattr(module, "LOADED", True):
                with busy(2):
                    loaded = module.run()
                figures = with_loaded(figures, loaded)
        except Exception:
            traceback.print_exc()
            failed.append(key)
            continue
        for figure, value in figures.items():
            print("   %-28s %s" % (figure, value))
        print("   (%.1f s)" % (time.time() - start), flush=True)
        results[key] = figures
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    path = os.path.join(HERE, "results", "latest.json")
    with open(path, "w") as handle:
        json.dump(results, handle, indent=2, sort_keys=True)
    print("wrote %s" % path)
    if failed:
        print("benchmarks that raised: %s" % ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
