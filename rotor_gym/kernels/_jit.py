"""Compile one Python kernel as a parallel and a serial numba function.

numba names its on-disk cache after the Python function (module, qualified name, first
line), not after the compile options. Two `njit(cache=True)` wrappers of one function
therefore share a cache file, and the second to load gets whichever machine code the
first one wrote: a "parallel" kernel silently running serial code, or the reverse. Each
twin here is a copy of the function under its own qualified name, so each has its own
cache file.
"""

from __future__ import annotations

import types

from numba import njit


def _renamed(fn, suffix: str):
    clone = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    clone.__qualname__ = fn.__qualname__ + suffix
    clone.__doc__ = fn.__doc__
    clone.__module__ = fn.__module__
    return clone


def parallel_and_serial(fn, **options):
    """(parallel, serial) njit twins of `fn`, cached apart; `options` go to both."""
    par = njit(cache=True, parallel=True, **options)(_renamed(fn, "_parallel"))
    ser = njit(cache=True, **options)(_renamed(fn, "_serial"))
    return par, ser
