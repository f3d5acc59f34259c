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

`start_blocks` overlaps a kernel with the caller's own work: a first share of the blocks
runs on the worker threads while the calling thread goes on (Python and other kernels), and
the calling thread computes the rest when it needs the result (`PendingBlocks.finish`). The
share is learned from the times measured (`BlockBalance`), so it changes from call to call,
but no result depends on it: each block is the same computation on whichever thread.
"""

from __future__ import annotations

import math
import os
import threading
import time
import types
from concurrent.futures import ThreadPoolExecutor, wait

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
_in_flight = 0  # start_blocks jobs running on a worker thread: other calls stay serial meanwhile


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
    global _pool, _pool_size, _lock, _in_flight
    _pool = None
    _pool_size = 0
    _lock = threading.Lock()
    _in_flight = 0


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
    if work < SERIAL_WORK or threads <= 1 or _in_flight:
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


class BlockBalance:
    """How many of a start_blocks job's N blocks its W worker threads take, learned from the
    last jobs' times so that the workers finish when the calling thread, after its own
    work, finishes the rest: with c a worker's time per block and P the caller's time
    between start and finish, they take w = (N + P/c) W/(W + 1) of them (w/W each). Keep
    one per call site (the caller's work differs between sites)."""

    def __init__(self, smoothing: float = 0.3):
        self.smoothing = smoothing
        self.fraction = 0.5  # of the blocks, to the workers

    def worker_blocks(self, n_blocks: int) -> int:
        return min(n_blocks, max(1, int(round(self.fraction * n_blocks))))

    def update(self, n_blocks: int, worker_blocks: int, n_workers: int, worker_s: float, caller_s: float) -> None:
        """Learn from a job: the slowest worker took worker_s for its share of worker_blocks
        blocks split among n_workers."""
        if worker_blocks <= 0 or worker_s <= 0.0:
            return
        per_block = worker_s / math.ceil(worker_blocks / n_workers)
        ideal = min(1.0, (n_blocks + caller_s / per_block) * n_workers / ((n_workers + 1) * n_blocks))
        self.fraction += self.smoothing * (ideal - self.fraction)


def _timed_call(compiled, args, lo, hi):
    t0 = time.perf_counter()
    compiled(*args, lo, hi)
    return time.perf_counter() - t0


class PendingBlocks:
    """compiled(*args, lo, hi) over blocks [lo, hi), begun by start_blocks: a first share on
    the worker threads (all but the calling one of n_threads()), the rest on the calling
    thread in finish(). Until finish() returns, the outputs are being written and must not
    be read."""

    def __init__(self, compiled, args, lo: int, hi: int, balance: BlockBalance | None):
        global _in_flight
        self._compiled, self._args, self._lo, self._hi, self._balance = compiled, args, lo, hi, balance
        self._futures = []
        self._split = lo
        threads = n_threads()
        use_workers = False
        if balance is not None and threads > 1 and hi > lo:
            with _lock:  # one job at a time on the worker threads
                use_workers = not _in_flight
                _in_flight += use_workers
        if use_workers:
            split = lo + balance.worker_blocks(hi - lo)
            n_workers = min(threads - 1, split - lo)
            bounds = [lo + (split - lo) * k // n_workers for k in range(n_workers + 1)]
            try:
                pool = _executor(threads)
                for k in range(n_workers):
                    self._futures.append(pool.submit(_timed_call, compiled, args, bounds[k], bounds[k + 1]))
            except BaseException:
                wait(self._futures)
                with _lock:
                    _in_flight -= 1
                raise
            self._split = split
        self._started = time.perf_counter()
        self._done = False

    @property
    def overlapped(self) -> bool:
        """Whether worker threads run a share of the job (else finish() does it all here)."""
        return bool(self._futures)

    def finish(self) -> None:
        """Compute the blocks left to this thread and wait for the workers' (also after an
        error on the calling thread, so that no worker outlives its job)."""
        global _in_flight
        if self._done:
            return
        self._done = True
        t_call = time.perf_counter()
        try:
            if self._split < self._hi:
                self._compiled(*self._args, self._split, self._hi)
        finally:
            if self._futures:
                try:
                    wait(self._futures)
                finally:
                    with _lock:
                        _in_flight -= 1
        if kernel_clock.enabled:
            kernel_clock.seconds += time.perf_counter() - t_call
        if self._futures:
            worker_s = max(f.result() for f in self._futures)  # raises a worker's error
            self._balance.update(self._hi - self._lo, self._split - self._lo, len(self._futures), worker_s,
                                 t_call - self._started)


def start_blocks(compiled, n_items: int, *args, block: int = BLOCK, first_items: int = 0,
                 balance: BlockBalance | None = None) -> PendingBlocks:
    """Begin compiled(*args, lo, hi) over the blocks of n_items items: the blocks holding
    items 0..first_items-1 now, on this thread (their results can be read on return), the
    others begun on the worker threads when more than one thread is allowed and a balance
    is given, and finished by the returned job's finish(). On one thread everything but the
    first blocks is done in finish()."""
    n_blocks = (n_items + block - 1) // block
    first = min(n_blocks, (first_items + block - 1) // block)
    job = PendingBlocks(compiled, args, first, n_blocks, balance)
    if first:
        t0 = time.perf_counter()
        compiled(*args, 0, first)
        if kernel_clock.enabled:
            kernel_clock.seconds += time.perf_counter() - t0
    return job
