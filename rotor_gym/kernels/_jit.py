"""How the kernels are compiled and spread over threads.

Every kernel is one serial numba function (`cache=True`, `nogil=True`) over a range of
target blocks; `run_blocks` splits the blocks among a few Python threads, each calling
the compiled kernel on its own range with the GIL released. A target's result does not
depend on which thread or vector lane computes it (each target's sum runs over the
sources in their order, and the blocks are fixed by the block size, a compile-time
constant), so a run gives the same bits on one thread or several.

Why not numba's `parallel=True`: a prange kernel compiled in this process and the same
kernel loaded from numba's on-disk cache gave results that differed in the last bits
(measured: 7e-15 in a velocity of order 1, at step 23 of a hover run), and the flow
amplified that into C_T differences of several percent within three revolutions. The
serial kernels give the same bits compiled or cached (tests/kernels/test_jit.py).
"""

from __future__ import annotations

import os
import threading
import time
import types
from concurrent.futures import ThreadPoolExecutor

from numba import njit

# LLVM fast-math flags of every kernel. Left out on purpose: 'reassoc' (lets the
# compiler reorder sums, so the result depends on how it vectorised them) and 'afn'
# (approximate square roots and reciprocals in vector lanes but not in scalar code).
# What is kept gives the same bits in a vector lane and in scalar code: 'contract'
# (fused multiply-add, which AVX2 and AVX-512 do in both), 'arcp' (x/y as x*(1/y), done
# alike in both) and the assumptions that no value is NaN or infinite and that the sign
# of zero does not matter.
FASTMATH = {"nnan", "ninf", "nsz", "contract", "arcp"}

# Targets per block: one AVX-512 register of float64.
BLOCK = 8

# Below this many interactions one thread is faster than handing work to others.
SERIAL_WORK = 50_000


class _KernelClock:
    """Wall time spent in run_blocks while enabled (solver/profile.py)."""

    def __init__(self):
        self.enabled = False
        self.seconds = 0.0

    def reset(self):
        self.seconds = 0.0


kernel_clock = _KernelClock()

_pool: ThreadPoolExecutor | None = None
_pool_size = 0
_lock = threading.Lock()


def kernel(fn):
    """The serial, cached, GIL-releasing compiled form of a kernel."""
    return njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")(fn)


def with_constants(fn, suffix: str, **constants):
    """A copy of fn under its own name (so numba caches it apart) that sees the given
    module-level names with other values; numba compiles them in as constants."""
    scope = dict(fn.__globals__, **constants)
    clone = types.FunctionType(fn.__code__, scope, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    clone.__qualname__ = fn.__qualname__ + suffix
    clone.__doc__ = fn.__doc__
    clone.__module__ = fn.__module__
    return clone


_CORES = os.cpu_count() or 1
_threads: int | None = None  # set_threads(n)


def set_threads(n: int | None) -> None:
    """Threads a kernel call may use in this process (None: back to the default)."""
    global _threads
    if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
        raise ValueError(f"threads must be a whole number >= 1 or None, got {n!r}")
    _threads = n


def n_threads() -> int:
    """Threads a kernel call may use: set_threads(n) if called, else NUMBA_NUM_THREADS if
    set (the environment's worker processes set it, see rotor_gym.parallel; read at every
    call), else the number of cores."""
    if _threads is not None:
        return _threads
    value = os.environ.get("NUMBA_NUM_THREADS")
    if not value:
        return _CORES
    try:
        return max(1, int(value))
    except ValueError:
        return _CORES


def _forget_pool_in_child():
    # a forked child inherits the pool object but not its threads: work handed to it
    # would never run, so the child starts a pool of its own when it needs one
    global _pool, _pool_size, _lock
    _pool = None
    _pool_size = 0
    _lock = threading.Lock()


os.register_at_fork(after_in_child=_forget_pool_in_child)


def _executor(n: int) -> ThreadPoolExecutor:
    global _pool, _pool_size
    with _lock:
        if _pool is None or _pool_size != n:
            if _pool is not None:
                _pool.shutdown(wait=False)
            _pool = ThreadPoolExecutor(max_workers=n, thread_name_prefix="rotor_gym-kernel")
            _pool_size = n
        return _pool


def run_blocks(compiled, n_items: int, work: int, *args, block: int = BLOCK, chunks_per_thread: int = 1):
    """Call compiled(*args, lo, hi) over item blocks [lo, hi) covering n_items items,
    on one thread when `work` (interactions) is small, else split among n_threads().
    With chunks_per_thread > 1 the blocks are cut into that many ranges per thread, which
    the threads take as they become free (for items of uneven cost; the result must not
    depend on the ranges, as it does not for any kernel here)."""
    t0 = time.perf_counter() if kernel_clock.enabled else 0.0
    n_blocks = (n_items + block - 1) // block
    threads = min(n_threads(), n_blocks)
    if work < SERIAL_WORK or threads <= 1:
        compiled(*args, 0, n_blocks)
    elif chunks_per_thread > 1:
        n_chunks = min(n_blocks, threads * chunks_per_thread)
        bounds = [n_blocks * k // n_chunks for k in range(n_chunks + 1)]
        pool = _executor(threads)
        futures = [pool.submit(compiled, *args, bounds[k], bounds[k + 1]) for k in range(n_chunks)]
        for f in futures:
            f.result()
    else:
        bounds = [n_blocks * k // threads for k in range(threads + 1)]
        pool = _executor(threads)
        futures = [pool.submit(compiled, *args, bounds[k], bounds[k + 1]) for k in range(1, threads)]
        compiled(*args, bounds[0], bounds[1])  # this thread takes the first share
        for f in futures:
            f.result()
    if kernel_clock.enabled:
        kernel_clock.seconds += time.perf_counter() - t0
