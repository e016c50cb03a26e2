"""Files psr reads and writes: one atomic write and one ``# key: value`` header format.

Every file psr writes goes through :func:`atomic_write`: the target's directory opened
once (the one vetted when the command started; a directory swapped for a symlink since
is refused), a temporary file created exclusively (never through a symlink) inside that
descriptor, flushed and fsynced, then renamed over the target within it, so a reader
sees the old file or the whole new one and an interrupted write leaves nothing behind.
It refuses a target that exists and is not a regular file (a device, a directory, a
symlink) and a target that is one of the command's inputs. Under the overwrite rule
(:func:`check_target` with ``kinds``) the rename replaces only what was approved when the
command started: a target then absent is renamed into place only if still absent, an
approved file only if the inode displaced is that very file, still psr's.

Header lines are ``# key: <one line of JSON>`` (``; key: ...`` in G-code): a key is a
plain name and the value's JSON escapes newlines, carriage returns and every control or
non-ASCII character, so no input text can end the line and reach the file as anything
but data.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import stat
from pathlib import Path

from . import signals
from .signals import Interrupted, catch_signals, interrupted, note_interrupt, restore_signals  # noqa: F401 (their home)

KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: The first line of every psr-gcode file (:mod:`psr.motionfile` writes it; here it tells
#: a G-code file psr wrote from any other file).
GCODE_TITLE = "; psr motion file (G-code for Marlin-class boards): sliders on X, Y, Z"

#: Paths :func:`atomic_write` has put in place in this process (for an honest
#: "interrupted" message).
written: list[Path] = []
class FileError(ValueError):
    """A file psr may not write or cannot read; the message names the path."""


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


#: The kinds of file psr writes, told apart by their first bytes (:func:`written_kind`).
KIND_NAMES = {"profile": "a profile", "steps": "a steps file", "gcode": "a G-code file", "mjcf": "a MuJoCo model (MJCF)",
              "figure": "a figure (PNG, GIF, PDF, SVG, JPEG)", "report": "a safety report"}
#: The format line, counted only within the leading header block, where psr writes it:
#: a notes file quoting it on its second line is not psr's.
_FORMAT_LINE = {"profile": (b"#", re.compile(rb'# *format: *"?psr-profile/')),
                "steps": (b"#", re.compile(rb'# *format: *"?psr-steps/')),
                "gcode": (b";", re.compile(rb'; *format: *"?psr-gcode/')),
                "mjcf": (b"<!--", re.compile(rb'<!-- format: psr-mjcf/'))}  # psr.twin.mjcf's first line
_REPORT = re.compile(rb'\A(PASS|FAIL)  [a-z]')
#: A figure is psr's only with matplotlib's producer mark (psr's JPEG and GIF carry it as
#: a comment, plotting.JPEG_MARK / GIF_MARK): any other image is the user's.
_FIGURE_MARK = (re.compile(rb"\A\x89PNG\r\n\x1a\n.*?tEXtSoftware\x00Matplotlib", re.S),
                re.compile(rb"\AGIF8[79]a.*?\x21\xfe.Matplotlib", re.S),
                re.compile(rb"\A\xff\xd8\xff.*?\xff\xfe..Matplotlib", re.S),
                re.compile(rb"\AGIF8[79]a.*?\x21\xfe.psr twin", re.S))  # the twin's clip (psr.twin.simulate)
_PDF_MARK = re.compile(rb"/Producer \(Matplotlib")  # in the info dictionary, near the end
_SVG_MARK = re.compile(rb"<dc:title>Matplotlib v|Created with [Mm]atplotlib")
_TAIL = 1 << 20  # a PDF's info dictionary precedes its xref table (20 bytes an object)


def written_kind(path) -> str | None:
    """The kind of file psr wrote that ``path`` is (a key of :data:`KIND_NAMES`), by its
    format line in the leading header block or the G-code's title on the first line
    (profiles, motion files), matplotlib's producer mark (figures) or its first check
    line (safety reports); None for anything else, or a file that cannot be read."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        return None
    try:
        return _kind_of_fd(fd)
    finally:
        os.close(fd)


def _kind_of_fd(fd: int) -> str | None:
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            return None
        head = os.pread(fd, 16384, 0)
        tail = os.pread(fd, _TAIL, max(0, st.st_size - _TAIL)) if st.st_size > len(head) else head
    except OSError:
        return None
    if head.startswith(b"%PDF-"):
        return "figure" if _PDF_MARK.search(tail) or _PDF_MARK.search(head) else None
    if any(mark.match(head) for mark in _FIGURE_MARK):
        return "figure"
    if head.lstrip().startswith((b"<?xml", b"<svg")) and b"<svg" in head:
        return "figure" if _SVG_MARK.search(head) else None
    if head.startswith(GCODE_TITLE.encode() + b"\n"):
        return "gcode"
    for kind, (prefix, line) in _FORMAT_LINE.items():
        for text in head.split(b"\n"):
            if not text.startswith(prefix):
                break  # the end of the leading header block
            if line.match(text):
                return kind
    return "report" if _REPORT.match(head) else None


def check_target(path, inputs=(), kinds=None, force: bool = False) -> Path:
    """``path`` as a target psr may replace: absent, or a regular file that is none of
    ``inputs``; its directory must exist or be creatable. Raises :class:`FileError`.

    With ``kinds`` (keys of :data:`KIND_NAMES`), an existing file is replaced only if psr
    wrote it as one of them (:func:`written_kind`), or with ``force``: a command's
    ``--out config.yaml`` must not silently replace the config. The rule holds at write
    time too: :func:`atomic_write` replaces only what was approved here (absent, or this
    very file, still of that kind), so a file put there while the command ran is kept.

    Remembers the directory it vetted (the nearest one that exists, by device and inode):
    :func:`atomic_write` writes only into that same directory, so one swapped for a
    symbolic link or another directory while the command ran is refused, not written
    through."""
    path = _vet(path, inputs)
    if kinds and not force and os.path.lexists(path) and written_kind(path) not in kinds:
        what = " or ".join(KIND_NAMES[k] for k in kinds)
        raise FileError(f"{path}: exists and is not {what} psr wrote: not replaced (--force replaces it)")
    # the first vetting stands until the write: a second one (the command's, then the
    # library's) must not accept a directory swapped in between
    key = os.path.abspath(path)
    _vetted.setdefault(key, _directory_of(path))
    if kinds and not force and (key not in _approved or not _approved[key][0]):
        _approved[key] = (tuple(kinds), _identity(path))
    elif key not in _approved or force:
        _approved[key] = ((), None)  # any regular file may be replaced
    return path


def _identity(path) -> tuple[int, int, int, int] | None:
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    except OSError as err:
        raise FileError(f"{path}: cannot write here: {err.strerror}") from None
    return st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns


#: What each target's overwrite check approved: (the kinds it may be, the (device,
#: inode, size, mtime) of the file approved, or None for a target that was absent).
_approved: dict[str, tuple[tuple[str, ...], tuple[int, int, int, int] | None]] = {}


def new_command() -> None:
    """Drop the approvals of an earlier command in this process (one that failed
    before it wrote): each command's overwrite check is its own."""
    _approved.clear()


def forget(paths) -> None:
    """Drop what :func:`check_target` remembered of targets that will not be written (a
    refused export), so a later command vets their directories afresh."""
    for path in paths:
        _vetted.pop(os.path.abspath(path), None)
        _approved.pop(os.path.abspath(path), None)


#: The directory each target was vetted in: (the nearest existing directory, the
#: components below it still to create, its (device, inode)).
_vetted: dict[str, tuple[Path, tuple[str, ...], tuple[int, int]]] = {}


def _directory_of(path: Path) -> tuple[Path, tuple[str, ...], tuple[int, int]]:
    below, folder = [], path.parent
    while True:
        try:
            st = os.stat(folder)  # followed: a symbolic link the user made is theirs
        except FileNotFoundError:
            if folder.parent == folder:
                raise FileError(f"{path.parent}: cannot create the directory: no existing folder above it") from None
            below.append(folder.name)
            folder = folder.parent
            continue
        except OSError as err:
            raise FileError(f"{folder}: cannot write here: {err.strerror}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise FileError(f"{folder}: cannot create the directory: it is a file")
        return folder, tuple(reversed(below)), (st.st_dev, st.st_ino)


def _vet(path, inputs=()) -> Path:
    text = os.fspath(path)
    if text.endswith(("/", os.sep)):  # Path() would drop the slash and write a file of that name
        raise FileError(f"{text}: names a directory (it ends in '/'); name the file to write")
    path = Path(path)
    if str(path) == "" or path.name in ("", ".", ".."):
        raise FileError(f"{str(path)!r}: not a file name")
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    except OSError as err:
        raise FileError(f"{path}: cannot write here: {err.strerror}") from None
    _refuse_kind(path, st)
    for source in inputs:
        if source is None:
            continue
        same = (_same_file(path, Path(source)) if st is not None
                else os.path.realpath(path) == os.path.realpath(source))  # an input this command will write first
        if same:
            raise FileError(f"{path}: is an input of this command ({source}); write the output elsewhere")
    return path


def _refuse_kind(path, st) -> None:
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a symbolic link" if stat.S_ISLNK(st.st_mode)
                else "a device or special file")
        raise FileError(f"{path}: exists and is {kind}, not a regular file: psr replaces only regular files")


_DIR_FLAGS = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | getattr(os, "O_CLOEXEC", 0)


def _open_directory(path: Path, vetted) -> int:
    """A descriptor of the directory ``path`` was vetted in, creating what is missing
    below it; every later step happens inside this descriptor, so a name swapped after
    it is opened changes nothing. Raises :class:`FileError` for a directory that is no
    longer the one vetted, or a created component that became a symbolic link."""
    folder, below, identity = vetted
    try:
        fd = os.open(folder, _DIR_FLAGS)
    except OSError as err:
        raise FileError(f"{folder}: cannot write here: {err.strerror}") from None
    try:
        st = os.fstat(fd)
        if (st.st_dev, st.st_ino) != identity:
            raise FileError(f"{folder}: the directory was replaced while psr ran (by a symbolic link or another "
                            f"directory): nothing written to {path}")
        for name in below:
            try:
                os.mkdir(name, 0o777, dir_fd=fd)
            except FileExistsError:
                pass
            except OSError as err:
                raise FileError(f"{path.parent}: cannot create the directory: {err.strerror}") from None
            try:  # a component created here is never followed as a link planted since
                inner = os.open(name, _DIR_FLAGS | getattr(os, "O_NOFOLLOW", 0), dir_fd=fd)
            except OSError as err:
                raise FileError(f"{path.parent}: cannot create the directory: {name!r} is not a directory "
                                f"psr made ({err.strerror})") from None
            os.close(fd)
            fd = inner
        return fd
    except BaseException:
        os.close(fd)
        raise


def atomic_write(path, data: str | bytes, inputs=()) -> Path:
    """Write ``data`` to ``path`` atomically (see the module docstring); returns the path.

    The directory is opened once (the one :func:`check_target` vetted, if it did): the
    temporary file is created, checked and renamed inside that descriptor.
    Raises :class:`FileError` for a target psr may not replace or cannot write; on any
    exception (an interrupt included) no temporary file is left and the target is as it was.
    """
    path = _vet(path, inputs)
    key = os.path.abspath(path)
    vetted = _vetted.get(key) or _directory_of(path)
    payload = data.encode() if isinstance(data, str) else bytes(data)
    dir_fd = _open_directory(path, vetted)
    tmp = None
    try:
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
        for _ in range(100):
            # O_CREAT | O_EXCL | O_NOFOLLOW: a name planted in advance, a symlink above
            # all, is never opened
            name = f".{path.name}.{secrets.token_hex(4)}.tmp"
            try:
                fd = os.open(name, flags, 0o600, dir_fd=dir_fd)
                tmp = name
                break
            except FileExistsError:
                continue
            except OSError as err:
                raise FileError(f"{path}: cannot write here: {err.strerror}") from None
        else:
            raise FileError(f"{path}: cannot write here: no free temporary name")
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
            os.fchmod(f.fileno(), 0o644 & ~_umask())
        _still_replaceable(path, dir_fd, inputs)  # nothing has taken the name's place meanwhile
        if signals.interrupted() is not None:
            raise Interrupted(signals.interrupted())
        kinds, identity = _approved.get(key, ((), None))
        if not kinds:  # no overwrite rule for this target (or --force)
            os.replace(tmp, path.name, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
        else:
            _replace_approved(path, tmp, dir_fd, kinds, identity)
        tmp = None
        written.append(path)
        _approved.pop(key, None)
        if _vetted.get(key) is vetted:
            _vetted.pop(key, None)
        try:
            os.fsync(dir_fd)  # the rename itself survives a power cut
        except OSError:
            pass
    except BaseException:
        if tmp is not None:
            try:
                os.unlink(tmp, dir_fd=dir_fd)
            except OSError:
                pass
        raise
    finally:
        os.close(dir_fd)
    return path


def _still_replaceable(path: Path, dir_fd: int, inputs) -> None:
    """The target's name, in the opened directory, is still absent or a regular file that
    is none of the inputs."""
    try:
        st = os.stat(path.name, dir_fd=dir_fd, follow_symlinks=False)
    except FileNotFoundError:
        return
    except OSError as err:
        raise FileError(f"{path}: cannot write here: {err.strerror}") from None
    _refuse_kind(path, st)
    for source in inputs:
        if source is None:
            continue
        try:
            other = os.stat(source)
        except OSError:
            continue
        if (other.st_dev, other.st_ino) == (st.st_dev, st.st_ino):
            raise FileError(f"{path}: is an input of this command ({source}); write the output elsewhere")


def _appeared(path: Path) -> FileError:
    return FileError(f"{path}: appeared while psr ran (absent when the command started): "
                     "not replaced (--force replaces it)")


def _replace_approved(path: Path, tmp: str, dir_fd: int, kinds, identity) -> None:
    """Rename ``tmp`` over ``path`` only if the name still holds what the overwrite check
    approved: nothing (an atomic no-replace rename), or the very file, still of one of
    ``kinds`` (swapped in atomically and checked, swapped back if it is not). Where the
    OS has neither, the check runs just before the rename."""
    if identity is None:
        try:
            _rename_noreplace(tmp, path.name, dir_fd)
        except FileExistsError:
            raise _appeared(path) from None
        return
    try:
        swapped = renameat2(tmp, path.name, dir_fd, _RENAME_EXCHANGE)
    except FileNotFoundError:  # the approved file was removed meanwhile: nothing to keep
        _replace_approved(path, tmp, dir_fd, kinds, None)
        return
    if swapped:  # the old file now sits at tmp's name: judge exactly what was replaced
        problem = _not_approved(path, tmp, dir_fd, kinds, identity)
        if problem is not None:
            try:  # the user's file back; ours (now at tmp's name) is removed
                renameat2(tmp, path.name, dir_fd, _RENAME_EXCHANGE)
            except OSError:
                os.replace(tmp, path.name, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
            raise problem
        os.unlink(tmp, dir_fd=dir_fd)
        return
    problem = _not_approved(path, path.name, dir_fd, kinds, identity)
    if problem is not None:
        raise problem
    os.replace(tmp, path.name, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)


def _not_approved(path: Path, name: str, dir_fd: int, kinds, identity) -> FileError | None:
    what = " or ".join(KIND_NAMES[k] for k in kinds)
    changed = FileError(f"{path}: changed while psr ran (no longer {what} psr wrote, as checked at "
                        "the start): not replaced (--force replaces it)")
    try:
        fd = os.open(name, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
                     | getattr(os, "O_CLOEXEC", 0), dir_fd=dir_fd)
    except FileNotFoundError:
        return _appeared(path) if identity is None else None
    except OSError:
        return changed
    try:
        st = os.fstat(fd)
        if (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns) != identity or _kind_of_fd(fd) not in kinds:
            return changed
        return None
    finally:
        os.close(fd)


_RENAME_NOREPLACE, _RENAME_EXCHANGE = 1, 2
_libc = None


def renameat2(src: str, dst: str, dir_fd: int, flags: int) -> bool:
    """Linux's renameat2 within ``dir_fd``: True if done, False where the OS or the file
    system has no renameat2 (or not this flag); raises the OSError it reports. Every
    no-replace and exchange rename of :func:`atomic_write` goes through it (a test
    replaces it by ``lambda *a: False`` to be an OS without it)."""
    global _libc
    if _libc is None:
        import ctypes
        import ctypes.util

        try:
            _libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
            _libc.renameat2.argtypes = (ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                        ctypes.c_uint)
        except (OSError, AttributeError):
            _libc = False
    if not _libc:
        return False
    import ctypes
    import errno

    if _libc.renameat2(dir_fd, os.fsencode(src), dir_fd, os.fsencode(dst), flags) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), dst)


def _rename_noreplace(src: str, dst: str, dir_fd: int) -> None:
    """Rename ``src`` to ``dst`` unless ``dst`` exists (FileExistsError): renameat2's
    RENAME_NOREPLACE, else a hard link and an unlink (also atomic), else a check just
    before the rename."""
    if renameat2(src, dst, dir_fd, _RENAME_NOREPLACE):
        return
    try:
        os.link(src, dst, src_dir_fd=dir_fd, dst_dir_fd=dir_fd, follow_symlinks=False)
    except FileExistsError:
        raise
    except OSError:  # no hard links here (some network and FAT file systems)
        try:
            os.stat(dst, dir_fd=dir_fd, follow_symlinks=False)
            raise FileExistsError(dst)
        except FileNotFoundError:
            pass
        os.rename(src, dst, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
        return
    os.unlink(src, dir_fd=dir_fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def read_regular(path, max_bytes: int, what: str = "file", head: int | None = None) -> bytes:
    """The bytes of a regular file (at most ``head`` of them, if given), refusing
    anything else: a directory, a FIFO (which would block), a device (``/dev/zero``
    never ends), a file larger than ``max_bytes``. Raises :class:`FileError` naming it."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO must not block the open
    except OSError as err:
        raise FileError(f"{path}: cannot read the {what}: {err.strerror}") from None
    try:
        st = os.fstat(fd)  # of what was opened, not of what the name pointed at a moment before
        if not stat.S_ISREG(st.st_mode):
            kind = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file (a FIFO, device or socket)"
            raise FileError(f"{path}: cannot read the {what}: it is {kind}")
        if head is None and st.st_size > max_bytes:
            raise FileError(f"{path}: {st.st_size:,} bytes is too large for a {what} (at most {max_bytes:,})")
        chunks, left = [], head if head is not None else max_bytes + 1
        while left > 0:  # one read of the known size first (1 MB reads copied a 78 MB table once more)
            chunk = os.read(fd, min(left, 1 << 20 if chunks else st.st_size + 1))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        data = b"".join(chunks)
        if head is None and len(data) > max_bytes:
            raise FileError(f"{path}: larger than a {what} can be (at most {max_bytes:,} bytes)")
        return data
    except OSError as err:
        raise FileError(f"{path}: cannot read the {what}: {err.strerror}") from None
    finally:
        os.close(fd)


#: A CSV table psr reads whole (the study's top6, study.csv) is at most this large.
MAX_TABLE_BYTES = 256 * 2**20


def read_csv_table(path, what: str = "table"):
    """A pandas DataFrame of the CSV at ``path``, read through :func:`read_regular` (a
    FIFO, a directory or a device is refused, never opened for pandas to block on)."""
    import io

    import pandas as pd

    return pd.read_csv(io.BytesIO(read_regular(path, MAX_TABLE_BYTES, what)))


def header_lines(meta: dict, prefix: str = "#") -> list[str]:
    """``prefix key: json`` lines (no newline) for a mapping; refuses keys that are not
    plain names."""
    lines = []
    for key, value in meta.items():
        if not isinstance(key, str) or not KEY.match(key):
            raise FileError(f"header key {key!r} is not a plain name ([A-Za-z_][A-Za-z0-9_]*)")
        lines.append(f"{prefix} {key}: {json.dumps(value, ensure_ascii=True, allow_nan=False)}")
    return lines


class _HeaderValue(ValueError):
    """A header value that is JSON psr must not read as another value: a key given twice
    in an object (json keeps the last, silently), a number longer than Python reads."""


#: The most digits a header integer may have: Python's limit on int conversion.
MAX_INT_DIGITS = 4300


def _unique(pairs):
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise _HeaderValue(f"key {key!r} is given twice in its JSON object")
        seen[key] = value
    return seen


def _int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise _HeaderValue(f"its number has {digits} digits (at most {MAX_INT_DIGITS})")
    return int(text)


def parse_header_line(line: str, prefix: str = "#") -> tuple[str, object] | None:
    """``(key, value)`` of a header line, or None for a line that is no ``key: value``
    (a comment). A value that is not JSON is kept as its text (files of other tools);
    JSON psr cannot take as it is written (a key twice in an object, an integer of more
    than :data:`MAX_INT_DIGITS` digits) raises :class:`FileError` (:func:`parse_header`
    names its line)."""
    text = line.rstrip("\r\n")
    if not text.startswith(prefix):
        return None
    text = text[len(prefix):].strip()
    key, sep, value = text.partition(":")
    key = key.strip()
    if not sep or not KEY.match(key):
        return None
    value = value.strip()
    try:
        return key, json.loads(value, parse_constant=_no_constant, object_pairs_hook=_unique, parse_int=_int)
    except _HeaderValue as err:
        raise FileError(f"header key {key!r}: {err}") from None
    except (ValueError, RecursionError):  # not JSON, NaN / Infinity (not JSON either), nested too deep
        return key, value


def _no_constant(name):
    raise ValueError(f"{name} is not JSON")


def parse_header(lines, prefix: str = "#", where: str = "file") -> tuple[dict, int]:
    """The leading header of a file's lines: ``(meta, k)`` with ``k`` the index of the
    first line after it. Lines with the prefix that are no ``key: value`` and blank lines
    are skipped; a key given twice is refused, naming its line."""
    meta, k = {}, 0
    while k < len(lines) and (lines[k].startswith(prefix) or not lines[k].strip()):
        try:
            item = parse_header_line(lines[k], prefix)
        except FileError as err:
            raise FileError(f"{where}, line {k + 1}: {err}") from None
        if item is not None:
            if item[0] in meta:
                raise FileError(f"{where}, line {k + 1}: header key {item[0]!r} is given twice")
            meta[item[0]] = item[1]
        k += 1
    return meta, k


def untrusted(st: os.stat_result, what: str) -> str | None:
    """Why a file or directory with this stat may have been written by someone else, or None."""
    if st.st_uid != os.geteuid():
        return f"{what} is owned by uid {st.st_uid}, not by the current user (uid {os.geteuid()})"
    writable = [who for who, bit in (("group", stat.S_IWGRP), ("others", stat.S_IWOTH)) if st.st_mode & bit]
    if writable:
        return f"{what} is writable by {' and '.join(writable)} (mode {stat.S_IMODE(st.st_mode):o})"
    return None
