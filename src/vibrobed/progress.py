"""Progress of a running simulation on the terminal: simulated time, events per second, ETA.

Drawn with rich on stderr (stdout stays clean for `--json`). Off when `enabled=False`
(`--no-progress`) and, with `enabled=None`, automatically when stdout or stderr is not a
terminal (pipes, CI, files). When off, `update` is a cheap no-op.
"""

from __future__ import annotations

import sys
import time as _time

__all__ = ["RunProgress", "progress_enabled"]


def progress_enabled(enabled: bool | None = None) -> bool:
    """Resolve the on/off flag: explicit True/False wins, None means 'only on a terminal'."""
    if enabled is not None:
        return bool(enabled)
    return bool(sys.stdout.isatty() and sys.stderr.isatty())


class RunProgress:
    """Context manager reporting simulated time in [t_start, t_end].

    update(sim_time, events) takes the current simulated time and the cumulative event count
    (optional); `events_start` is that count at t_start (a resumed engine keeps its count), so
    events/s counts this process's events only. Redraws are throttled to one per `min_interval`
    wall-clock seconds.
    `console` (a rich Console) is for tests and embedding; it implies enabled unless
    enabled=False.
    """

    def __init__(
        self,
        t_end: float,
        t_start: float = 0.0,
        *,
        enabled: bool | None = None,
        events_start: int = 0,
        description: str = "simulating",
        console=None,
        min_interval: float = 0.2,
        clock=_time.perf_counter,
    ) -> None:
        if not t_end > t_start:
            raise ValueError(f"t_end: must be greater than t_start ({t_start}), got {t_end}")
        self.t_start = float(t_start)
        self.t_end = float(t_end)
        self.enabled = (enabled is not False) if console is not None else progress_enabled(enabled)
        self.description = description
        self.min_interval = float(min_interval)
        self._clock = clock
        self._console = console
        self._progress = None
        self._task = None
        self._last_draw = -float("inf")
        self._t0 = None
        self._e0 = int(events_start)
        self.sim_time = self.t_start
        self.events = self._e0
        self.events_per_second = 0.0

    def __enter__(self) -> "RunProgress":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self) -> None:
        self._t0 = self._clock()
        if not self.enabled or self._progress is not None:
            return
        from rich.console import Console  # only needed when drawing
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        console = self._console if self._console is not None else Console(stderr=True)
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            TextColumn("t = {task.fields[sim]}/{task.fields[end]}"),
            TextColumn("{task.fields[rate]} events/s"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            transient=False,
        )
        self._progress.start()
        self._task = self._progress.add_task(
            self.description, total=self.t_end - self.t_start, sim=f"{self.t_start:.4g}", end=f"{self.t_end:.4g}", rate="-"
        )

    def update(self, sim_time: float, events: int | None = None) -> None:
        """Record progress; redraw at most once per min_interval."""
        self.sim_time = float(sim_time)
        if events is not None:
            self.events = int(events)
        if self._t0 is None:
            self.start()
        now = self._clock()
        elapsed = now - self._t0
        if elapsed > 0:
            self.events_per_second = (self.events - self._e0) / elapsed
        if self._progress is None or now - self._last_draw < self.min_interval:
            return
        self._last_draw = now
        self._draw()

    def _draw(self) -> None:
        self._progress.update(
            self._task,
            completed=min(self.sim_time, self.t_end) - self.t_start,
            sim=f"{self.sim_time:.4g}",
            rate=f"{self.events_per_second:,.0f}",
        )

    def close(self) -> None:
        if self._progress is not None:
            self._draw()
            self._progress.stop()
            self._progress = None
