"""Output folders: only the tool's own files, each replaced atomically, stale ones removed by a manifest.

Every write is checked: a write the storage refuses (a full disk or quota, a file-size limit, an I/O error) or
one that leaves a file shorter than its data is an :class:`OutputError` naming the file, and the previous files
stay as they were. The manifest records each file's identity (size, ``mtime_ns``, inode, content digest) when
the tool wrote it, and a file is replaced or removed only while it still holds what the tool wrote (a copied
folder stays the tool's): a file the tool did not write, or one changed since, is never overwritten or deleted.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import shutil
import stat
import tempfile
import warnings
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from mission.errors import OutputError

#: the file in an output folder listing the files this tool wrote there (JSON ``{"tool": "uav-survey",
#: "files": [names], "written": {name: {"size", "mtime_ns", "ino", "dev", "sha256"}}}``; a file written live, as fly's
#: logs, is recorded ``{"live": true, "ino", "dev"}`` from its creation until the run records its whole identity)
MANIFEST_NAME = ".uav-mission-manifest.json"
TOOL = "uav-survey"
_STAGE_PREFIX = ".uav-mission-"
#: the errors of a write the storage refused: a full disk or quota, a file-size limit, an I/O error, a
#: read-only file system, no permission
STORAGE_ERRNOS = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EIO, errno.EROFS, errno.EACCES,
                            errno.EPERM})
_FOREIGN = "exists and was not written by this tool (or was changed since); move it or use another folder"


def every_file(name: str) -> bool:
    """``plan`` replaces every file it wrote before."""
    return True


def no_file(name: str) -> bool:
    """``simulate`` rewrites its files and removes none."""
    return False


#: why a file :func:`write_new` is to write is refused
TAKEN = "exists: give a new file name (nothing is written over a file)"


def taken(path: str | Path) -> bool:
    """Whether ``path`` names a file (or a link, a folder) already: one :func:`write_new` refuses (a caller checks
    it before its work, and names the option)."""
    return Path(path).exists() or Path(path).is_symlink()


def write_new(path: str | Path, data: bytes) -> Path:
    """Write ``data`` as the file ``path``, which must not exist yet (a benchmark's ``--plot`` or ``--csv``: a
    file of the user's name, never put over one): written whole beside it first (:func:`write_checked`), then
    linked in place, which fails if a file has come there since. Raises :class:`OutputError` naming ``path``."""
    path = Path(path)
    if taken(path):
        raise OutputError(path, TAKEN)
    if not path.name or path.name in (".", ".."):
        raise OutputError(path, "is not a file name")
    try:
        fd, temporary = tempfile.mkstemp(prefix=_STAGE_PREFIX, suffix=".partial", dir=path.parent or ".")
    except OSError as exc:
        raise OutputError(path, f"cannot be written ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        write_checked(temporary, data)
        os.link(temporary, path)
    except FileExistsError:
        raise OutputError(path, TAKEN) from None
    except OutputError as exc:
        raise OutputError(path, exc.cause) from None
    except OSError as exc:
        raise OutputError(path, f"cannot be written ({exc.strerror or exc})") from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
    return path


def write_checked(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to the new file ``path``, synced, and check the file holds all of it.

    Raises :class:`OutputError` naming ``path`` if a write fails or falls short (a full disk, a file-size limit:
    ``EFBIG`` with ``SIGXFSZ`` ignored, an I/O error), or the file is shorter than ``data`` once written.
    """
    path = Path(path)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0), 0o666)
        try:
            view = memoryview(data)
            while view:
                written = os.write(fd, view)
                if written <= 0:
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
                view = view[written:]
            os.fsync(fd)
            size = os.fstat(fd).st_size
        finally:
            os.close(fd)
    except OSError as exc:
        raise OutputError(path, f"cannot be written ({exc.strerror or exc})") from None
    if size != len(data):
        raise OutputError(path, f"cannot be written (the file holds {size} of its {len(data)} bytes)")
    return path


@contextmanager
def staged_directory(target: Path, *, replaces: Callable[[str], bool] = every_file,
                     inputs: Iterable[Path] = (), adopted: Iterable[str] = ()) -> Iterator[Path]:
    """Yield an empty hidden folder inside ``target`` to write the new files into; on success they replace
    their namesakes in ``target``, on error (or Ctrl-C) they vanish and ``target`` is as it was.

    Only the files written into the stage are touched, each renamed into place (``os.replace``) after all of
    them are written and synced, as rsync does. Of the files the manifest (:data:`MANIFEST_NAME`) lists as
    written by an earlier run, those ``replaces(name)`` claims and this run does not write are removed (a
    UAV's ``.waypoints`` after it no longer flies) if they are still as the tool wrote them (a changed one is
    left and reported with a warning); everything else in ``target`` stays as it was. Refused with
    :class:`OutputError`, before anything is replaced: a ``target`` that is a file, a file name of the stage that
    is a folder in ``target``, one that is one of ``inputs`` (the scenario, its GeoJSON), one that exists in
    ``target`` and was not written by the tool (or was changed since), and a manifest that is not the tool's or
    is an input. A write into the stage that the storage refuses is an :class:`OutputError` naming the file
    (its name in ``target``); an ``OSError`` on any other file is not caught here (a bug). ``adopted`` names
    files this run wrote straight into ``target`` (logs written live, checked first with
    :func:`refuse_foreign` and recorded with :func:`record_live`), listed in the manifest with the staged ones.
    """
    target = Path(target)
    inputs = list(inputs)
    _check_target(target, inputs)
    created = [p for p in (target, *target.parents) if not p.exists()]

    def remove_created() -> None:
        for folder in created:
            with contextlib.suppress(OSError):
                folder.rmdir()

    try:
        target.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=_STAGE_PREFIX, suffix=".partial", dir=target))
    except OSError as exc:
        remove_created()
        raise OutputError(target, f"cannot write into the output folder ({exc.strerror or exc})") from None
    try:
        try:
            yield staging
        except OutputError as exc:
            raise _in_target(exc, staging, target) from None
        except OSError as exc:
            failed = _failed_file(exc, staging)
            if failed is None:
                raise
            raise OutputError(target / failed.name if failed != staging else target,
                              f"cannot be written ({exc.strerror or exc})") from None
        _commit(staging, target, replaces, inputs, adopted)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        remove_created()
        raise
    shutil.rmtree(staging, ignore_errors=True)


def _check_target(target: Path, inputs: Iterable[Path]) -> None:
    if target.name == MANIFEST_NAME or target.name.startswith(_STAGE_PREFIX):
        raise OutputError(target, "the output folder may not have the name of the tool's own files")
    if target.exists() and not target.is_dir():
        raise OutputError(target, "the output folder is an existing file")
    for path in inputs:
        if Path(path).name == MANIFEST_NAME:
            raise OutputError(path, f"an input may not be named {MANIFEST_NAME} (the tool's manifest); rename it")
    manifest = target / MANIFEST_NAME
    if _identity(manifest) is not None and _identity(manifest) in {_identity(p) for p in inputs}:
        raise OutputError(manifest, "is an input of this run; rename it or write the output to another folder")
    if (manifest.exists() or manifest.is_symlink()) and _read_document(target) is None:
        raise OutputError(manifest, "exists and is not this tool's manifest; move it or use another folder")


def _in_target(exc: OutputError, staging: Path, target: Path) -> OutputError:
    """``exc`` naming a staged file by its name in ``target``."""
    if exc.path.parent == staging:
        return OutputError(target / exc.path.name, exc.cause)
    return exc


def _failed_file(exc: OSError, staging: Path) -> Path | None:
    """The staged file (or the stage) an ``OSError`` raised while writing into ``staging`` is about, or None if
    it is about another file (a library's own file: a bug, not the output folder)."""
    for name in (exc.filename, getattr(exc, "filename2", None)):
        if name is None:
            continue
        path = Path(os.fsdecode(name))
        if path == staging or path.parent == staging:
            return path
        return None
    if exc.errno not in STORAGE_ERRNOS:
        return None
    # a write() names no file: it is the one being written, the newest of the stage
    files = [p for p in staging.iterdir() if p.is_file()]
    return max(files, key=lambda p: p.stat().st_mtime_ns) if files else staging


def refuse_foreign(target: Path, names: Iterable[str]) -> None:
    """Raise :class:`OutputError` if a file in ``names`` exists in ``target`` and is not as an earlier run of the
    tool wrote it (it is not in the manifest, or it changed since): for the files a run will write, before its
    work (the stage's commit checks every file again), and for those it writes in place as it goes."""
    target = Path(target)
    _check_target(target, ())
    records = _records(target)
    for name in names:
        path = target / name
        if path.is_dir() and not path.is_symlink():
            raise OutputError(path, "is a folder; the output file cannot replace it")
        if (path.exists() or path.is_symlink()) and not _still_ours(path, records, name):
            raise OutputError(path, _FOREIGN)


def record_live(target: Path, names: Iterable[str]) -> None:
    """Create the files ``names`` in ``target`` (checked first with :func:`refuse_foreign`) and record them in the
    manifest as the tool's before anything is written into them, so a run interrupted while writing them live
    (fly's recording and logs) leaves them listed and a re-run may write them again. The writers must open them
    in place (truncating, not replacing them)."""
    target = Path(target)
    names = [n for n in names if _plain_name(n)]
    refuse_foreign(target, names)
    records = _records(target)
    path = None
    try:
        target.mkdir(parents=True, exist_ok=True)
        for name in names:
            os.close(os.open(target / name, os.O_WRONLY | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666))
            info = os.lstat(target / name)
            records[name] = {"live": True, "ino": info.st_ino, "dev": info.st_dev}
        entries = {n: r for n, r in records.items() if r is not None and (target / n).is_file()}
        fd, temporary = tempfile.mkstemp(prefix=_STAGE_PREFIX, suffix=".partial", dir=target)
        os.close(fd)
        path = Path(temporary)
        _write_manifest(path, entries)
        os.replace(path, target / MANIFEST_NAME)
    except OutputError as exc:
        raise OutputError(target / MANIFEST_NAME, exc.cause) from None
    except OSError as exc:
        raise OutputError(target, f"cannot write into the output folder ({exc.strerror or exc})") from None
    finally:
        if path is not None:
            with contextlib.suppress(OSError):
                path.unlink()
    _sync_folder(target)


def refuse_replacing_inputs(target: Path, names: Iterable[str], inputs: Iterable[Path]) -> None:
    """Raise :class:`OutputError` now if an output named in ``names`` would be one of ``inputs`` (or an input is
    the manifest): a run refuses before its work rather than after it (the stage's commit checks every file
    again)."""
    inputs = list(inputs)
    _check_target(Path(target), inputs)
    protected = {_identity(p) for p in inputs} - {None}
    for name in names:
        if _identity(Path(target) / name) in protected:
            raise OutputError(Path(target) / name, "is an input of this run; write the output to another folder")


def _commit(staging: Path, target: Path, replaces: Callable[[str], bool], inputs: Iterable[Path],
            adopted: Iterable[str] = ()) -> None:
    names = sorted(p.name for p in staging.iterdir())
    inputs = list(inputs)
    _check_target(target, inputs)
    protected = {_identity(p) for p in inputs} - {None}
    records = _records(target)
    for name in names:
        final = target / name
        if final.is_dir() and not final.is_symlink():
            raise OutputError(final, "is a folder; the output file cannot replace it")
        if _identity(final) in protected:
            raise OutputError(final, "is an input of this run; write the output to another folder")
        if (final.exists() or final.is_symlink()) and not _still_ours(final, records, name):
            raise OutputError(final, _FOREIGN)
    stale, changed = [], []
    for name, record in records.items():
        path = target / name
        if not replaces(name) or name in names or _identity(path) in protected:
            continue
        if record is not None and _matches(path, record):
            stale.append(name)
        elif path.exists() or path.is_symlink():
            changed.append(name)
    umask = os.umask(0)
    os.umask(umask)
    written = {}
    try:
        for name in names:
            path = staging / name
            path.chmod(0o666 & ~umask)
            with open(path, "rb") as file:
                os.fsync(file.fileno())
            written[name] = _record(path)
    except OSError as exc:
        raise OutputError(target / name, f"cannot be written ({exc.strerror or exc})") from None
    # (a name listed without its identity is not given one: the manifest forgets it, the file stays)
    kept = {n: r for n, r in records.items() if r is not None and n not in stale and n not in changed
            and n not in names and (target / n).is_file() and _matches(target / n, r)}
    live = {n: _record(target / n) for n in adopted if _plain_name(n) and (target / n).is_file()
            and _still_ours(target / n, records, n)}
    try:
        _write_manifest(staging / MANIFEST_NAME, {**kept, **live, **written})
    except OutputError as exc:
        raise OutputError(target / MANIFEST_NAME, exc.cause) from None
    try:
        for name in names:
            os.replace(staging / name, target / name)
        os.replace(staging / MANIFEST_NAME, target / MANIFEST_NAME)
        for name in stale:
            if _matches(target / name, records[name]):
                (target / name).unlink()
        _sync_folder(target)
    except OSError as exc:
        raise OutputError(target, f"cannot write into the output folder ({exc.strerror or exc})") from None
    for name in changed:
        warnings.warn(f"{target / name}: no longer written, but left in place: it is not as this tool wrote it "
                      "(changed since, or not recorded)", stacklevel=3)


def read_manifest(folder: Path) -> list[str]:
    """The file names the manifest in ``folder`` lists as the tool's (none if there is no valid manifest); names
    that are not one plain file name (``..``, ``a/b``, the manifest itself) are ignored, so a tampered manifest
    removes nothing outside ``folder``."""
    return sorted(_records(folder))


def _read_document(folder: Path) -> dict | None:
    """The manifest's document, or None if there is none or it is not the tool's."""
    path = Path(folder) / MANIFEST_NAME
    try:
        if not path.is_file() or path.is_symlink() or path.stat().st_size > 1_000_000:
            return None
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(document, dict) or document.get("tool") != TOOL or not isinstance(document.get("files"), list):
        return None
    return document


def _records(folder: Path) -> dict[str, dict | None]:
    """The files the manifest lists, each with its recorded identity (None: a manifest of an earlier version,
    which recorded none: trusted for nothing)."""
    document = _read_document(folder)
    if document is None:
        return {}
    files = [n for n in document["files"] if isinstance(n, str) and _plain_name(n)]
    written = document.get("written")
    if written is None:  # an earlier version's manifest: names only
        return dict.fromkeys(files)
    if not isinstance(written, dict):
        return {}
    return {n: written[n] for n in files if isinstance(written.get(n), dict)}


def _still_ours(path: Path, records: dict[str, dict | None], name: str) -> bool:
    """Whether ``path`` is as the tool wrote it: listed with its identity, and still as recorded (a name listed
    without one, by an earlier version's manifest or a hand-edited one, tells nothing of who wrote the file now
    there: it is neither replaced nor removed)."""
    record = records.get(name)
    return record is not None and _matches(path, record)


def _record(path: Path) -> dict:
    """The identity of the file at ``path`` as the manifest records it: size, ``mtime_ns``, inode and content
    digest (SHA-256)."""
    info = os.lstat(path)
    return {"size": info.st_size, "mtime_ns": info.st_mtime_ns, "ino": info.st_ino, "dev": info.st_dev,
            "sha256": _digest(path)}


def _digest(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _matches(path: Path, record: dict) -> bool:
    """Whether the file at ``path`` is still the one ``record`` describes: the same content (size and digest),
    so a copied or moved folder stays the tool's; a file recorded live (not written whole yet), the same inode."""
    try:
        info = os.lstat(path)
        if not stat.S_ISREG(info.st_mode):
            return False
        if record.get("live"):
            return (record.get("ino"), record.get("dev")) == (info.st_ino, info.st_dev)
        return record.get("size") == info.st_size and record.get("sha256") == _digest(path)
    except OSError:
        return False


def _plain_name(name: str) -> bool:
    """One plain file name of ``target`` that is neither the manifest nor a stage."""
    return (name not in ("", ".", "..", MANIFEST_NAME) and "/" not in name and "\\" not in name
            and "\x00" not in name and not name.startswith(_STAGE_PREFIX))


def _write_manifest(path: Path, records: dict[str, dict]) -> None:
    names = sorted(records)
    text = json.dumps({"tool": TOOL, "files": names, "written": {n: records[n] for n in names}}, indent=1) + "\n"
    write_checked(path, text.encode("utf-8"))


def _identity(path: Path) -> tuple[int, int] | None:
    try:
        info = os.stat(path)
    except OSError:
        return None
    return info.st_dev, info.st_ino


def _sync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
