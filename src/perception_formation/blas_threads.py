"""One BLAS thread per process: every scripts/ entry point imports this module before numpy is loaded.

The nodes multiply and invert 3x3 to 6x6 matrices. numpy's multithreaded OpenBLAS spins and yields on such tiny
problems when the cores are busy, as they are during a mission: bench_sens_fuse's update took 42x longer with two
busy processes beside it (docs/performance.md). A value already set in the environment is kept.
"""

import os

VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

for _name in VARIABLES:
    os.environ.setdefault(_name, "1")
