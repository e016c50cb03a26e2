"""The configured rig of a command and its lookup table: read from the config, found
in the workflow's results or in the commands' private cache, built where missing."""

from __future__ import annotations

import json
import sys

from .options import UsageError

#: The workflow's lookup table (workflow/rules/path.smk): read when it was made for the
#: command's rig, never written by a command without ``--table``.
WORKFLOW_TABLE = "results/lookup_table.npz"


def load_rig(args):
    """The rig of ``args.config`` (with the study's tables ``args.top6``), through psr's
    one config loader (every error names the file and key)."""
    from .. import config
    from ..config import rig_from_config

    cfg = config.load(args.config, check_sources=False)
    return rig_from_config(cfg, args.config, top6=args.top6)


def file_rig(args):
    """The rig a motion file is checked against: the config's (the file must have been
    made for it). There is always one: a header can claim any rig."""
    from pathlib import Path

    if args.config is None and not Path("config.yaml").exists():
        # a file checked against its own header alone proves nothing about the rig
        raise UsageError("no config.yaml here: a motion file is checked against your rig; name its config "
                         "with --config")
    if args.config is None:
        args.config = "config.yaml"
    return load_rig(args)


def inputs(args) -> tuple:
    """The files a command reads: none of them may be one of its outputs."""
    names = ("profile", "file", "config", "table", "top6", "source", "imu")
    found = tuple(getattr(args, n) for n in names if getattr(args, n, None))
    if hasattr(args, "table") and args.table is None:
        found += (WORKFLOW_TABLE,)  # read when it fits the rig: never an output either
    return found


def _table_cache():
    """The directory of the commands' own lookup tables, one per design and grid
    (``$PSR_CACHE_DIR/lookup``, default ``~/.cache/psr/lookup``), or None where it is not
    private to this user: a table planted there would steer the inverse queries."""
    import os
    import stat

    from ..compiled import cache_dir
    from ..files import untrusted

    try:
        root = cache_dir()
        path = root / "lookup"
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        for where in (root, path):
            st = os.stat(where, follow_symlinks=False)
            if not stat.S_ISDIR(st.st_mode) or untrusted(st, str(where)):
                return None
    except (OSError, RuntimeError, KeyError):  # no home directory, or no way to create it
        return None
    return path


def cached_table_path(rig):
    """Where the commands keep the lookup table of ``rig``'s design and grid (None: no
    private cache directory). The name is a digest of what the table depends on."""
    import hashlib

    from .. import lookup

    folder = _table_cache()
    if folder is None:
        return None
    key = hashlib.sha256(json.dumps(lookup.table_meta(rig), sort_keys=True).encode()).hexdigest()[:16]
    return folder / f"table_{key}.npz"


def table(args, rig):
    """The lookup table of ``rig``. With ``--table``: that file, built there if missing or
    made for another design. Without: the workflow's table if it was made for this rig
    (read, never written: another design's stays for the workflow), else the commands'
    own table of this design in the cache directory, built there the first time."""
    from .. import lookup

    if args.table is not None:
        others = tuple(p for p in inputs(args) if p is not args.table)  # the table may be rebuilt in its place
        return lookup.load_or_build(args.table, rig, inputs=others)
    if lookup.is_table(WORKFLOW_TABLE):
        try:
            return lookup.load(WORKFLOW_TABLE, rig)
        except ValueError:  # another design's (or unreadable): the workflow's to rebuild
            pass
    path = cached_table_path(rig)
    if path is None:
        print(f"psr {args.command}: the cache directory is not private to you (PSR_CACHE_DIR): the lookup "
              "table is built for this command only; name a file with --table to keep it", file=sys.stderr)
        return lookup.build(rig)
    return _cached_table(args, path, rig)


def _cached_table(args, path, rig):
    """The table of ``rig`` at ``path`` in the private cache: one that is a symbolic link
    or writable by others is not trusted (built for this command only, the file left to
    its owner); one that is damaged (not a whole psr table: cut off, or not ours) is psr's
    own file and is rebuilt in its place, atomically, with a one-line warning."""
    import os
    import stat

    from .. import lookup
    from ..files import untrusted

    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    if st is not None:
        why = ("is a symbolic link" if stat.S_ISLNK(st.st_mode) else
               "is not a regular file" if not stat.S_ISREG(st.st_mode) else untrusted(st, "it"))
        if why:
            print(f"psr {args.command}: warning: {path}: {why}: not used (a table planted there would steer the "
                  "inverse queries); the lookup table is built for this command only: delete it to let psr keep "
                  "its own", file=sys.stderr)
            return lookup.build(rig)
        if not lookup.is_table(path):
            print(f"psr {args.command}: warning: {path}: psr's cached lookup table is damaged (not a whole psr "
                  "lookup table): rebuilt", file=sys.stderr)
            try:
                os.unlink(path)  # the cache's own file: replaced (the new one written atomically)
            except FileNotFoundError:  # another psr command got there first
                pass
    return lookup.load_or_build(path, rig, inputs=inputs(args))


def solver(args, rig=None):
    """The inverse solver of the command's rig (``rig``, or the config's) on its lookup table."""
    from ..inverse import InverseSolver

    rig = rig or load_rig(args)
    return InverseSolver(rig, table(args, rig))
