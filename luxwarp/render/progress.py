"""The progress line: samples per pixel, samples/s and time left, on stderr.

Fed by the render driver with (spp done, samples done, seconds elapsed);
redraws one line in place on a terminal, prints a plain line every few
seconds otherwise (logs, CI), and finishes with a summary line.
"""

from __future__ import annotations

import sys
import time


def format_seconds(seconds: float) -> str:
    """'4.2 s', '42 s', '3 min 05 s', '2 h 07 min'; '--' when unknown."""
    if seconds is None or seconds != seconds or seconds < 0 or seconds == float("inf"):
        return "--"
    if seconds < 10:
        return f"{seconds:.1f} s"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {(seconds % 3600) // 60:02d} min"


def format_rate(samples_per_second: float) -> str:
    if samples_per_second >= 1e6:
        return f"{samples_per_second / 1e6:.2f} Msamples/s"
    return f"{samples_per_second / 1e3:.1f} ksamples/s"


def time_left(spp: float, elapsed: float, halt_spp: float | None, halt_time: float | None):
    """Seconds left until the first halt condition is met (None: renders until stopped).

    spp and elapsed count only this run's work (a resumed render's loaded
    samples are not part of the rate); halt_spp is this run's target.
    """
    left = []
    if halt_time:
        left.append(max(0.0, halt_time - elapsed))
    if halt_spp:
        if spp >= halt_spp:
            left.append(0.0)
        elif spp > 0 and elapsed > 0:
            left.append((halt_spp - spp) * elapsed / spp)
    return min(left) if left else None


class Progress:
    """One progress line on `stream` (stderr); silent when quiet."""

    def __init__(self, halt_spp=None, halt_time=None, quiet=False, stream=None, start_spp=0.0,
                 plain_every=5.0):
        self.halt_spp = halt_spp
        self.halt_time = halt_time
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self.start_spp = start_spp  # spp loaded from a resume FLM
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.plain_every = plain_every
        self._last_plain = -1e30
        self._drawn = False

    def line(self, spp: float, samples: float, elapsed: float) -> str:
        rate = samples / elapsed if elapsed > 0 else 0.0
        total = self.start_spp + spp
        target = f"/{self.start_spp + self.halt_spp:g}" if self.halt_spp else ""
        left = time_left(spp, elapsed, self.halt_spp, self.halt_time)
        if left is None:
            left_text = "--" if (self.halt_spp or self.halt_time) else "until stopped (Ctrl-C)"
        else:
            left_text = f"{format_seconds(left)} left"
        return (f"{total:.1f}{target} spp  {format_rate(rate)}  "
                f"{format_seconds(elapsed)} elapsed  {left_text}")

    def update(self, spp: float, samples: float, elapsed: float, now: float | None = None):
        if self.quiet:
            return
        text = self.line(spp, samples, elapsed)
        if self.tty:
            self.stream.write("\r" + text.ljust(78))
            self._drawn = True
        else:
            now = time.monotonic() if now is None else now
            if now - self._last_plain < self.plain_every:
                return
            self._last_plain = now
            self.stream.write(text + "\n")
        self.stream.flush()

    def finish(self, spp: float, samples: float, elapsed: float, reason: str):
        if self.quiet:
            return
        if self._drawn:
            self.stream.write("\r" + " " * 78 + "\r")
        self.stream.write(f"{self.line(spp, samples, elapsed).split('  ')[0]} in "
                          f"{format_seconds(elapsed)} ({reason}); "
                          f"{format_rate(samples / elapsed if elapsed > 0 else 0.0)}\n")
        self.stream.flush()
