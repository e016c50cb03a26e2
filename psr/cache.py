"""The compiled solver's cache: a directory only this user can write, whose libraries are
loaded only when whole and as recorded (:mod:`psr.compiled` builds them).

The cache is ``$PSR_CACHE_DIR`` (default ``~/.cache/psr``, created with mode 0700). A
library ``name`` has beside it ``name.sha256``, its SHA-256 (``sha256sum`` format); it is
loaded only when its bytes match the record and its ELF headers lie inside the file (a
truncated library with a rewritten record would die of SIGBUS). A directory that is not
owned by the current user, or that (or one of its ``psr_forward_*`` or ``psr_twin_*``
files) is writable by group or others, is refused: a library planted there would run as psr; a private
temporary cache serves instead for the life of the process. Every read, write and load
after the check goes through the directory's fd, so renaming or replacing the path
afterwards cannot redirect it.
"""

from __future__ import annotations

import atexit
import ctypes
import hashlib
import os
import re
import secrets
import shutil
import stat
import struct
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .files import untrusted


def cache_dir() -> Path:
    """The compiled code's cache: ``$PSR_CACHE_DIR``, else ``~/.cache/psr``."""
    return Path(os.environ.get("PSR_CACHE_DIR") or Path.home() / ".cache" / "psr")


_private: Path | None = None
_kept_fds: list[int] = []  # fds of loaded libraries, never closed (see load_fd)


def private_cache() -> Path:
    """A cache only this process can write (mkdtemp: mode 0700), removed at exit; made
    on first use, the same directory after."""
    global _private
    if _private is None or not _private.is_dir():
        _private = Path(tempfile.mkdtemp(prefix="psr-cache-"))
        atexit.register(shutil.rmtree, _private, ignore_errors=True)
    return _private


#: The cache's libraries: the forward solver's (psr.compiled) and the twin's loop (psr.twin.servo).
LIBRARY_PREFIXES = ("psr_forward_", "psr_twin_")


def _check_dir(dfd: int) -> str | None:
    """Why the open cache directory ``dfd`` cannot be trusted, or None."""
    why = untrusted(os.fstat(dfd), "it")
    if why:
        return why
    # Files already there could have been planted before the directory became private.
    for name in sorted(os.listdir(dfd)):
        if name.startswith(LIBRARY_PREFIXES):
            st = os.stat(name, dir_fd=dfd, follow_symlinks=False)
            if not stat.S_ISREG(st.st_mode):
                return f"{name} in it is not a regular file"
            why = untrusted(st, f"{name} in it")
            if why:
                return why
    return None


def private_cache_made() -> Path | None:
    """The private cache this process has made (:func:`private_cache`), or None."""
    return _private


def open_cache(notes: list[str]) -> tuple[Path, int]:
    """The cache directory and an fd on it, checked; the private one (with a note) if refused.

    Everything after the check goes through the fd, so renaming or replacing the path
    afterwards cannot redirect a read or a write.
    """
    try:
        path: Path | str = cache_dir()
    except (RuntimeError, KeyError) as err:  # Path.home() with no home directory
        path, why = "~/.cache/psr", f"there is no home directory ({err})"
    else:
        try:
            path.mkdir(mode=0o700, parents=True, exist_ok=True)
            dfd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
        except OSError as err:
            why = f"cannot create or open it ({err.strerror or err})"
        else:
            try:
                why = _check_dir(dfd)
            except OSError as err:
                why = f"cannot read it ({err.strerror or err})"
            if why is None:
                return path, dfd
            os.close(dfd)
    private = private_cache()
    notes.append(f"psr: not using the cache directory {path}: {why}, so a library in it could have "
                 f"been planted; using a private temporary cache ({private}) for this process instead. "
                 "Make the directory private (owned by you, chmod 700) or set PSR_CACHE_DIR")
    return private, os.open(private, os.O_RDONLY | os.O_DIRECTORY)


def _read(dfd: int, name: str, limit: int = -1) -> tuple[int, bytes]:
    """An fd on regular file ``name`` in ``dfd`` (no symlink followed) and its bytes."""
    fd = os.open(name, os.O_RDONLY | os.O_NOFOLLOW, dir_fd=dfd)
    try:
        st = os.fstat(fd)
        why = "it is not a regular file" if not stat.S_ISREG(st.st_mode) else untrusted(st, "it")
        if why:
            raise PermissionError(why)
        with open(fd, "rb", closefd=False) as f:
            return fd, f.read(limit)
    except BaseException:
        os.close(fd)
        raise


def read_small(dfd: int, name: str, limit: int) -> str | None:
    """The text of small file ``name`` in the checked directory ``dfd`` (at most
    ``limit`` bytes, no symlink followed, trusted like a library), or None when it is
    missing, unreadable or not text."""
    try:
        fd, data = _read(dfd, name, limit)
    except OSError:
        return None
    os.close(fd)
    try:
        return data.decode("ascii")
    except UnicodeDecodeError:
        return None


def publish(dfd: int, name: str, data: bytes) -> int:
    """Write ``name`` in the directory open on ``dfd`` atomically (mode 0644); returns an
    fd on the written file.

    Not files.atomic_write: that works by path, and here every step must stay in the one
    checked directory (dir_fd), and the caller needs the written inode itself to load it.
    """
    tmp = f".{name}.{os.getpid()}.{secrets.token_hex(6)}.tmp"
    fd = os.open(tmp, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600, dir_fd=dfd)
    try:
        with open(fd, "wb", closefd=False) as f:
            f.write(data)
        os.fchmod(fd, 0o644)  # whatever the umask: a group-writable file would get the directory refused
        os.fsync(fd)
        os.replace(tmp, name, src_dir_fd=dfd, dst_dir_fd=dfd)
    except BaseException:
        os.close(fd)
        try:
            os.unlink(tmp, dir_fd=dfd)
        except OSError:
            pass
        raise
    try:
        os.fsync(dfd)  # the rename itself survives a power cut
    except OSError:
        pass
    return fd


@contextmanager
def locked(dfd: int, name: str):
    """Hold an exclusive lock on ``name.lock`` (one build at a time); no lock where there is none."""
    try:
        import fcntl
        fd = os.open(name + ".lock", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600, dir_fd=dfd)
    except (ImportError, OSError):
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def kept(fd: int) -> bool:
    """Whether ``fd`` is a loaded library's, kept open for good (:func:`load_fd`)."""
    return fd in _kept_fds


def load_fd(fd: int, path: Path, bind) -> ctypes.CDLL:
    """Load the library open on ``fd`` and ``bind`` it (raises OSError, or AttributeError
    where ``bind`` misses a symbol); ``bind(lib)`` declares its functions' types.

    Through /proc/self/fd/N the loader maps the very inode that was hashed, so swapping
    the file between the check and the load changes nothing, and only its owner (checked:
    this user) could change that inode in place. Without /proc it loads ``path`` and the
    race is left to the checked directory, which only this user can write. The fd is
    never closed: glibc reuses a loaded library whose path string matches, so the number
    must not come back for another file.
    """
    proc = f"/proc/self/fd/{fd}"
    lib = ctypes.CDLL(proc if os.path.exists(proc) else str(path))
    _kept_fds.append(fd)
    return bind(lib)


_DIGEST = re.compile(rb"\s*([0-9a-f]{64})\b")


def elf_problem(data: bytes) -> str | None:
    """Why ``data`` is not a whole ELF shared library, or None (None too off ELF
    platforms). A truncated library whose record was rewritten to match it passes the
    checksum; dlopen maps it, and touching a page beyond its end is SIGBUS, with no
    message. So every segment and section the headers name must lie inside the file."""
    if sys.platform == "darwin" or os.name == "nt":
        return None
    if len(data) < 64 or data[:4] != b"\x7fELF" or data[4] not in (1, 2) or data[5] not in (1, 2):
        return "is not an ELF shared library"
    wide, order = data[4] == 2, "<" if data[5] == 1 else ">"
    try:
        if wide:
            phoff, shoff = struct.unpack_from(order + "QQ", data, 0x20)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", data, 0x36)
            ph, sh = order + "IIQQQQQQ", order + "IIQQQQIIQQ"
        else:
            phoff, shoff = struct.unpack_from(order + "II", data, 0x1C)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", data, 0x2A)
            ph, sh = order + "IIIIIIII", order + "IIIIIIIIII"
        if phnum == 0 or phoff + phnum * phentsize > len(data) or shoff + shnum * shentsize > len(data):
            return f"is truncated ({len(data)} bytes: its headers reach beyond the end)"
        for k in range(phnum):
            f = struct.unpack_from(ph, data, phoff + k * phentsize)
            offset, filesz = (f[2], f[5]) if wide else (f[1], f[4])
            if f[0] == 1 and offset + filesz > len(data):  # PT_LOAD: mapped from the file
                return f"is truncated ({len(data)} bytes; a loaded segment ends at byte {offset + filesz})"
        for k in range(shnum):
            f = struct.unpack_from(sh, data, shoff + k * shentsize)
            kind, offset, size = (f[1], f[4], f[5])
            if kind != 8 and offset + size > len(data):  # not SHT_NOBITS (.bss): in the file
                return f"is truncated ({len(data)} bytes; a section ends at byte {offset + size})"
    except struct.error:
        return f"is truncated ({len(data)} bytes: its headers reach beyond the end)"
    return None


def load_cached(dfd: int, name: str, path: Path, bind) -> tuple[ctypes.CDLL | None, str | None, bool]:
    """(library, None, False) when the cached library ``name`` in the directory open on
    ``dfd`` (its path ``path``) is whole, matches its record and loads (:func:`load_fd`
    with ``bind``), else (None, why, damaged).

    ``why`` is None when nothing is cached; ``damaged`` is False for a library without a
    record (nothing wrong with it, just built by an older psr).
    """
    try:
        fd, data = _read(dfd, name)
    except FileNotFoundError:
        return None, None, False
    except OSError as err:
        return None, f"cannot be read ({err.strerror or err})", True
    try:
        rfd, record = _read(dfd, name + ".sha256", 4096)
        os.close(rfd)
    except FileNotFoundError:
        why, damaged = "has no checksum record", False
    except OSError as err:
        why, damaged = f"has a checksum record that cannot be read ({err.strerror or err})", True
    else:
        # The whole file is hashed before loading: a truncated ELF can pass dlopen and
        # die of SIGBUS later, when the missing pages are touched.
        found = _DIGEST.match(record)
        if found is None or found.group(1).decode() != hashlib.sha256(data).hexdigest():
            why, damaged = f"does not match its checksum record (truncated or corrupted; {len(data)} bytes)", True
        elif elf_problem(data):
            why, damaged = elf_problem(data), True
        else:
            try:
                return load_fd(fd, path, bind), None, False
            except (OSError, AttributeError) as err:
                why, damaged = f"does not load ({err})", True
    if fd not in _kept_fds:
        os.close(fd)
    return None, why, damaged
