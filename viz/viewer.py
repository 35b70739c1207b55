"""Open a saved recording: the native Rerun viewer where there is a display, else a web viewer to browse to.

Imports nothing heavy (no ``rerun``): the viewers run as ``python -m rerun`` subprocesses.
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path
from urllib.parse import quote

from mission.errors import MissionError, NoViewerError

log = logging.getLogger(__name__)
RECORDING_NAME = "recording.rrd"
#: a native viewer that exits within this time (s) with a failure status did not open
VIEWER_START_S = 1.0
#: the ports ``rerun --serve-web`` listens on by default: the web viewer (HTTP) and its data (gRPC)
WEB_PORT, GRPC_PORT = 9090, 9876


def has_display() -> bool:
    """Whether a native window can open: on Linux and the BSDs, an X11 or Wayland display is set."""
    if sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def require_display(what: str, instead: str) -> None:
    """Raise :class:`NoViewerError` (one line: ``what``, why, and ``instead``) when there is no display."""
    if not has_display():
        raise NoViewerError(f"{what}: no display (DISPLAY and WAYLAND_DISPLAY are unset), so the Rerun viewer "
                            f"cannot open here; {instead}")


def recording_path(target: str | Path) -> Path:
    """The recording a user means by ``target``: a ``.rrd`` file, or an output folder holding one."""
    target = Path(target)
    path = target / RECORDING_NAME if target.is_dir() else target
    if not path.is_file():
        raise MissionError(f"{path}: no recording here (run `python -m mission plan` first, "
                           f"without --no-recording)")
    return path


def open_viewer(path: str | Path) -> subprocess.Popen:
    """Start the native Rerun viewer on a saved recording, detached from this process.

    Raises :class:`NoViewerError` if there is no display or the viewer fails within :data:`VIEWER_START_S`.
    """
    path = Path(path)
    watch = f"watch it in a browser with `python -m mission view {path} --web`"
    require_display(str(path), watch)
    command = [sys.executable, "-m", "rerun", str(path)]
    log.info("opening %s", " ".join(command))
    try:
        viewer = subprocess.Popen(command, stdin=subprocess.DEVNULL, start_new_session=True)
    except OSError as exc:
        raise NoViewerError(f"{path}: cannot start the Rerun viewer ({exc.strerror or exc}); {watch}") from None
    try:
        status = viewer.wait(timeout=VIEWER_START_S)
    except subprocess.TimeoutExpired:
        return viewer  # running
    if status != 0:  # 0: it handed the recording to a viewer already open
        raise NoViewerError(f"{path}: the Rerun viewer exited at once (status {status}); {watch}")
    return viewer


def web_address(web_port: int, grpc_port: int, host: str = "localhost") -> str:
    """The address to browse to for ``rerun --serve-web`` on these ports."""
    data = quote(f"rerun+http://{host}:{grpc_port}/proxy", safe="")
    return f"http://{host}:{web_port}/?url={data}"


def web_command(path: str | Path, *, web_port: int = WEB_PORT, grpc_port: int = GRPC_PORT,
                bind: str = "127.0.0.1") -> list[str]:
    """The command serving the recording ``path`` to a web browser on ``bind``:``web_port`` (HTTP), its data
    on ``grpc_port``."""
    return [sys.executable, "-m", "rerun", "--serve-web", "--bind", bind, "--web-viewer-port", str(web_port),
            "--port", str(grpc_port), str(path)]


def serve_web(path: str | Path, *, web_port: int = WEB_PORT, grpc_port: int = GRPC_PORT,
              bind: str = "127.0.0.1") -> None:
    """Serve the recording ``path`` to a web browser until the server stops (Ctrl-C).

    Raises :class:`NoViewerError` if the server cannot start or fails (a port in use, say).
    """
    command = web_command(path, web_port=web_port, grpc_port=grpc_port, bind=bind)
    log.info("serving with %s", " ".join(command))
    try:
        status = subprocess.run(command, stdin=subprocess.DEVNULL, check=False).returncode
    except OSError as exc:
        raise NoViewerError(f"{path}: cannot start the Rerun web viewer ({exc.strerror or exc})") from None
    if status != 0:
        raise NoViewerError(f"{path}: the Rerun web viewer stopped with status {status} (is port {web_port} or "
                            f"{grpc_port} in use? choose others with --port and --grpc-port)")
