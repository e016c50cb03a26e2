"""The compiled-solver cache: each test is an attack or an accident on it, then the check
that psr still solves a pose and loads nothing it did not verify."""

import ctypes
import hashlib
import os
import shutil
import stat
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from psr import cache as library_cache
from psr import compiled
from psr.design import Design
from psr.forward import forward

ROLL = 14.588  # forward(Design(1, 1), (2.5, 2.0, 2.5)).roll_deg
CHILD = ("from psr.forward import forward; from psr.design import Design; "
         "print(forward(Design(l=1, d=1), [2.5, 2, 2.5]).roll_deg)")


def _name(cc=None):
    cc = cc or compiled.compiler()
    return f"psr_forward_{compiled.cache_key(compiled.source(), cc)}.so"


@pytest.fixture(scope="module")
def good():
    """One real build (name, bytes), copied into each test's cache instead of rebuilding."""
    if compiled.compiler() is None:
        pytest.skip("no C compiler")
    return _name(), compiled.compile_library(compiled.compiler(), compiled.source())


@pytest.fixture(autouse=True)
def fresh_library(monkeypatch):
    monkeypatch.delenv("PSR_NO_COMPILE", raising=False)
    compiled.library.cache_clear()
    yield
    compiled.library.cache_clear()


def _cache(path: Path, monkeypatch, mode=0o700) -> Path:
    path.mkdir(exist_ok=True)
    path.chmod(mode)
    monkeypatch.setenv("PSR_CACHE_DIR", str(path))
    return path


def _seed(cache: Path, name: str, data: bytes, record: bytes | None = None) -> Path:
    (cache / name).write_bytes(data)
    (cache / name).chmod(0o644)
    if record is not None:
        (cache / f"{name}.sha256").write_bytes(record)
        (cache / f"{name}.sha256").chmod(0o644)
    return cache / name


def _record(data: bytes, name: str) -> bytes:
    return f"{hashlib.sha256(data).hexdigest()}  {name}\n".encode()


def _assert_verified(cache: Path, name: str):
    """The cache holds a whole library and a record that matches it."""
    data = (cache / name).read_bytes()
    assert (cache / f"{name}.sha256").read_text().split()[0] == hashlib.sha256(data).hexdigest()
    assert data[:4] == b"\x7fELF" or sys.platform == "darwin"


def _library_with_warnings():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lib = compiled.library()
    return lib, [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]


def _child(cache: Path, **env):
    return subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PSR_CACHE_DIR": str(cache), **env})


@pytest.mark.parametrize("with_record", [True, False], ids=["record", "no-record"])
def test_truncated_library_is_rebuilt_instead_of_crashing(good, tmp_path, monkeypatch, with_record):
    """A truncated .so passes dlopen and dies of SIGBUS later: it must never be loaded."""
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    _seed(cache, name, data[: len(data) // 2], _record(data, name) if with_record else None)
    run = _child(cache)
    assert run.returncode == 0, run.stderr
    assert float(run.stdout) == pytest.approx(ROLL, abs=1e-3)
    _assert_verified(cache, name)
    # A library without a record is from an older psr: rebuilt without a warning.
    assert ("does not match its checksum record" in run.stderr) == with_record


def test_planted_library_with_matching_record_in_world_writable_dir_is_not_loaded(good, tmp_path, monkeypatch):
    name, _ = good
    marker = tmp_path / "planted-code-ran"
    planted_c = tmp_path / "planted.c"
    planted_c.write_text('#include <stdio.h>\n__attribute__((constructor)) static void planted(void) {\n'
                         f'    FILE *f = fopen("{marker}", "w"); if (f) {{ fputs("ran", f); fclose(f); }}\n}}\n')
    planted = tmp_path / "planted.so"
    subprocess.run([compiled.compiler(), "-shared", "-fPIC", "-o", str(planted), str(planted_c)], check=True)
    shared = _cache(tmp_path / "shared", monkeypatch, mode=0o777)
    payload = planted.read_bytes()
    _seed(shared, name, payload, _record(payload, name))

    lib, caught = _library_with_warnings()

    assert not marker.exists()
    assert lib is not None and lib.psr_solve_points
    assert any(f"not using the cache directory {shared}" in m and "writable by group and others" in m
               and "private temporary cache" in m for m in caught), caught
    assert sorted(p.name for p in shared.iterdir()) == [name, f"{name}.sha256"]  # left as it was
    private = library_cache.private_cache_made()
    assert private is not None and stat.S_IMODE(private.stat().st_mode) == 0o700
    _assert_verified(private, name)
    assert forward(Design(1.0, 1.0), (2.5, 2.0, 2.5)).roll_deg == pytest.approx(ROLL, abs=1e-3)
    ctypes.CDLL(str(planted))  # control: loading it is detectable
    assert marker.read_text() == "ran"


@pytest.mark.parametrize("dir_mode, file_mode, why", [
    (0o770, None, "it is writable by group (mode 770)"),
    (0o707, None, "it is writable by others (mode 707)"),
    (0o700, 0o664, "in it is writable by group (mode 664)"),
    (0o700, "symlink", "in it is not a regular file"),
])
def test_writable_cache_is_refused_for_a_private_one(good, tmp_path, monkeypatch, dir_mode, file_mode, why):
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch, mode=0o700)
    if file_mode == "symlink":
        target = _seed(tmp_path, name, data)
        (cache / name).symlink_to(target)
        (cache / f"{name}.sha256").write_bytes(_record(data, name))
    elif file_mode is not None:
        _seed(cache, name, data, _record(data, name)).chmod(file_mode)
    cache.chmod(dir_mode)
    lib, caught = _library_with_warnings()
    assert lib is not None
    assert any(str(cache) in m and why in m for m in caught), caught
    private = library_cache.private_cache_made()
    assert private is not None and (private / name).exists()
    assert forward(Design(1.0, 1.0), (2.5, 2.0, 2.5)).roll_deg == pytest.approx(ROLL, abs=1e-3)


@pytest.mark.skipif(os.geteuid() != 0, reason="chown to another user needs root")
@pytest.mark.parametrize("what", ["dir", "file"])
def test_cache_owned_by_another_user_is_refused(good, tmp_path, monkeypatch, what):
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    library_file = _seed(cache, name, data, _record(data, name))
    os.chown(cache if what == "dir" else library_file, 65534, 65534)
    lib, caught = _library_with_warnings()
    assert lib is not None
    assert any(str(cache) in m and "owned by uid 65534" in m for m in caught), caught


@pytest.mark.parametrize("case", ["wrong-record", "garbage-with-its-record", "record-is-not-a-digest"])
def test_bad_record_or_unloadable_library_is_rebuilt(good, tmp_path, monkeypatch, case):
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    if case == "wrong-record":
        _seed(cache, name, data, b"0" * 64 + f"  {name}\n".encode())
        why = "does not match its checksum record"
    elif case == "garbage-with-its-record":
        garbage = b"not a shared library\n" * 100
        _seed(cache, name, garbage, _record(garbage, name))
        why = "is not an ELF shared library"  # checked before dlopen sees it
    else:
        _seed(cache, name, data, b"\x00" * 200)
        why = "does not match its checksum record"
    lib, caught = _library_with_warnings()
    assert lib is not None
    assert any(why in m and "rebuilt it" in m for m in caught), caught
    assert (cache / name).read_bytes() == data
    _assert_verified(cache, name)


def test_verified_cache_is_loaded_without_building(good, tmp_path, monkeypatch):
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    _seed(cache, name, data, _record(data, name))
    monkeypatch.setattr(compiled, "compile_library", lambda cc, src: pytest.fail("rebuilt a verified library"))
    lib, caught = _library_with_warnings()
    assert lib is not None and caught == []


def test_file_swapped_between_check_and_load_is_not_what_gets_loaded(good, tmp_path, monkeypatch):
    """The loader gets the inode that was hashed, not whatever the name points to by then."""
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    _seed(cache, name, data, _record(data, name))
    load = library_cache.load_fd

    def swap_then_load(fd, path, bind):
        (tmp_path / "swap").write_bytes(b"swapped in after the check\n" * 100)
        os.replace(tmp_path / "swap", path)
        return load(fd, path, bind)

    monkeypatch.setattr(library_cache, "load_fd", swap_then_load)
    monkeypatch.setattr(compiled, "compile_library", lambda cc, src: pytest.fail("loaded the swapped file"))
    lib, caught = _library_with_warnings()
    assert lib is not None and caught == []


@pytest.mark.parametrize("compiler", ["fails", "writes-garbage"])
def test_failed_rebuild_falls_back_to_numpy(good, tmp_path, monkeypatch, compiler):
    _, data = good
    cc = tmp_path / "cc"
    if compiler == "fails":
        cc.write_text("#!/bin/sh\necho 'cc: out of luck' >&2\nexit 1\n")
        why = "could not compile the forward solver (cc: out of luck)"
    else:
        cc.write_text('#!/bin/sh\nwhile [ $# -gt 0 ]; do [ "$1" = -o ] && echo garbage > "$2"; shift; done\n')
        why = "built just now does not load"
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    name = _name(str(cc))
    cache = _cache(tmp_path / "cache", monkeypatch)
    # Corrupted, not truncated: should a regression load it, dlopen fails cleanly instead of
    # killing the test run with SIGBUS (the truncated case runs in a child above).
    _seed(cache, name, bytes(len(data)), _record(data, name))
    with pytest.warns(RuntimeWarning) as caught:
        assert compiled.library() is None
        pose = forward(Design(1.0, 1.0), (2.5, 2.0, 2.5))
    messages = [str(w.message) for w in caught]
    assert any(why in m and "does not match its checksum record" in m and "numpy" in m for m in messages), messages
    assert pose.roll_deg == pytest.approx(ROLL, abs=1e-3)


def test_default_cache_dir_is_created_private(tmp_path, monkeypatch):
    monkeypatch.delenv("PSR_CACHE_DIR", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    notes = []
    path, dfd = library_cache.open_cache(notes)
    os.close(dfd)
    assert path == tmp_path / ".cache" / "psr" and notes == []
    assert stat.S_IMODE(path.stat().st_mode) == 0o700


def test_concurrent_builds_all_get_a_good_library(tmp_path):
    if compiled.compiler() is None:
        pytest.skip("no C compiler")
    cache = tmp_path / "cache"
    env = {**os.environ, "PSR_CACHE_DIR": str(cache)}
    jobs = [subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env) for _ in range(3)]
    for job in jobs:
        out, err = job.communicate(timeout=120)
        assert job.returncode == 0, err
        assert float(out) == pytest.approx(ROLL, abs=1e-3)
        assert "Warning" not in err
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700
    _assert_verified(cache, _name())
    assert not [p for p in cache.iterdir() if p.name.endswith(".tmp")]


# --- the index: a process that finds its library does not generate the C source ------

def _index(cache: Path) -> list[Path]:
    return sorted(cache.glob("psr_forward_index_*"))


def test_a_cached_library_is_found_without_generating_its_source(good, tmp_path, monkeypatch):
    """Generating the source to hash it took 0.3-0.6 s in every process (each sweep job,
    each psr command); the index maps a cheap fingerprint of what the source is made from
    to the library's name."""
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    _seed(cache, name, data, _record(data, name))
    assert compiled.library() is not None
    (index,) = _index(cache)
    assert index.read_text().strip() == name and stat.S_IMODE(index.stat().st_mode) == 0o644
    compiled.library.cache_clear()
    monkeypatch.setattr(compiled, "source", lambda: pytest.fail("generated the source with the library indexed"))
    lib, caught = _library_with_warnings()
    assert lib is not None and caught == []


@pytest.mark.parametrize("content", [b"garbage\n", b"psr_forward_0000000000000000.so\n", b"../../etc/passwd\n",
                                     b"psr_forward_%s.so\n" % (b"f" * 16)],
                         ids=["garbage", "missing library", "a path", "another name"])
def test_a_wrong_index_only_costs_the_source(good, tmp_path, monkeypatch, content):
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    _seed(cache, name, data, _record(data, name))
    other = cache / ("psr_forward_" + "f" * 16 + ".so")
    _seed(cache, other.name, data[: len(data) // 2], _record(data, other.name))  # damaged: record of another file
    compiled.library()
    (index,) = _index(cache)
    index.write_bytes(content)
    compiled.library.cache_clear()
    run = _child(cache)
    assert run.returncode == 0, run.stderr
    assert float(run.stdout) == pytest.approx(ROLL, abs=1e-3)
    assert index.read_text().strip() == name  # rewritten to the library the source names


def test_an_index_writable_by_others_gets_the_cache_refused(good, tmp_path, monkeypatch):
    """The index names the library to load: planted, it must count as planted."""
    name, data = good
    cache = _cache(tmp_path / "cache", monkeypatch)
    _seed(cache, name, data, _record(data, name))
    compiled.library()
    (index,) = _index(cache)
    index.chmod(0o666)
    compiled.library.cache_clear()
    lib, caught = _library_with_warnings()
    assert lib is not None and any("not using the cache directory" in c for c in caught)


def test_the_fingerprint_covers_what_the_source_is_made_from(tmp_path):
    cc = compiled.compiler() or "/usr/bin/cc"
    copies = []
    for f in compiled.SOURCE_INPUTS:
        copy = tmp_path / Path(f).name
        copy.write_bytes(Path(f).read_bytes())
        copies.append(copy)
    base = compiled.source_fingerprint(cc, copies)
    assert base == compiled.source_fingerprint(cc, copies)
    assert base != compiled.source_fingerprint(cc + "x", copies)
    for copy in copies:
        before = copy.read_bytes()
        copy.write_bytes(before + b"\n# edited\n")
        assert compiled.source_fingerprint(cc, copies) != base, copy.name
        copy.write_bytes(before)
    names = {Path(f).name for f in compiled.SOURCE_INPUTS}
    assert {"model.py", "design.py", "compiled.py", "_continuation.c", "_geometry.c"} <= names


def test_a_planted_twin_loop_gets_the_cache_refused(tmp_path, monkeypatch):
    """The twin's compiled loop (psr.twin.servo) lives in the same cache: a psr_twin_ file
    others can write counts as planted, as a psr_forward_ one does, and the loop is built
    privately instead."""
    pytest.importorskip("mujoco")
    from psr.twin import servo

    if compiled.compiler() is None:
        pytest.skip("no C compiler")
    cache = _cache(tmp_path / "cache", monkeypatch)
    planted = cache / ("psr_twin_" + "0" * 16 + ".so")
    planted.write_bytes(b"\x7fELF planted")
    planted.chmod(0o666)
    servo.library.cache_clear()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            loop = servo.library()
    finally:
        servo.library.cache_clear()
    said = [str(w.message) for w in caught]
    assert any("not using the cache directory" in m and "psr_twin_" in m for m in said), said
    assert loop is not None and not list(cache.glob("psr_twin_*.so.sha256"))  # built, but not into that cache
