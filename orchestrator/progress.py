"""A progress bar for a run: simulated time, percentage, the real-time factor now and
since the start, and the wall time left at the current rate (tqdm).

``update(sim_time)`` is called every macro step, so it only counts down a stride and
looks at the clock every ``stride`` calls; the stride is set from the step rate measured
between two readings so that the clock is read about four times per ``interval``, and
the bar is redrawn at most once per ``interval``. The current rate is the simulated time
over the wall time of about the last ``WINDOW`` seconds: a run that slows down shows it
within seconds, where the average since the start hides it.
By default the bar is shown only when stderr is a terminal, and only once the run has
lasted ``AUTO_DELAY`` seconds of wall time, so short runs and logs stay clean.
"""

from __future__ import annotations

import sys
import time
from typing import Callable, TextIO

AUTO_DELAY = 2.0         # seconds of wall time before an automatic bar appears
INTERVAL = 0.1           # seconds of wall time between redraws
#: the most calls between two clock readings: a run whose steps slow down a thousandfold
#: is redrawn at most 256 of its new steps late (a reading costs about 50 ns)
MAX_STRIDE = 256
WINDOW = 5.0             # seconds of wall time the current rate is measured over
BAR_FORMAT = "{percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s [{elapsed}{postfix}]"


class Progress:
    """``with Progress(stop_time) as progress: ... progress.update(t)``.

    ``enabled``: True or False to force; None shows the bar when ``file`` (stderr by
    default) is a terminal, after ``delay`` seconds (``AUTO_DELAY`` when automatic,
    else 0). ``clock`` is the wall clock (for tests).
    """

    def __init__(self, stop_time: float, enabled: bool | None = None, *, start_time: float = 0.0,
                 file: TextIO | None = None, delay: float | None = None,
                 interval: float = INTERVAL, clock: Callable[[], float] = time.perf_counter):
        file = sys.stderr if file is None else file
        if enabled is None:
            enabled = _is_terminal(file)
            delay = AUTO_DELAY if delay is None else delay
        self.enabled = enabled
        self.start_time = start_time
        self.stop_time = stop_time
        self.sim_time = start_time
        self._interval = interval
        self._clock = clock
        self._started = clock()
        self._last_check = self._last_draw = self._started
        self._stride = self._countdown = 1
        #: (wall, simulated) at the draws of about the last WINDOW seconds, oldest first
        self._recent = [(self._started, start_time)]
        self._bar = None
        if enabled:
            from tqdm import tqdm

            self._bar = tqdm(total=max(stop_time - start_time, 0.0), file=file, delay=delay or 0.0,
                             mininterval=0.0, miniters=0, bar_format=BAR_FORMAT,
                             dynamic_ncols=True)

    def update(self, sim_time: float) -> None:
        """Record the simulated time reached; redraws at most once per interval."""
        self.sim_time = sim_time
        self._countdown -= 1
        if self._countdown <= 0 and self._bar is not None:
            self._check_clock()

    def close(self) -> None:
        """Draw the final state and close the bar; calling it again does nothing."""
        if self._bar is not None:
            self._draw(self._clock(), show=False)     # closing shows it
            self._bar.close()
            self._bar = None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second since the start (inf before the clock moves)."""
        return self._factor_at(self._clock())

    @property
    def current_factor(self) -> float:
        """Simulated seconds per wall second over about the last ``WINDOW`` seconds."""
        return self._current_at(self._clock())

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def _factor_at(self, now: float) -> float:
        wall = now - self._started
        return (self.sim_time - self.start_time) / wall if wall > 0 else float("inf")

    def _current_at(self, now: float) -> float:
        wall, sim = self._recent[0]
        return (self.sim_time - sim) / (now - wall) if now > wall else float("inf")

    def _check_clock(self) -> None:
        now = self._clock()
        # read the clock about four times per interval at the step rate just measured
        elapsed = now - self._last_check
        if elapsed > 0.0:
            self._stride = max(1, min(int(self._stride * self._interval / (4.0 * elapsed)),
                                      MAX_STRIDE))
        else:
            self._stride = min(2 * self._stride, MAX_STRIDE)
        self._countdown = self._stride
        self._last_check = now
        if now - self._last_draw >= self._interval:
            self._draw(now)

    def _draw(self, now: float, show: bool = True) -> None:
        self._last_draw = now
        current = self._current_at(now)
        left = (self.stop_time - self.sim_time) / current if current > 0.0 else float("inf")
        self._bar.set_postfix_str(f"real time x{current:.3g} now, x{self._factor_at(now):.3g} "
                                  f"mean, {_clock_text(left)} left", refresh=False)
        if show:
            self._bar.update(self.sim_time - self.start_time - self._bar.n)
        else:
            self._bar.n = self.sim_time - self.start_time
        self._recent.append((now, self.sim_time))
        while len(self._recent) > 2 and now - self._recent[1][0] >= WINDOW:
            del self._recent[0]


def _clock_text(seconds: float) -> str:
    """``12:34`` or ``1:02:03`` (``?`` for a time that cannot be told)."""
    if not seconds < 1e7:
        return "?"
    minutes, second = divmod(round(seconds), 60)
    hours, minute = divmod(minutes, 60)
    return f"{hours}:{minute:02d}:{second:02d}" if hours else f"{minute:02d}:{second:02d}"


def _is_terminal(file: TextIO) -> bool:
    try:
        return file.isatty()
    except (AttributeError, ValueError):      # no isatty, or closed
        return False
