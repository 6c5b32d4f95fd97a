"""A one-line progress display on a terminal; silent when stderr is not a terminal."""

import sys
import time
from typing import Any, Optional, TextIO


class Progress:
    """``with Progress(total, 'learning') as p: p.step()``: redraws at most 10 times/s."""

    def __init__(self, total: int, label: str, stream: Optional[TextIO] = None) -> None:
        self.total, self.label = total, label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty()
        self.done = 0
        self._last = 0.0

    def step(self, n: int = 1, note: str = '') -> None:
        """Advance by ``n`` and redraw if due."""
        self.done += n
        now = time.monotonic()
        if self.enabled and (now - self._last > 0.1 or self.done >= self.total):
            self._last = now
            self.stream.write(f'\r{self.label}: {self.done}/{self.total} {note}\x1b[K')
            self.stream.flush()

    def __enter__(self) -> 'Progress':
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.enabled:
            self.stream.write('\n')
            self.stream.flush()
