"""A dependency-free progress bar for stderr."""

from __future__ import annotations

import sys
from typing import TextIO


class ProgressBar:
    """``[##########..........]  50%  caustic photons`` redrawn in place on a
    terminal; on a pipe or file, one line per phase and per 10 % step so logs
    stay short."""

    def __init__(self, stream: TextIO | None = None, width: int = 30, enabled: bool = True):
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = enabled
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_line = ""
        self._last_key: tuple[str, int] | None = None
        self._drawn = False

    def render(self, fraction: float, label: str = "") -> str:
        f = min(max(fraction, 0.0), 1.0)
        filled = int(round(f * self.width))
        bar = "#" * filled + "." * (self.width - filled)
        return f"[{bar}] {f * 100:3.0f}%  {label}".rstrip()

    def update(self, fraction: float, label: str = "") -> None:
        if not self.enabled:
            return
        line = self.render(fraction, label)
        if self.tty:
            if line != self._last_line:
                pad = " " * max(0, len(self._last_line) - len(line))
                self.stream.write("\r" + line + pad)
                self.stream.flush()
                self._drawn = True
        else:
            key = (label, int(min(max(fraction, 0.0), 1.0) * 10))
            if key != self._last_key:
                self.stream.write(line + "\n")
                self.stream.flush()
                self._last_key = key
        self._last_line = line

    def finish(self, message: str = "") -> None:
        if not self.enabled:
            return
        if self.tty and self._drawn:
            self.stream.write("\n")
        if message:
            self.stream.write(message + "\n")
        self.stream.flush()
