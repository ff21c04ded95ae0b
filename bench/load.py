"""Busy processes beside a micro-benchmark: what a node gets during a mission on a 2-core machine.

run_all.py runs every micro-benchmark twice, quiet and inside `busy(2)`, and reports each figure X also as
X_loaded and X_loaded_ratio (loaded / quiet).
"""

import contextlib
import subprocess
import sys
import time

BUSY_LOOP = "while True: pass"


@contextlib.contextmanager
def busy(count=2):
    """`count` processes spinning on a core each while the block runs; killed (by their own pid) after it."""
    procs = [subprocess.Popen([sys.executable, "-c", BUSY_LOOP]) for _ in range(count)]
    time.sleep(0.2)  # let them start spinning
    try:
        yield
    finally:
        for proc in procs:
            proc.kill()
        for proc in procs:
            proc.wait()


def with_loaded(figures, loaded):
    """figures plus X_loaded and X_loaded_ratio for every numeric figure X of both runs."""
    out = dict(figures)
    for key, value in figures.items():
        other = loaded.get(key)
        if isinstance(value, (int, float)) and isinstance(other, (int, float)) and not isinstance(value, bool):
            out[key + "_loaded"] = other
            out[key + "_loaded_ratio"] = other / value if value else float("nan")
    return out
