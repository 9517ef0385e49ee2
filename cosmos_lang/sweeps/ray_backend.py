"""Running a sweep's trials on Ray: a local Ray started for the sweep, or an existing cluster.

One actor per worker (by default one per CPU of the cluster) compiles the program once and runs
trial after trial, as a local worker does. The trials are the same runs as on the local backend
(each depends only on the sweep's seed and its index), so their rows are the same. The program
and the files it includes must be readable at the same path on every node (a shared folder); the
recording of a failed trial comes back to the driver, which keeps it or drops it.

Ray is an optional extra: `pip install 'cosmos-lang[ray]'`.
"""

from __future__ import annotations

import os
import signal
import tempfile
import time
from pathlib import Path
from typing import Iterable, Iterator

from cosmos_lang.sweeps.local import one_trial, pending_recording
from cosmos_lang.sweeps.prepared import prepare
from cosmos_lang.sweeps.store import SweepError, SweepSettings
from cosmos_lang.sweeps.trial import TrialRow

INSTALL = "pip install 'cosmos-lang[ray]'"


def import_ray():
    """The `ray` module, or a `SweepError` that says how to install it."""
    try:
        import ray
    except ImportError:
        raise SweepError("the Ray backend needs Ray, which is not installed", hint=f"{INSTALL} (or run the sweep "
                         "with local worker processes: leave out --ray)") from None
    return ray


class RayWorker:
    """A Ray actor's state: the prepared program; `run(i)` is trial i's row and, if it failed, its recording's bytes."""

    def __init__(self, settings: SweepSettings):
        self.settings, self.prepared = settings, prepare(settings)

    def ready(self) -> bool:
        return True

    def run(self, index: int, full_modes: frozenset = frozenset()) -> tuple[dict, bytes | None]:
        with tempfile.TemporaryDirectory(prefix="cosmos-trial-") as scratch:
            row, left = one_trial(self.prepared, self.settings, Path(scratch), index, full_modes)
            return row.to_json(), (left.read_bytes() if left is not None else None)


class RaySession:
    """Ray connected for one sweep: started here (address None and no RAY_ADDRESS) or joined; `start_s` says how long."""

    def __init__(self, address: str | None, jobs: int | None):
        self.ray = import_ray()
        address = address or os.environ.get("RAY_ADDRESS") or None
        self.started_here = address is None
        kept = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}  # ray.init sets its own SIGTERM handler
        began = time.perf_counter()
        try:
            self.ray.init(address=address or "local", num_cpus=jobs if self.started_here else None, include_dashboard=False,
                          log_to_driver=False, configure_logging=False)
        except Exception as error:  # noqa: BLE001 - Ray's connection errors are many kinds
            raise SweepError(f"cannot start or reach Ray ({type(error).__name__}: {error})",
                             where=address or "a local Ray", hint="`ray start --head` on the head node, then --ray HEAD:6379") from None
        finally:
            for s, handler in kept.items():
                if handler is not None:
                    signal.signal(s, handler)
        self.start_s = time.perf_counter() - began
        self.workers = jobs or max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def close(self) -> None:
        self.ray.shutdown()


def run_ray(settings: SweepSettings, folder: Path, indices: Iterable[int], address: str | None = None,
            jobs: int | None = None, on_start=None, full_modes: set | None = None) -> Iterator[tuple[TrialRow, Path | None]]:
    """The trials on Ray, in the order they finish; `on_start(session)` is told once Ray is up."""
    full_modes = set() if full_modes is None else full_modes
    session = RaySession(address, jobs)
    ray = session.ray
    actors = []
    try:
        if on_start is not None:
            on_start(session)
        from ray.util import ActorPool

        Worker = ray.remote(num_cpus=1)(RayWorker)
        actors = [Worker.remote(settings) for _ in range(session.workers)]
        pool = ActorPool(actors)
        try:
            for data, blob in pool.map_unordered(lambda actor, index: actor.run.remote(index, frozenset(full_modes)), list(indices)):
                row = TrialRow.from_json(data)
                left = None
                if blob is not None:
                    left = pending_recording(folder, row.index)
                    left.parent.mkdir(parents=True, exist_ok=True)
                    left.write_bytes(blob)
                yield row, left
        except ray.exceptions.RayError as error:
            raise SweepError(f"a Ray worker failed ({type(error).__name__}); the finished trials are kept",
                             hint="--resume continues the sweep") from None
    finally:
        for actor in actors:
            ray.kill(actor)
        session.close()
