"""Thread limits for environment worker processes."""

from __future__ import annotations

import contextlib
import os


@contextlib.contextmanager
def worker_environment(threads_per_worker: int):
    """NUMBA_NUM_THREADS for the worker processes started inside the block (forkserver and
    spawn workers read it when they import numba); restored afterwards."""
    old = os.environ.get("NUMBA_NUM_THREADS")
    os.environ["NUMBA_NUM_THREADS"] = str(threads_per_worker)
    try:
        yield
    finally:
        if old is None:
            del os.environ["NUMBA_NUM_THREADS"]
        else:
            os.environ["NUMBA_NUM_THREADS"] = old
