"""Progress reporter: rates from a controlled clock, drawing on a terminal console, silence otherwise."""

import io

import pytest
from rich.console import Console

from vibrobed.progress import RunProgress, progress_enabled


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_events_per_second_from_cumulative_counts():
    clock = FakeClock()
    with RunProgress(10.0, enabled=False, clock=clock) as p:
        clock.now += 2.0
        p.update(1.0, events=5000)
        assert p.events_per_second == 2500.0
        clock.now += 3.0
        p.update(4.0, events=20000)
        assert p.events_per_second == 4000.0 and p.sim_time == 4.0


def test_draws_time_rate_and_eta_on_a_terminal():
    buf = io.StringIO()
    console = Console(file=buf, force_terminal=True, width=150, color_system=None)
    clock = FakeClock()
    with RunProgress(50.0, console=console, clock=clock, min_interval=0.0) as p:
        for k in range(1, 6):
            clock.now += 1.0
            p.update(5.0 * k, events=1000 * k)
    text = buf.getvalue()
    assert "t = 25/50" in text
    assert "1,000 events/s" in text
    assert "ETA" in text


def test_off_when_disabled_or_not_a_terminal(capsys):
    assert progress_enabled(False) is False and progress_enabled(True) is True
    assert progress_enabled(None) is False  # pytest captures stdout: not a terminal
    with RunProgress(1.0) as p:
        p.update(0.5, events=10)
        assert p._progress is None
    buf = io.StringIO()
    with RunProgress(1.0, enabled=False, console=Console(file=buf, force_terminal=True)) as p:
        p.update(0.5)
    assert buf.getvalue() == ""
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""


def test_bad_time_range():
    with pytest.raises(ValueError, match="t_end"):
        RunProgress(0.0, 1.0)


def test_a_resumed_run_counts_only_its_own_events():
    clock = FakeClock()
    with RunProgress(10.0, 4.0, enabled=False, events_start=1_000_000, clock=clock) as p:
        clock.now += 2.0
        p.update(5.0, events=1_006_000)
        assert p.events_per_second == 3000.0
