"""Dask clients shared by the long campaigns (Monte Carlo, optimisation, CFD): a LocalCluster by
default, a running scheduler by address, or a client the caller made."""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import warnings

from tailglide.errors import CampaignError


@contextlib.contextmanager
def dask_client(scheduler, workers: int, numba_threads: int | None, connect_timeout_s: float = 10.0):
    """``(client, threads per task)``: a new LocalCluster of ``workers`` processes (one Dask
    thread each, ``numba_threads`` or cores / workers threads per task) for ``scheduler`` None,
    a connection to the scheduler at an address, or a given ``distributed.Client``."""
    from distributed import Client, LocalCluster
    from distributed.comm.addressing import get_address_host_port

    if scheduler is None:  # silence_logs also quiets the scheduler and nannies in this process
        with warnings.catch_warnings(action="ignore", category=UserWarning):  # "port 8787 in use, using another"
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.CRITICAL)
        with cluster, Client(cluster) as client:
            yield client, numba_threads or max(1, (os.cpu_count() or 1) // workers)
    elif isinstance(scheduler, str):
        try:  # a refused connection fails at once here, not after the client's timeout
            socket.create_connection(get_address_host_port(scheduler), timeout=connect_timeout_s).close()
            client = Client(scheduler, timeout=connect_timeout_s)
        except (OSError, TimeoutError, ValueError) as exc:
            raise CampaignError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({exc}); allowed: "
                                "'inprocess', or the address of a running scheduler (tcp://host:port)") from None
        with client:
            yield client, numba_threads or 1
    else:  # a distributed.Client passed from Python
        yield scheduler, numba_threads or 1
