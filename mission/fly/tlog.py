"""A vehicle's telemetry log (``DIR/<uav>.tlog``) as pymavlink writes it, whose failures never touch the link."""

from __future__ import annotations

import contextlib
from collections.abc import Callable


class TelemetryLog:
    """A vehicle's ``.tlog`` as pymavlink writes it (``conn.logfile``): a write that fails (a full disk, a file-size
    limit) stops the log and calls ``on_failure(path, why)`` once; it never fails the link whose messages it logs
    (pymavlink writes inside its receive, where an ``OSError`` would be taken for the link's)."""

    def __init__(self, path: str, mode: str, on_failure: Callable | None = None):
        self.path, self.on_failure, self.failed, self.file = path, on_failure, None, None
        self._guard(lambda: setattr(self, "file", open(path, mode)))  # one not even opened stops at once

    def _guard(self, operation: Callable) -> None:
        if self.failed is not None:
            return
        try:
            operation()
        except OSError as exc:
            self.failed = exc.strerror or str(exc)
            with contextlib.suppress(OSError, AttributeError):
                self.file.close()
            if self.on_failure is not None:
                self.on_failure(self.path, self.failed)

    def write(self, data: bytes) -> None:
        self._guard(lambda: self.file.write(data))

    def flush(self) -> None:
        self._guard(lambda: self.file.flush())

    def close(self) -> None:
        self._guard(lambda: self.file.close())
