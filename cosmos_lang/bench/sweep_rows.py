"""`cosmos bench`'s sweep rows: trials per second with 1 and 2 local workers and on Ray, and the per-trial overhead.

The trials are those of a sweep of a peg-in-hole (PROGRAM: programs/05_peg_in_hole.cos without its
comments; a wheel ships no programs/) on the realistic plant, each calibrating its arm and then running
the task, the same trial indices for every backend. The workers are started and
have compiled the program before the clock starts (their start-up is a row of its own): what is
compared is the throughput a long sweep has. The overhead is what a trial costs beyond its run
(`run_plan`: building the arm, calibrating, the task), measured by the sweep itself: drawing, the
row, the append to trials.jsonl and the pool's messages.
"""

from __future__ import annotations

import tempfile
import time
from concurrent.futures import wait
from pathlib import Path

from cosmos_lang.bench.suite import BenchRow
from cosmos_lang.sweeps import local
from cosmos_lang.sweeps.runner import new_settings
from cosmos_lang.sweeps.store import SweepFolder
from cosmos_lang.sweeps.trial import TrialRow

PROGRAM = """tool peg
start at qdown
fixture block {
    box size(120 mm, 120 mm, 20 mm) at trans(0 mm, 0 mm, -30 mm)
    box size(49 mm, 120 mm, 40 mm)  at trans(-35.5 mm, 0 mm, 0 mm)
    box size(49 mm, 120 mm, 40 mm)  at trans(35.5 mm, 0 mm, 0 mm)
    box size(22 mm, 49 mm, 40 mm)   at trans(0 mm, -35.5 mm, 0 mm)
    box size(22 mm, 49 mm, 40 mm)   at trans(0 mm, 35.5 mm, 0 mm)
} at trans(550 mm, -150 mm, 230 mm) vary x 3 mm, y 3 mm
frame mouth = trans(550 mm, -150 mm, 250 mm) * rotx(180 deg)
guard force < 50 N
approach mouth by 60 mm speed 200 mm/s
move to mouth * trans(0 mm, 0 mm, 5 mm) speed 20 mm/s until force z in tool > 3 N as landed
if landed { stop }
comply in tool on tool with z force 10 N limit 15 mm/s, x stiffness 0 /s^2 damping 20 /s, y stiffness 0 /s^2 damping 20 /s {
    wait until force z in tool > 6 N as seated or timeout 6 s as jammed
}
expect seated
depart 80 mm speed 100 mm/s
"""
TRIALS = 6  # per backend: 3 rounds of 2 workers (fewer, and one long trial decides the makespan)


def _pool_throughput(folder: SweepFolder, jobs: int, indices: list[int]) -> tuple[float, float, list[TrialRow]]:
    """(start-up [s], wall for the trials once started [s], their rows) with `jobs` local workers, each row
    appended to the sweep's trials.jsonl as it comes."""
    began = time.perf_counter()
    pool = local._pool(folder.settings, folder.path, jobs)
    try:
        wait([pool.submit(_warm) for _ in range(jobs)])  # every worker up and its program compiled
        started = time.perf_counter()
        futures = [pool.submit(local._work, i, frozenset()) for i in indices]
        rows = []
        for future in futures:
            rows.append(TrialRow.from_json(future.result()[0]))
            folder.append(rows[-1])  # as a sweep does: one line, fsynced
        return started - began, time.perf_counter() - started, rows
    finally:
        local._stop(pool)


def _warm() -> bool:
    return local._WORKER is not None


def _ray_throughput(folder: SweepFolder, jobs: int, indices: list[int]) -> tuple[float, float, list[TrialRow]] | None:
    try:
        from cosmos_lang.sweeps.ray_backend import RaySession, RayWorker
    except ImportError:  # pragma: no cover - ray_backend imports nothing optional at module level
        return None
    try:
        session = RaySession(None, jobs)
    except Exception:  # noqa: BLE001 - Ray missing or not startable: no row
        return None
    ray = session.ray
    try:
        began = time.perf_counter()
        Worker = ray.remote(num_cpus=1)(RayWorker)
        actors = [Worker.remote(folder.settings) for _ in range(jobs)]
        ray.get([a.ready.remote() for a in actors])
        started = time.perf_counter()
        refs = [actors[k % jobs].run.remote(i) for k, i in enumerate(indices)]
        rows = [TrialRow.from_json(data) for data, _ in ray.get(refs)]
        return session.start_s + (started - began), time.perf_counter() - started, rows
    finally:
        session.close()


def sweep_rows(trials: int = TRIALS) -> list[BenchRow]:
    with tempfile.TemporaryDirectory(prefix="cosmos-bench-sweep-") as scratch:
        program = Path(scratch) / "peg_in_hole.cos"
        program.write_text(PROGRAM, encoding="utf-8")
        settings = new_settings(program, trials, seed=0, plant="realistic", keep_failures=0)
        folder = SweepFolder.create(Path(scratch) / "sweep", settings)
        indices = list(range(trials))
        start_1, wall_1, rows_1 = _pool_throughput(folder, 1, indices)
        start_2, wall_2, rows_2 = _pool_throughput(folder, 2, indices)
        run_s = sum(r.wall_s for r in rows_1)
        overhead = (wall_1 - run_s) / run_s
        rate_1, rate_2 = trials / wall_1, trials / wall_2
        rows = [
            BenchRow("sweep of a peg-in-hole, realistic plant: one trial (its run: calibration and task)", run_s / trials, "s", None),
            BenchRow("  trials per second, 1 local worker (started)", rate_1, "1/s", None),
            BenchRow("  trials per second, 2 local workers, as a multiple of 1", rate_2 / rate_1, "x", None, ">= 1.7",
                     bool(rate_2 / rate_1 >= 1.7)),
            BenchRow("  overhead per trial beyond its run (draw, row, append, pool), as a fraction of the run", overhead, "",
                     None, "<= 0.05", bool(overhead <= 0.05)),
            BenchRow("  local pool start-up (2 workers: import, kernels, compile the program)", start_2, "s", None),
        ]
        ray = _ray_throughput(folder, 2, indices)
        if ray is None:
            rows.append(BenchRow("  Ray: not installed (pip install 'cosmos-lang[ray]'), not measured", 0.0, "", None))
        else:
            start_r, wall_r, rows_r = ray
            same = all(a.same_run(b) for a, b in zip(rows_2, rows_r))
            rows += [
                BenchRow("  Ray, local cluster of 2 workers: trials per second as a fraction of the local pool's", wall_2 / wall_r,
                         "x", None, ">= 0.85", bool(wall_2 / wall_r >= 0.85)),
                BenchRow("  Ray start-up (a local Ray, 2 actors with the program compiled)", start_r, "s", None),
                BenchRow("  Ray's rows the same runs as the local pool's", float(same), "", None, "= 1", same),
            ]
        return rows
