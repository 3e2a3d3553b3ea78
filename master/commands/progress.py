"""A one-line progress bar on stderr with the real-time factor."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """Call with the simulated time; :meth:`close` ends the line."""

    def __init__(self, start: float, stop: float, width: int = 30):
        self.start, self.stop, self.width = start, stop, width
        self.began = time.perf_counter()

    def __call__(self, t: float) -> None:
        fraction = min(max((t - self.start) / (self.stop - self.start), 0.0), 1.0)
        filled = int(round(fraction * self.width))
        elapsed = time.perf_counter() - self.began
        factor = (t - self.start) / elapsed if elapsed > 0 else 0.0
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {fraction:6.1%} "
                         f"t = {t:.4g} s  {factor:.3g}x real time ")
        sys.stderr.flush()

    def close(self) -> None:
        sys.stderr.write("\n")
