"""Reading and writing files without hanging, without unbounded reads, and atomically.

- :func:`read_regular_file` reads a regular file of at most ``max_bytes``: a FIFO, a device,
  a directory or a socket (also behind a symlink) is refused before anything is read, the
  file is opened without blocking (a FIFO without a writer would block ``open``) and the
  opened descriptor is checked again (the path may have been swapped in between);
- :class:`AtomicWriter` writes through a temporary file in the destination's directory,
  created with mode 0666 minus the umask (as ``open`` creates files), and renames it over
  the destination only when the content is complete.
"""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path

from ._core import ArgumentTypeError

#: Default size cap of the files screwjet reads (URDF): 64 MiB.
DEFAULT_MAX_BYTES = 64 * 2**20

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def check_max_bytes(max_bytes) -> int:
    """``max_bytes`` as an int >= 1; an ArgumentTypeError (a TypeError and a ValueError) for
    a wrong type, a ValueError for a wrong value, each naming it."""
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, int):
        raise ArgumentTypeError(
            f"max_bytes: expected an int >= 1, got {max_bytes!r} ({type(max_bytes).__name__})"
        )
    if max_bytes < 1:
        raise ValueError(f"max_bytes: expected an int >= 1, got {max_bytes}")
    return max_bytes


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _describe(path: Path, real: str) -> str:
    return f"'{path}'" if str(path) == real else f"'{path}' (-> '{real}')"


def read_regular_file(path, max_bytes: int = DEFAULT_MAX_BYTES, what: str = "file") -> bytes:
    """The bytes of the regular file ``path`` (symlinks resolved), at most ``max_bytes``.

    Raises
    ------
    ValueError
        The file cannot be opened, is not a regular file (the message says what it is) or
        is larger than ``max_bytes``.
    """
    max_bytes = check_max_bytes(max_bytes)
    path = Path(path)
    real = os.path.realpath(path)
    name = _describe(path, real)
    try:
        # refuse special files before opening them (opening a device can have effects)
        mode = os.stat(real).st_mode
        if not stat.S_ISREG(mode):
            raise ValueError(f"{what} {name} is not a regular file: it is {_kind(mode)}")
        flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0)
        fd = os.open(real, flags | getattr(os, "O_CLOEXEC", 0))
    except OSError as err:
        raise ValueError(f"cannot read {what} {name}: {err.strerror or err}") from None
    try:
        info = os.fstat(fd)  # the opened file, not the path: it may have been replaced
        if not stat.S_ISREG(info.st_mode):
            raise ValueError(f"{what} {name} is not a regular file: it is {_kind(info.st_mode)}")
        if info.st_size > max_bytes:
            raise ValueError(
                f"{what} {name} is {info.st_size} bytes, more than max_bytes={max_bytes}"
            )
        chunks, size = [], 0
        while size <= max_bytes:  # st_size may lie (a growing file): read at most cap + 1
            try:
                chunk = os.read(fd, min(max_bytes + 1 - size, 2**20))
            except OSError as err:
                raise ValueError(f"cannot read {what} {name}: {err.strerror or err}") from None
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > max_bytes:
            raise ValueError(f"{what} {name} is larger than max_bytes={max_bytes}")
        return b"".join(chunks)
    finally:
        os.close(fd)


class AtomicWriter:
    """``with AtomicWriter(path) as fh:`` writes text (bytes with ``binary=True``) atomically.

    The content goes to ``.<name>.<random>.tmp`` in the same directory, created by the
    kernel with mode 0666 & ~umask (``O_CREAT | O_EXCL``), and is fsynced and renamed over
    ``path`` when the block ends without an exception; on any exception (also
    KeyboardInterrupt or a signal handler's exception) the temporary file is removed.
    """

    def __init__(self, path, what: str = "--out", binary: bool = False):
        self.path = Path(path)
        self.what = what
        self.binary = binary
        self.tmp: Path | None = None
        self._fh = None

    def __enter__(self):
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
        for _ in range(100):
            tmp = self.path.parent / f".{self.path.name}.{secrets.token_hex(4)}.tmp"
            try:
                fd = os.open(tmp, flags, 0o666)
            except FileExistsError:
                continue
            except OSError as err:
                raise ValueError(
                    f"{self.what}: cannot write in '{self.path.parent}': {err.strerror or err}"
                ) from None
            break
        else:
            raise ValueError(f"{self.what}: cannot create a temporary file in '{self.path.parent}'")
        self.tmp = tmp
        if self.binary:
            self._fh = os.fdopen(fd, "wb")
        else:
            self._fh = os.fdopen(fd, "w", encoding="utf-8", newline="")
        return self._fh

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                self._fh.flush()
                os.fsync(self._fh.fileno())
            self._fh.close()
            if exc_type is None:
                os.replace(self.tmp, self.path)
        except OSError as err:
            self.tmp.unlink(missing_ok=True)
            raise ValueError(
                f"{self.what}: cannot write '{self.path}': {err.strerror or err}"
            ) from None
        except BaseException:
            self.tmp.unlink(missing_ok=True)
            raise
        if exc_type is not None:
            self.tmp.unlink(missing_ok=True)
        return False


def write_atomically(path, content: str | bytes, what: str = "--out") -> Path:
    """Write ``content`` to ``path`` through :class:`AtomicWriter`; returns the path."""
    with AtomicWriter(path, what, binary=isinstance(content, bytes)) as fh:
        fh.write(content)
    return Path(path)


__all__ = [
    "DEFAULT_MAX_BYTES",
    "AtomicWriter",
    "check_max_bytes",
    "read_regular_file",
    "write_atomically",
]
