"""orchestrator.progress: what the bar shows, how often it redraws, when it appears."""

from __future__ import annotations

import io

import pytest

from orchestrator.progress import Progress


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _last_line(text: str) -> str:
    return text.replace("\n", "\r").strip("\r").split("\r")[-1]


def test_the_bar_shows_simulated_time_percentage_and_real_time_factor():
    out, clock = io.StringIO(), FakeClock()
    with Progress(10.0, enabled=True, file=out, interval=0.0, clock=clock) as progress:
        for step in range(1, 6):
            clock.now = 0.5 * step           # 1 s simulated per 0.5 s wall: factor 2
            progress.update(1.0 * step)
        assert progress.real_time_factor == 2.0
    line = _last_line(out.getvalue())
    assert line.startswith(" 50%|#####     | t=5/10 s [")
    # 5 s left to simulate at 2 s per wall second: 2.5 s, shown rounded
    assert line.endswith(", real time x2 now, x2 mean, 00:02 left]")
    assert out.getvalue().endswith("\n")       # closed, the bar stays on screen


def test_start_time_is_subtracted_from_progress_and_factor():
    out, clock = io.StringIO(), FakeClock()
    with Progress(30.0, enabled=True, start_time=10.0, file=out, interval=0.0, clock=clock) as progress:
        clock.now = 4.0
        progress.update(15.0)                # 5 of 20 s simulated in 4 s wall
    line = _last_line(out.getvalue())
    assert line.startswith(" 25%|")
    assert "t=5/20 s" in line and line.endswith("real time x1.25 now, x1.25 mean, 00:12 left]")


def test_redraws_at_most_once_per_interval_however_often_update_is_called():
    out, clock = io.StringIO(), FakeClock()
    progress = Progress(1000.0, enabled=True, file=out, interval=0.1, clock=clock)
    for i in range(10_000):                  # 10 000 steps in 0.25 s of wall time
        clock.now = i * 0.25e-4
        progress.update(i * 0.1)
    progress.close()
    drawn = out.getvalue().count("\r")
    # the first draw at creation, one at each of t = 0.1 s and 0.2 s of wall time, and close
    assert drawn == 4
    assert "t=999.9/1000 s" in _last_line(out.getvalue())


def test_automatic_bar_is_off_when_stderr_is_not_a_terminal():
    out = io.StringIO()
    with Progress(10.0, file=out) as progress:
        progress.update(5.0)
    assert progress.enabled is False
    assert out.getvalue() == ""


def test_automatic_bar_on_a_terminal_waits_for_the_delay_so_short_runs_print_nothing():
    short = Terminal()
    with Progress(10.0, file=short) as progress:   # default delay: 2 s of wall time
        progress.update(10.0)
    assert progress.enabled is True
    assert short.getvalue() == ""
    at_once = Terminal()
    with Progress(10.0, file=at_once, delay=0.0) as progress:
        progress.update(10.0)
    assert _last_line(at_once.getvalue()).startswith("100%|")


def test_disabled_progress_prints_nothing_and_close_is_idempotent():
    out = io.StringIO()
    progress = Progress(10.0, enabled=False, file=out)
    progress.update(3.0)
    progress.close()
    progress.close()
    assert out.getvalue() == ""
    assert progress.sim_time == 3.0


def test_the_current_rate_and_the_time_left_follow_a_slowdown_the_mean_hides():
    """10 s of wall time at x10, then 10 s at x0.1: the mean says x5.05, the last
    5 s say x0.1, and the 899 s left to simulate take 8990 s at that rate."""
    out, clock = io.StringIO(), FakeClock()
    progress = Progress(1000.0, enabled=True, file=out, interval=0.1, clock=clock)
    sim = 0.0
    for k in range(1, 2001):                     # 0.01 s of wall time per step
        clock.now = 0.01 * k
        sim += 0.1 if k <= 1000 else 0.001
        progress.update(sim)
    assert progress.real_time_factor == pytest.approx(101.0 / 20.0)
    # the window starts at the last draw at least 5 s (WINDOW) back: 0.1 s per wall second
    assert progress.current_factor == pytest.approx(0.1, rel=0.05)
    progress.close()                             # draws the state at t = 20 s
    assert _last_line(out.getvalue()).endswith("real time x0.1 now, x5.05 mean, 2:29:50 left]")


def test_the_bar_redraws_every_interval_when_the_steps_slow_down_a_thousandfold():
    """The clock's stride follows the step rate, at most MAX_STRIDE calls: after 10 000
    fast steps (1 us each) the steps take 1 ms, and the bar redraws 0.26 s later (256 of
    the slow steps), then every 0.1 s (before, the stride of the fast steps, 25 000 calls,
    kept it still for 25 s)."""
    out, clock = io.StringIO(), FakeClock()
    progress = Progress(1e6, enabled=True, file=out, interval=0.1, clock=clock)
    for k in range(10_000):
        clock.now += 1e-6
        progress.update(float(k))
    drawn = out.getvalue().count("\r")
    for k in range(1000):                        # 1 s of wall time
        clock.now += 1e-3
        progress.update(1e4 + k)
    # at 0.256 s, then about every 0.1 s (each up to a 25 ms clock reading late)
    assert out.getvalue().count("\r") - drawn >= 7
    progress.close()


def test_the_time_left_reads_in_minutes_or_hours():
    from orchestrator.progress import _clock_text

    assert _clock_text(2.4) == "00:02"
    assert _clock_text(754.0) == "12:34"
    assert _clock_text(3723.0) == "1:02:03"
    assert _clock_text(float("inf")) == "?"
