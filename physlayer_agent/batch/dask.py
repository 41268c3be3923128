"""The Dask executor: the same jobs on an existing ``distributed`` cluster (``--scheduler``).

Dask does the scheduling: a task whose worker dies is re-run on another worker, and after
``distributed.scheduler.allowed-failures`` deaths (3 by default) it fails with
``KilledWorker``, which is recorded as a lost job. The workers import ``physlayer_agent``
themselves: install the package (and its ``[dask]`` extra) on every worker, and keep the
photos and the output folder on a file system all of them see under the same path.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Callable
from typing import Any

from ..errors import UserError
from .executor import Done, Outcome, call, describe

__all__ = ["run_dask", "connect"]

_ADDRESS = re.compile(r"^(tcp|tls|ws|wss|ucx|inproc)://\S+$")


def connect(scheduler: Any) -> tuple[Any, bool]:
    """(a Client, whether we opened it) for an address, a Client or a cluster object."""
    try:
        from distributed import Client
    except ImportError:
        raise UserError("--scheduler needs Dask distributed: pip install 'physlayer-agent[dask]'") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    if isinstance(scheduler, str):
        if not _ADDRESS.match(scheduler):
            raise UserError(f"--scheduler {scheduler!r}: expected a Dask scheduler address such as tcp://HOST:8786")
        try:
            return Client(scheduler, timeout="10s", set_as_default=False), True
        except (OSError, TimeoutError) as e:
            raise UserError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({e})") from None
    return Client(scheduler, set_as_default=False), True  # a LocalCluster or another cluster object


def run_dask(fn: Callable[..., Any], items: list[Any], scheduler: Any, threads: int | None,
             progress: Done | None, unpack: bool = False) -> list[Outcome]:
    client, opened = connect(scheduler)  # first: it says which extra to install when Dask is missing
    from distributed import as_completed

    batch = uuid.uuid4().hex[:8]
    try:
        futures = [client.submit(call, fn, item, threads, unpack, key=f"physlayer-{batch}-{i}", pure=False)
                   for i, item in enumerate(items)]
        index = {f.key: i for i, f in enumerate(futures)}
        outcomes: dict[int, Outcome] = {}
        for future in as_completed(futures, loop=client.loop):
            i = index[future.key]
            outcomes[i] = _outcome(i, future)
            future.release()
            if progress:
                progress(len(outcomes), len(items), outcomes[i])
        return [outcomes[i] for i in range(len(items))]
    finally:
        if opened:
            client.close()


def _outcome(i: int, future: Any) -> Outcome:
    from distributed import KilledWorker

    if future.status == "finished":
        return Outcome(i, True, future.result(), attempts=None)
    exc = future.exception()
    if isinstance(exc, KilledWorker):
        return Outcome(i, False, error=f"worker lost on every attempt ({describe(exc)})", lost=True, attempts=None)
    return Outcome(i, False, error=describe(exc), attempts=None)
