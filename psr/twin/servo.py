"""The twin's integrator loop compiled (``_servo.c``), cached as psr's forward solver is
(:mod:`psr.cache`: a private directory, checksummed, a library planted there refused).

The Python loop of :func:`psr.twin.simulate.run_positions` spent more of a run driving
MuJoCo than MuJoCo spent integrating (about 20 us of numpy per 17 us ``mj_step``); the
same step in C gives the same numbers bit for bit (``tests/test_twin.py``). It is built
against the headers the mujoco wheel ships, for that MuJoCo version, and calls the
``mj_step`` of the libmujoco the bindings loaded. Where it cannot be built (no C
compiler, no headers, ``PSR_NO_COMPILE``), :func:`library` returns None and the twin
runs the Python loop.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import sys
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np

_SOURCE = Path(__file__).with_name("_servo.c")
#: Numbers equal to the Python loop's: no fused multiply-add, no reassociation.
FLAGS = ("-ffp-contract=off", "-fno-fast-math")


def _mujoco_paths(mujoco) -> tuple[Path, Path] | None:
    """(include directory, libmujoco) of the installed mujoco wheel, or None."""
    root = Path(mujoco.__file__).parent
    libs = sorted(root.glob("libmujoco.so*")) or sorted(root.glob("libmujoco*.dylib"))
    include = root / "include"
    if not libs or not (include / "mujoco" / "mjdata.h").is_file():
        return None
    return include, libs[0]


def _bind(lib: ctypes.CDLL) -> ctypes.CDLL:
    dbl = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
    i64 = np.ctypeslib.ndpointer(np.int64, flags="C_CONTIGUOUS")
    i32 = np.ctypeslib.ndpointer(np.int32, flags="C_CONTIGUOUS")
    vp, c_long, c_double = ctypes.c_void_p, ctypes.c_long, ctypes.c_double
    lib.psr_twin_ticks.restype = c_long
    lib.psr_twin_ticks.argtypes = [vp, vp, vp, vp, c_long, c_long, c_long, c_long, dbl, c_double, c_double,
                                   c_double, i64, i64, i64, dbl, dbl, dbl, c_long, dbl, vp, vp, vp, i32, c_long, i64,
                                   vp, ctypes.c_char_p, c_long]
    return lib


class Loop:
    """The compiled loop bound to this process's MuJoCo: ``mj_step`` and ``mj_kinematics``."""

    def __init__(self, lib: ctypes.CDLL, mujoco_lib: ctypes.CDLL):
        self.ticks = lib.psr_twin_ticks
        self.step = ctypes.cast(mujoco_lib.mj_step, ctypes.c_void_p).value
        self.kinematics = ctypes.cast(mujoco_lib.mj_kinematics, ctypes.c_void_p).value
        self.user_error = ctypes.addressof(ctypes.c_void_p.in_dll(mujoco_lib, "mju_user_error"))


@lru_cache(maxsize=None)
def library() -> Loop | None:
    """The compiled loop, or None (with a warning where a build failed) for the Python loop."""
    if os.environ.get("PSR_NO_COMPILE"):
        return None
    from .. import cache as library_cache
    from .. import compiled
    from . import mujoco_module

    mujoco = mujoco_module()
    cc, paths = compiled.compiler(), _mujoco_paths(mujoco)
    if cc is None or paths is None or sys.platform == "win32":
        return None  # psr.compiled warns of a missing compiler; no headers: the Python loop, silently
    include, libmujoco = paths
    src = _SOURCE.read_text()
    key = hashlib.sha256("|".join([src, cc, sys.platform, mujoco.__version__, str(include), *FLAGS]).encode())
    name = f"psr_twin_{key.hexdigest()[:16]}.so"
    notes: list[str] = []
    cache, dfd = library_cache.open_cache(notes)
    try:
        mujoco_lib = ctypes.CDLL(str(libmujoco))  # already loaded by the bindings: the same library
        lib, _, _ = library_cache.load_cached(dfd, name, cache / name, _bind)
        if lib is None:  # not built yet, or damaged: (re)built once, one build at a time
            with library_cache.locked(dfd, name):
                lib, _, _ = library_cache.load_cached(dfd, name, cache / name, _bind)
                if lib is None:
                    lib = _build(cc, src, include, cache, dfd, name, notes)
        return Loop(lib, mujoco_lib) if lib is not None else None
    except OSError as err:
        notes.append(f"psr: the twin's compiled loop does not load ({err}); using the Python loop")
        return None
    finally:
        os.close(dfd)
        for note in notes:
            warnings.warn(note, RuntimeWarning, stacklevel=2)


def _build(cc, src, include, cache, dfd, name, notes):
    from .. import cache as library_cache
    from .. import compiled

    try:
        data = compiled.compile_library(cc, src, flags=(*FLAGS, f"-I{include}"))
    except subprocess.TimeoutExpired:
        notes.append(f"psr: could not compile the twin's loop: {cc} did not finish in time; using the Python loop")
        return None
    except (OSError, subprocess.CalledProcessError) as err:
        detail = getattr(err, "stderr", "") or str(err)
        notes.append(f"psr: could not compile the twin's loop ({detail.strip()[:300]}); using the Python loop")
        return None
    try:
        fd = library_cache.publish(dfd, name, data)
        os.close(library_cache.publish(dfd, name + ".sha256", f"{hashlib.sha256(data).hexdigest()}  {name}\n".encode()))
        path = cache / name
    except OSError:
        private = os.open(library_cache.private_cache(), os.O_RDONLY | os.O_DIRECTORY)
        try:
            fd, path = library_cache.publish(private, name, data), library_cache.private_cache() / name
        finally:
            os.close(private)
    try:
        return library_cache.load_fd(fd, path, _bind)
    except (OSError, AttributeError) as err:
        if not library_cache.kept(fd):
            os.close(fd)
        notes.append(f"psr: the twin's loop built just now does not load ({err}); using the Python loop")
        return None
