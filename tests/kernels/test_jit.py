"""The parallel and serial twins of each kernel keep their own numba cache.

A regression test: numba names its cache after the Python function, so two njit
wrappers of one function once shared a cache file and the "parallel" kernel, loaded in
a later process, ran the serial machine code (about 3x slower, and on one core).
"""

import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    import numba
    from rotor_gym.kernels import particles as P

    x = np.random.default_rng(0).random((3, 64))
    s2 = np.full(64, 0.01)
    u = np.zeros((3, 64)); g = np.zeros((9, 64))
    first = sys.argv[1]
    if first == "serial":
        P._particles_ser(x, s2, x, x, s2, True, True, u, g)  # compiled and cached first
        P._particles_par(x, s2, x, x, s2, True, True, u, g)
    else:
        P._particles_par(x, s2, x, x, s2, True, True, u, g)  # loaded from the cache
        print("threading layer:", numba.threading_layer())
    """
)


def test_parallel_twin_runs_parallel_code_after_a_cache_load(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"), NUMBA_NUM_THREADS="2")
    for first in ("serial", "parallel"):
        proc = subprocess.run([sys.executable, "-c", SCRIPT, first], env=env, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
    # numba.threading_layer() raises unless a parallel region has actually run
    assert "threading layer:" in proc.stdout
