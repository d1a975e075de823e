"""A one-line progress display on stderr, shown only when stderr is a terminal."""
from __future__ import annotations

import sys
import threading
import time


class Progress:
    """Callable ``progress(done, total)`` that redraws ``label done/total (elapsed)`` in place.

    Silent unless ``stream`` is a terminal, so redirected output and ``--json`` stay clean.
    Used as a context manager, it also redraws the line every ``tick`` seconds between two
    calls, so that its clock keeps going while one long step runs (a slow cell, a cluster
    with no worker yet): a line whose time stands still looks like a hang.
    """

    def __init__(self, label: str, stream=None, min_interval=0.1, tick=1.0):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.label, self.min_interval, self.tick = label, min_interval, tick
        self.t0 = time.perf_counter()
        self._last = 0.0
        self._drawn = False
        self._state = None  # (done, total) of the last call
        self._lock = threading.Lock()  # the ticker and the caller draw on one line
        self._stop = threading.Event()
        self._ticker = None

    def __call__(self, done, total):
        if not self.enabled:
            return
        with self._lock:
            self._state = (done, total)
            now = time.perf_counter()
            if done < total and now - self._last < self.min_interval:
                return
            self._draw(now)

    def _draw(self, now):
        done, total = self._state
        self._last = now
        self.stream.write(f"\r{self.label} {done}/{total} ({now - self.t0:.1f} s)\x1b[K")
        self.stream.flush()
        self._drawn = True

    def _keep_ticking(self):
        while not self._stop.wait(self.tick):
            with self._lock:
                now = time.perf_counter()
                # once a call has come, and not when finished (that line is about to go)
                if self._state is not None and self._state[0] < self._state[1] \
                        and now - self._last >= self.tick:
                    self._draw(now)

    def clear(self):
        """Take the line off the terminal (to print a line of one's own); the next call, or
        the next tick, draws it again."""
        with self._lock:
            if self._drawn:
                self.stream.write("\r\x1b[K")
                self.stream.flush()
                self._drawn = False

    def close(self):
        """Stop the clock and take the line off the terminal."""
        self._stop.set()
        if self._ticker is not None:
            self._ticker.join()
            self._ticker = None
        self.clear()

    def __enter__(self):
        if self.enabled and self.tick:
            self._stop.clear()
            self._ticker = threading.Thread(target=self._keep_ticking, name="rik-progress",
                                            daemon=True)
            self._ticker.start()
        return self

    def __exit__(self, *exc):
        self.close()
