"""Every executable pins BLAS to one thread before numpy loads (tiny matrices: BLAS threads only spin under load)."""

import glob
import os
import subprocess
import sys

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def test_every_script_imports_blas_threads_before_the_package():
    for path in sorted(glob.glob(os.path.join(ROOT, "scripts", "*"))):
        imports = [
            line.strip()
            for line in open(path).read().splitlines()
            if line.startswith(("import perception_formation", "from perception_formation"))
        ]
        assert imports, "%s imports nothing of the package" % path
        assert imports[0].startswith("import perception_formation.blas_threads"), path


def test_blas_threads_sets_one_thread_and_keeps_an_explicit_value():
    code = (
        "import os; os.environ['MKL_NUM_THREADS'] = '3'; import perception_formation.blas_threads; "
        "print(os.environ['OPENBLAS_NUM_THREADS'], os.environ['OMP_NUM_THREADS'], os.environ['MKL_NUM_THREADS'])"
    )
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    env["PYTHONPATH"] = os.path.join(ROOT, "src")
    out = subprocess.run([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, check=True).stdout.decode()
    assert out.split() == ["1", "1", "3"]
