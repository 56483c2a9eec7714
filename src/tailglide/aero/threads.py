"""Thread limits for the small dense linear algebra of the aerodynamic models."""

from __future__ import annotations

import contextlib
import functools


@functools.lru_cache(maxsize=1)
def _controller():
    """The loaded thread libraries, scanned once (a scan costs ~2 ms: the optimiser builds a table
    per design). BLAS is loaded with NumPy, before the first call."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextlib.contextmanager
def single_threaded_blas():
    """BLAS on one thread: the matrices of the panel method and of Kriging (n <~ 2000) gain little
    from threads, and on a busy machine threaded BLAS is up to 10x slower (spinning threads)."""
    with _controller().limit(limits=1, user_api="blas"):
        yield
