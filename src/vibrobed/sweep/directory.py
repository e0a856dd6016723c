"""A spec sweep into a directory: the store and the results table, kept up to date (`vibrobed sweep`).

    spec = load_spec("sweep.toml")
    res = run_spec(spec, "out")              # out/store/<key>.json, out/results.csv, out/results.parquet

Every point of the spec runs through `run_sweep` with the task `run_point` (a bed: summary and
profiles; a box: summary), so the store, its keys (config + task + package version + engine
identity), resume, failure isolation and the executors (local pool, serial, Dask) are those of
`run_sweep`. The table is rewritten as points finish (at most once per `write_every` seconds, and
always at the end, also after a Ctrl-C), so it shows what the store holds; points that have not
finished are "pending" rows. A re-run reads every finished point back from the store and writes the
same table; failed points are run again. With `plots=True` the figures of the table
(`vibrobed.figures.sweep_plot`: every observable against every axis, with the theory) are drawn into
DIR/plots/ once the sweep has ended, and redrawn by every re-run.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from .cluster import WORKER_TIMEOUT
from .spec import SpecPoint, SweepSpec
from .sweep import Point, PointResult, SweepResult, run_sweep
from .table import ResultsTable
from .tasks import run_point

__all__ = ["SpecSweepResult", "run_spec", "STORE_DIR"]

#: the store's directory inside the output directory
STORE_DIR = "store"


@dataclass
class SpecSweepResult:
    spec: SweepSpec
    sweep: SweepResult  # in the order of spec.points
    tables: list[Path]  # results.csv, results.parquet
    wall_seconds: float
    plots: list[Path] = field(default_factory=list)  # DIR/plots/<axis>.png, with plots=True

    @property
    def failed(self) -> list[PointResult]:
        return self.sweep.failed

    @property
    def n_cached(self) -> int:
        return self.sweep.n_cached


def run_spec(spec: SweepSpec, directory: str | os.PathLike, *, executor=None, max_workers: int | None = None,
             worker_timeout: float = WORKER_TIMEOUT,
             on_result: Callable[[SpecPoint, PointResult], None] | None = None,
             write_every: float = 1.0, plots: bool = False) -> SpecSweepResult:
    """Run the points of `spec` not yet in `directory`/store and write the results table.

    executor, max_workers, worker_timeout: as `run_sweep`. on_result(point, result) is called as
    each point's outcome becomes known (the stored ones first). plots: draw DIR/plots/<axis>.png
    from the table at the end (not after an interrupt)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)  # an unusable directory fails here, before any point runs
    t0 = time.perf_counter()
    table = ResultsTable(spec.points, spec.axes)  # the theory columns, before anything runs
    row_of = {p.name: i for i, p in enumerate(spec.points)}
    last_write = [-float("inf")]

    def write(force: bool = False) -> list[Path]:
        now = time.perf_counter()
        if force or now - last_write[0] >= write_every:
            last_write[0] = now
            return table.write(directory)
        return []

    def arrived(result: PointResult) -> None:
        row = row_of[result.name]
        table.update(row, result)
        write()
        if on_result is not None:
            on_result(spec.points[row], result)

    points = [Point(p.name, p.config) for p in spec.points]
    try:
        res = run_sweep(points, directory / STORE_DIR, task=run_point, executor=executor, max_workers=max_workers,
                        worker_timeout=worker_timeout, on_result=arrived)
    except BaseException:
        write(force=True)  # e.g. Ctrl-C: the table shows every point the store kept
        raise
    for i, r in enumerate(res):
        table.update(i, r)
    tables = write(force=True)
    wall = time.perf_counter() - t0  # of the runs and the table (the plots are not the sweep's time)
    drawn = []
    if plots:
        from vibrobed.figures.sweep_plot import plot

        drawn = plot(directory)
    return SpecSweepResult(spec, res, tables, wall, drawn)
