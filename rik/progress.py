"""A one-line progress display on stderr, shown only when stderr is a terminal."""
from __future__ import annotations

import sys
import time


class Progress:
    """Callable ``progress(done, total)`` that redraws ``label done/total (elapsed)`` in place.

    Silent unless ``stream`` is a terminal, so redirected output and ``--json`` stay clean.
    """

    def __init__(self, label: str, stream=None, min_interval=0.1):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.label, self.min_interval = label, min_interval
        self.t0 = time.perf_counter()
        self._last = 0.0
        self._drawn = False

    def __call__(self, done, total):
        if not self.enabled:
            return
        now = time.perf_counter()
        if done < total and now - self._last < self.min_interval:
            return
        self._last = now
        self.stream.write(f"\r{self.label} {done}/{total} ({now - self.t0:.1f} s)\x1b[K")
        self.stream.flush()
        self._drawn = True

    def close(self):
        if self._drawn:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self._drawn = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
