"""Thread limits for the small dense linear algebra of the aerodynamic models."""

from __future__ import annotations

import contextlib
import sys

_SCAN: list = [None, None]  # [number of imported modules at the scan, the controller]


def _controller():
    """The loaded thread libraries, scanned again only after new imports (a scan costs ~2 ms and
    the optimiser builds a table per design; a BLAS is loaded with the module that links it, e.g.
    SciPy's own with ``scipy.linalg``, so the module count tells when a rescan is due)."""
    from threadpoolctl import ThreadpoolController

    if _SCAN[1] is None or _SCAN[0] != len(sys.modules):
        _SCAN[0], _SCAN[1] = len(sys.modules), ThreadpoolController()
    return _SCAN[1]


@contextlib.contextmanager
def single_threaded_blas():
    """BLAS on one thread: the matrices of the panel method and of Kriging (n <~ 2000) gain little
    from threads, and on a busy machine threaded BLAS is up to 10x slower (spinning threads)."""
    with _controller().limit(limits=1, user_api="blas"):
        yield
