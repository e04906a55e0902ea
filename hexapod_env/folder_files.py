"""Files inside a run, sweep or evaluation folder, read and written so the folder cannot be
turned against the user.

A folder the project writes (``hexapod_env.train.train --out``, ``hexapod_env.train.sweep --out``,
``hexapod_env.eval.evaluate --out``) may later be shared, downloaded or tampered with, and what it
holds is read back (``--resume``, evaluation of a model beside its ``run.json``). Every function
here takes the folder (the user's: a symbolic link *to* it is followed, as any path the user names)
and a name relative to it (``"run.json"``, ``"checkpoints/step_64/state.json"``), and:

* walks the name one component at a time from the folder's descriptor (``dir_fd``) with
  ``O_NOFOLLOW``: a symbolic link, ``..`` or an absolute name is refused, so nothing outside the
  folder is read, written or removed through the folder;
* reads regular files only (a FIFO, device or socket is refused without blocking: the file is
  opened with ``O_NONBLOCK`` and checked with ``fstat`` before a byte is read) and at most
  ``max_bytes`` of them;
* writes atomically: a fresh temporary file beside the target (``O_CREAT | O_EXCL``), flushed
  to disk and renamed onto the target, so a reader sees the old file or the new one, never half
  of one; a symbolic link at the target is replaced, never followed; when a write fails (a full
  disk) the temporary file is removed and the target is unchanged.

A file that is refused or cannot be written is a :class:`FolderFileError` (an ``OSError``)
whose message names the file and says why; :func:`is_disk_full` tells a full disk apart.
:func:`lock_inside` is the exclusive OS lock of a folder (``train.lock``, ``sweep.lock``).
Pure standard library (POSIX): the envs, baselines, evaluation and training all import it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import io
import json
import os
import secrets
import shutil
import stat
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

__all__ = [
    "MAX_JSON_BYTES",
    "MAX_LARGE_BYTES",
    "FolderFileError",
    "FolderLockedError",
    "atomic_path",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "copy_file_inside",
    "copy_tree_inside",
    "is_disk_full",
    "kind_inside",
    "list_inside",
    "lock_inside",
    "make_dirs_inside",
    "open_inside",
    "read_bytes_inside",
    "read_json_inside",
    "read_text_inside",
    "relative_name",
    "remove_inside",
    "replace_inside",
]

MAX_JSON_BYTES = 64 * 2**20  # run records, manifests, checkpoint states, evaluations, metrics
MAX_LARGE_BYTES = 8 * 2**30  # models and replay buffers (copied, or read by their loaders)

_DIR_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC
_KINDS = {
    stat.S_IFREG: "file",
    stat.S_IFDIR: "dir",
    stat.S_IFLNK: "symlink",
    stat.S_IFIFO: "fifo",
    stat.S_IFCHR: "device",
    stat.S_IFBLK: "device",
    stat.S_IFSOCK: "socket",
}
_WHAT = {
    "dir": "a folder, not a regular file",
    "symlink": "a symbolic link; links are not followed out of the folder",
    "fifo": "a FIFO (named pipe), not a regular file",
    "device": "a device, not a regular file",
    "socket": "a socket, not a regular file",
    "other": "not a regular file",
}
_MODES = {  # open_inside's modes: os.open flags
    "rb": os.O_RDONLY,
    "r": os.O_RDONLY,
    "a+b": os.O_RDWR | os.O_CREAT | os.O_APPEND,
    "a+": os.O_RDWR | os.O_CREAT | os.O_APPEND,
}


class FolderFileError(OSError):
    """A file of a folder that is refused (a link, not a regular file, too large, a name that
    leaves the folder) or cannot be written; the message names the file and says why.

    Attributes:
        path: the file (the folder joined with the name).
        reason: why, without the path.
    """

    def __init__(self, path: str | os.PathLike, reason: str = "refused", code: int | None = None):
        super().__init__(f"{os.fspath(path)}: {reason}")
        self.path = os.fspath(path)
        self.reason = reason
        self.errno = code

    def __reduce__(self):  # picklable (a Ray worker's error travels to the driver)
        return type(self), (self.path, self.reason, self.errno)


class FolderLockedError(FolderFileError):
    """The folder's lock file is held by another process (``holder``: the pid it wrote)."""

    def __init__(self, path: str | os.PathLike, holder: str = "?"):
        super().__init__(path, f"locked by another process (pid {holder})", errno.EWOULDBLOCK)
        self.holder = holder

    def __reduce__(self):
        return type(self), (self.path, self.holder)


def is_disk_full(exc: BaseException) -> bool:
    """True for the error of a write that found the disk (or the user's quota) full."""
    return isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT)


# --- names and walking ----------------------------------------------------------------------------
def _parts(folder, name) -> list[str]:
    text = os.fspath(name)
    if not isinstance(text, str) or "\0" in text:
        raise FolderFileError(folder, f"{name!r} is not a file name")
    if text in ("", "."):
        return []
    parts = text.split("/")
    if text.startswith("/") or any(p in ("", ".", "..") for p in parts):
        raise FolderFileError(
            os.path.join(os.fspath(folder), text),
            "is not a name inside the folder (absolute, empty, '.' or '..' part); refused",
        )
    return parts


def relative_name(folder: str | os.PathLike, path: str | os.PathLike) -> str:
    """``path`` relative to ``folder`` (lexically: ``folder`` must be a prefix of ``path``)."""
    try:
        rel = Path(os.path.normpath(path)).relative_to(os.path.normpath(folder))
    except ValueError:
        raise FolderFileError(path, f"is not inside {os.fspath(folder)}") from None
    return rel.as_posix()


def _join(folder, parts) -> str:
    return os.path.join(os.fspath(folder), *parts)


def _kind_at(dir_fd: int, part: str) -> str | None:
    try:
        mode = os.lstat(part, dir_fd=dir_fd).st_mode
    except FileNotFoundError:
        return None
    return _KINDS.get(stat.S_IFMT(mode), "other")


def _open_root(folder) -> int:
    try:
        return os.open(os.fspath(folder), os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    except FileNotFoundError:
        raise FolderFileError(folder, "no such folder", errno.ENOENT) from None
    except NotADirectoryError:
        raise FolderFileError(folder, "is not a folder", errno.ENOTDIR) from None
    except OSError as exc:
        raise FolderFileError(folder, f"cannot be opened ({exc.strerror})", exc.errno) from None


def _open_subdir(dir_fd: int, part: str, shown: str, create: bool) -> int:
    """The descriptor of folder ``part`` in ``dir_fd`` (made if ``create``), never a link."""
    for _ in range(2):
        try:
            return os.open(part, _DIR_FLAGS, dir_fd=dir_fd)
        except FileNotFoundError:
            if not create:
                raise FolderFileError(shown, "no such folder", errno.ENOENT) from None
            try:
                os.mkdir(part, 0o777, dir_fd=dir_fd)
            except FileExistsError:
                pass  # made meanwhile: open it
            except OSError as exc:
                raise FolderFileError(
                    shown, f"cannot be created ({exc.strerror})", exc.errno
                ) from exc
        except OSError as exc:
            kind = _kind_at(dir_fd, part)
            if kind == "file":
                raise FolderFileError(shown, "is a file, not a folder", errno.ENOTDIR) from None
            if kind not in (None, "dir"):
                what = _WHAT[kind].replace("a regular file", "a folder")
                raise FolderFileError(shown, f"is {what}", errno.ENOTDIR) from None
            raise FolderFileError(shown, f"cannot be opened ({exc.strerror})", exc.errno) from None
    raise FolderFileError(shown, "appeared and vanished while it was opened")


@contextlib.contextmanager
def _parent(folder, name, create: bool = False) -> Iterator[tuple[int, str, str]]:
    """(descriptor of the folder holding ``name``'s last part, that part, the shown path)."""
    parts = _parts(folder, name)
    if not parts:
        raise FolderFileError(folder, "names the folder itself, not a file in it")
    fd = _open_root(folder)
    try:
        for i, part in enumerate(parts[:-1]):
            sub = _open_subdir(fd, part, _join(folder, parts[: i + 1]), create)
            os.close(fd)
            fd = sub
        yield fd, parts[-1], _join(folder, parts)
    finally:
        os.close(fd)


@contextlib.contextmanager
def _directory(folder, name, create: bool = False) -> Iterator[tuple[int, str]]:
    """(descriptor of the folder ``name`` itself, the shown path)."""
    parts = _parts(folder, name)
    fd = _open_root(folder)
    try:
        for i, part in enumerate(parts):
            sub = _open_subdir(fd, part, _join(folder, parts[: i + 1]), create)
            os.close(fd)
            fd = sub
        yield fd, _join(folder, parts)
    finally:
        os.close(fd)


# --- looking --------------------------------------------------------------------------------------
def kind_inside(folder: str | os.PathLike, name: str | os.PathLike) -> str | None:
    """What ``name`` is, not following a link: ``"file"`` (regular), ``"dir"``, ``"symlink"``,
    ``"fifo"``, ``"device"``, ``"socket"``, ``"other"``, or None when it does not exist (nor a
    folder on its way). A link or non-folder on the way is a :class:`FolderFileError`."""
    try:
        with _parent(folder, name) as (fd, last, _):
            return _kind_at(fd, last)
    except FolderFileError as exc:
        if exc.errno == errno.ENOENT:
            return None
        raise


def list_inside(folder: str | os.PathLike, name: str | os.PathLike = "") -> dict[str, str]:
    """The entries of folder ``name`` (``""``: the folder itself) -> their kind (as
    :func:`kind_inside`; links are reported as ``"symlink"``, not followed); {} when it does
    not exist."""
    try:
        with _directory(folder, name) as (fd, _):
            with os.scandir(fd) as entries:
                return {e.name: _kind_at(fd, e.name) or "other" for e in entries}
    except FolderFileError as exc:
        if exc.errno == errno.ENOENT:
            return {}
        raise


# --- reading --------------------------------------------------------------------------------------
def _open_file(folder, name, flags: int, create_mode: int = 0o666) -> int:
    """A descriptor of the regular file ``name`` (never a link, FIFO, device or socket)."""
    with _parent(folder, name, create=bool(flags & os.O_CREAT)) as (dir_fd, last, shown):
        try:
            fd = os.open(
                last,
                flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC,
                create_mode,
                dir_fd=dir_fd,
            )
        except FileNotFoundError:
            raise FolderFileError(shown, "no such file", errno.ENOENT) from None
        except OSError as exc:
            kind = _kind_at(dir_fd, last)
            if kind not in (None, "file"):
                raise FolderFileError(shown, f"is {_WHAT[kind]}", exc.errno) from None
            raise FolderFileError(shown, f"cannot be opened ({exc.strerror})", exc.errno) from None
        kind = _KINDS.get(stat.S_IFMT(os.fstat(fd).st_mode), "other")
        if kind != "file":
            os.close(fd)
            raise FolderFileError(shown, f"is {_WHAT[kind]}")
        os.set_blocking(fd, True)
        return fd


def open_inside(
    folder: str | os.PathLike,
    name: str | os.PathLike,
    mode: str = "rb",
    max_bytes: int | None = None,
):
    """The regular file ``name`` of ``folder`` as a file object.

    Args:
        folder: the folder (followed if it is a link: it is the user's).
        name: a name relative to it; no part of it may be a link.
        mode: ``"rb"`` / ``"r"`` (read), ``"a+b"`` / ``"a+"`` (read and append, made if
            missing: a lock file). Text modes are UTF-8.
        max_bytes: refuse a file larger than this.
    """
    if mode not in _MODES:
        raise ValueError(f"mode must be one of {sorted(_MODES)}, got {mode!r}")
    fd = _open_file(folder, name, _MODES[mode])
    try:
        size = os.fstat(fd).st_size
        if max_bytes is not None and size > max_bytes:
            raise FolderFileError(
                _join(folder, _parts(folder, name)),
                f"is {size} bytes, more than the {max_bytes} this file may hold; refused",
                errno.EFBIG,
            )
        file_mode = mode.replace("a+", "r+")  # the descriptor was opened with O_APPEND
        if "b" in mode:
            return os.fdopen(fd, file_mode)
        return os.fdopen(fd, file_mode, encoding="utf-8")
    except BaseException:
        os.close(fd)
        raise


def read_bytes_inside(
    folder: str | os.PathLike, name: str | os.PathLike, max_bytes: int = MAX_JSON_BYTES
) -> bytes:
    """The content of the regular file ``name`` (at most ``max_bytes``, else refused)."""
    with open_inside(folder, name, "rb", max_bytes) as fh:
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:  # grew while it was read
        raise FolderFileError(
            _join(folder, _parts(folder, name)), f"holds more than {max_bytes} bytes; refused"
        )
    return data


def read_text_inside(
    folder: str | os.PathLike, name: str | os.PathLike, max_bytes: int = MAX_JSON_BYTES
) -> str:
    """The UTF-8 text of the regular file ``name`` (UnicodeDecodeError if it is not text)."""
    return read_bytes_inside(folder, name, max_bytes).decode("utf-8")


def read_json_inside(
    folder: str | os.PathLike, name: str | os.PathLike, max_bytes: int = MAX_JSON_BYTES
):
    """The JSON data of the regular file ``name``. Access problems are a
    :class:`FolderFileError`; content that is not JSON a ``ValueError`` (``JSONDecodeError``,
    ``UnicodeDecodeError``, or nesting too deep to read)."""
    text = read_text_inside(folder, name, max_bytes)
    try:
        return json.loads(text)
    except RecursionError:
        raise ValueError("JSON nested too deeply to read") from None


# --- writing --------------------------------------------------------------------------------------
def _sync(fd: int) -> None:
    os.fsync(fd)  # the data is on disk before the rename makes it the file


def _write_error(shown: str, exc: OSError) -> FolderFileError:
    if isinstance(exc, FolderFileError):
        return exc
    cause = "the disk is full" if is_disk_full(exc) else exc.strerror or str(exc)
    return FolderFileError(shown, f"cannot be written ({cause}); the file is unchanged", exc.errno)


def _temp_name(last: str) -> str:
    return f".{last}.{secrets.token_hex(4)}.tmp"


def atomic_write(
    folder: str | os.PathLike,
    name: str | os.PathLike,
    write: Callable,
    *,
    text: bool = False,
    newline: str | None = None,
) -> None:
    """Write the file ``name`` atomically: ``write(fh)`` fills a fresh temporary file beside it
    (a binary file object, or UTF-8 text with ``text=True``), which is then flushed to disk and
    renamed onto ``name``. Missing folders on the way are made. A link at ``name`` is replaced,
    not followed. If anything fails, the temporary file is removed, ``name`` is unchanged and
    the error raised (an ``OSError`` of the write as a :class:`FolderFileError` naming
    ``name``). ``write`` may close the file object it is given."""
    with _parent(folder, name, create=True) as (dir_fd, last, shown):
        tmp = _temp_name(last)
        try:
            fd = os.open(
                tmp,
                os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC,
                0o666,
                dir_fd=dir_fd,
            )
        except OSError as exc:
            raise _write_error(shown, exc) from exc
        try:
            try:
                fh: IO[Any] = os.fdopen(os.dup(fd), "wb")
                if text:
                    fh = io.TextIOWrapper(fh, encoding="utf-8", newline=newline)
                with fh:
                    write(fh)
                _sync(fd)
            finally:
                os.close(fd)
            if _kind_at(dir_fd, last) == "dir":
                raise FolderFileError(shown, "is a folder; not replaced by a file")
            os.replace(tmp, last, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
        except BaseException as exc:
            with contextlib.suppress(OSError):
                os.unlink(tmp, dir_fd=dir_fd)
            if isinstance(exc, OSError):
                raise _write_error(shown, exc) from exc
            raise


def atomic_write_bytes(folder: str | os.PathLike, name: str | os.PathLike, data: bytes) -> None:
    """:func:`atomic_write` of ``data``."""
    atomic_write(folder, name, lambda fh: fh.write(data))


def atomic_write_text(
    folder: str | os.PathLike, name: str | os.PathLike, text: str, newline: str | None = None
) -> None:
    """:func:`atomic_write` of UTF-8 ``text``."""
    atomic_write(folder, name, lambda fh: fh.write(text), text=True, newline=newline)


def atomic_write_json(
    folder: str | os.PathLike, name: str | os.PathLike, data, **dumps_kwargs
) -> None:
    """:func:`atomic_write` of ``json.dumps(data, **dumps_kwargs)`` (the text is made before
    the file is touched: data that is not JSON leaves nothing behind)."""
    atomic_write_text(folder, name, json.dumps(data, **dumps_kwargs))


@contextlib.contextmanager
def atomic_path(folder: str | os.PathLike, name: str | os.PathLike) -> Iterator[Path]:
    """A path to write ``name`` through, for writers that take only a path (a figure of
    :mod:`hexapod_env.eval.plots`): it lies in a private temporary folder beside ``name`` (made with
    mode 0700, so nothing is planted in it), and when the block ends without error the regular
    file written there is flushed and renamed onto ``name``; the temporary folder is removed
    either way. The base name is kept (a writer may pick its format by the suffix)."""
    with _parent(folder, name, create=True) as (dir_fd, last, shown):
        stage = _temp_name(last)
        try:
            os.mkdir(stage, 0o700, dir_fd=dir_fd)
        except OSError as exc:
            raise _write_error(shown, exc) from exc
        try:
            yield Path(os.path.dirname(shown)) / stage / last
            stage_fd = os.open(stage, _DIR_FLAGS, dir_fd=dir_fd)
            try:
                fd = os.open(last, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK, dir_fd=stage_fd)
                try:
                    if not stat.S_ISREG(os.fstat(fd).st_mode):
                        raise FolderFileError(shown, "the writer made no regular file")
                    _sync(fd)
                finally:
                    os.close(fd)
                if _kind_at(dir_fd, last) == "dir":
                    raise FolderFileError(shown, "is a folder; not replaced by a file")
                os.replace(last, last, src_dir_fd=stage_fd, dst_dir_fd=dir_fd)
            finally:
                os.close(stage_fd)
        except OSError as exc:
            raise _write_error(shown, exc) from exc
        finally:
            with contextlib.suppress(OSError):
                _remove_at(dir_fd, stage)


def make_dirs_inside(folder: str | os.PathLike, name: str | os.PathLike) -> None:
    """Make folder ``name`` and the missing folders on its way (``mkdir -p`` inside
    ``folder``); a link or file on the way is a :class:`FolderFileError`."""
    with _directory(folder, name, create=True):
        pass


# --- removing, renaming, copying ------------------------------------------------------------------
def _remove_at(dir_fd: int, part: str) -> None:
    """Remove ``part`` of ``dir_fd``: a link or file is unlinked (never followed), a folder
    emptied the same way and removed."""
    kind = _kind_at(dir_fd, part)
    if kind is None:
        return
    if kind != "dir":
        os.unlink(part, dir_fd=dir_fd)
        return
    fd = os.open(part, _DIR_FLAGS, dir_fd=dir_fd)
    try:
        with os.scandir(fd) as entries:
            names = [e.name for e in entries]
        for entry in names:
            _remove_at(fd, entry)
    finally:
        os.close(fd)
    os.rmdir(part, dir_fd=dir_fd)


def remove_inside(folder: str | os.PathLike, name: str | os.PathLike) -> bool:
    """Remove ``name`` (a file, a link -- not what it points to --, or a folder with all it
    holds, links in it removed, not followed); True if there was something to remove."""
    try:
        with _parent(folder, name) as (dir_fd, last, shown):
            if _kind_at(dir_fd, last) is None:
                return False
            try:
                _remove_at(dir_fd, last)
            except OSError as exc:
                raise FolderFileError(
                    shown, f"cannot be removed ({exc.strerror})", exc.errno
                ) from exc
            return True
    except FolderFileError as exc:
        if exc.errno == errno.ENOENT:
            return False
        raise


def replace_inside(folder: str | os.PathLike, src: str | os.PathLike, dst: str | os.PathLike):
    """Rename ``src`` onto ``dst`` (both in ``folder``; a folder onto a missing or empty one)."""
    with _parent(folder, src) as (src_fd, src_last, shown):
        with _parent(folder, dst, create=True) as (dst_fd, dst_last, _):
            try:
                os.replace(src_last, dst_last, src_dir_fd=src_fd, dst_dir_fd=dst_fd)
            except OSError as exc:
                raise FolderFileError(
                    shown, f"cannot be renamed ({exc.strerror})", exc.errno
                ) from exc


def copy_file_inside(
    src_folder: str | os.PathLike,
    src_name: str | os.PathLike,
    dst_folder: str | os.PathLike,
    dst_name: str | os.PathLike,
    max_bytes: int = MAX_LARGE_BYTES,
) -> None:
    """Copy the regular file ``src_name`` of ``src_folder`` to ``dst_name`` of ``dst_folder``
    (written atomically)."""
    with open_inside(src_folder, src_name, "rb", max_bytes) as src:
        atomic_write(dst_folder, dst_name, lambda fh: shutil.copyfileobj(src, fh))


def copy_tree_inside(
    src_folder: str | os.PathLike,
    src_name: str | os.PathLike,
    dst_folder: str | os.PathLike,
    dst_name: str | os.PathLike,
    max_bytes: int = MAX_LARGE_BYTES,
) -> None:
    """Copy folder ``src_name`` of ``src_folder`` to ``dst_name`` of ``dst_folder``, which must
    not exist. Regular files and folders only: a link, FIFO, device or socket in the source is
    a :class:`FolderFileError` (nothing is followed out of the source folder)."""
    src_prefix, dst_prefix = _parts(src_folder, src_name), _parts(dst_folder, dst_name)
    if src_prefix and kind_inside(src_folder, src_name) != "dir":
        kind = kind_inside(src_folder, src_name)
        why = "no such folder" if kind is None else f"is {_WHAT.get(kind, 'a file')}"
        raise FolderFileError(
            _join(src_folder, src_prefix), why.replace("a regular file", "a folder")
        )
    if kind_inside(dst_folder, dst_name) is not None:
        raise FolderFileError(_join(dst_folder, dst_prefix), "exists already; not copied over")

    def copy(rel: list[str]) -> None:
        entries = list_inside(src_folder, "/".join([*src_prefix, *rel]))
        make_dirs_inside(dst_folder, "/".join([*dst_prefix, *rel]))
        for entry, kind in sorted(entries.items()):
            if kind == "dir":
                copy([*rel, entry])
            elif kind == "file":
                copy_file_inside(
                    src_folder,
                    "/".join([*src_prefix, *rel, entry]),
                    dst_folder,
                    "/".join([*dst_prefix, *rel, entry]),
                    max_bytes,
                )
            else:
                shown = _join(src_folder, [*src_prefix, *rel, entry])
                raise FolderFileError(shown, f"is {_WHAT[kind]}; not copied")

    copy([])


# --- locking --------------------------------------------------------------------------------------
def lock_inside(folder: str | os.PathLike, name: str | os.PathLike):
    """Hold an exclusive OS lock on the regular file ``name`` of ``folder`` (made if missing;
    a link there is refused) and write this process's pid into it; returns the open file, whose
    closing -- or the process's end, however it ends -- frees the lock. A lock held by another
    process is a :class:`FolderLockedError` naming the pid that process wrote."""
    fh = open_inside(folder, name, "a+")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.seek(0)
        holder = fh.read(64).strip() or "?"
        fh.close()
        raise FolderLockedError(_join(folder, _parts(folder, name)), holder) from None
    fh.seek(0)
    fh.truncate()
    fh.write(str(os.getpid()))
    fh.flush()
    return fh
