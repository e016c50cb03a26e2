"""The high-fidelity lookup table and the paper's three-axis interpolation (Section VI, Eq. 17).

The table solves the rig's design on a fine grid of relative slider heights (slider 1
at 2.5 r, sliders 2 and 3 from 0 to 5 r in ``increments`` steps, 0.005 r by default) by
the forward solver's continuation, and keeps every solved point: heights, roll, pitch,
yaw, the centre's height, the corners, and whether the rig's constraints hold there.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from .files import FileError, atomic_write, read_regular
from .forward import solve_grid, evaluate_pose
from .rig import Rig
from .constraints import holds
from .workspace import SliderGrid

FORMAT = "psr-lookup-table/1"


class OutOfTable(ValueError):
    """A desired pose lies outside the lookup table's workspace."""


@dataclass(eq=False)
class LookupTable:
    """Solved points of the fine grid.

    ``index`` (n, n) maps grid point (i, j) to its row in the per-point arrays, -1 where
    there is no solution. Lengths in units of r, angles in degrees.
    """

    meta: dict
    grid: SliderGrid
    index: np.ndarray
    heights: np.ndarray  # (k, 3)
    roll_deg: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray
    center_z: np.ndarray
    corners: np.ndarray  # (k, 9)
    valid: np.ndarray  # (k,) the rig's constraints hold

    def __post_init__(self):
        rows = np.nonzero(self.valid)[0]
        self._rows = rows
        self._tree = cKDTree(np.stack([self.roll_deg[rows], self.pitch_deg[rows]], axis=1))
        ij = np.argwhere(self.index >= 0)
        self._ij = np.empty((len(self.heights), 2), np.int64)
        self._ij[self.index[ij[:, 0], ij[:, 1]]] = ij
        # typical spacing of the workspace's points in the roll-pitch plane (a sample of them)
        sample = self._tree.data[:: max(1, len(rows) // 2000)]
        self.resolution_deg = float(np.median(self._tree.query(sample, k=2)[0][:, 1])) if len(rows) > 1 else 0.0

    @property
    def step(self) -> float:
        return self.grid.step

    def beyond(self, distance_deg) -> np.ndarray:
        """How far (deg) a pose at ``distance_deg`` from its nearest valid table point lies
        outside the workspace: 0 within two table spacings of it, the distance beyond."""
        d = np.asarray(distance_deg, float)
        return np.where(d > 2 * self.resolution_deg, d, 0.0)

    def nearest(self, roll_deg, pitch_deg) -> tuple[np.ndarray, np.ndarray]:
        """Row and distance (deg) of the nearest valid table point to each desired pose."""
        query = np.stack([np.atleast_1d(np.asarray(roll_deg, float)), np.atleast_1d(np.asarray(pitch_deg, float))], 1)
        if not np.all(np.isfinite(query)):
            raise OutOfTable("desired roll and pitch must be finite")
        dist, k = self._tree.query(query)
        if np.any(k >= len(self._rows)):  # so far off that the tree's distances overflow
            raise OutOfTable("desired roll and pitch are far outside any workspace (degrees)")
        return self._rows[k], dist

    def interpolate(self, roll_deg, pitch_deg) -> dict[str, np.ndarray]:
        """Eq. 17: slider heights (relative, unit of r) for desired (roll, pitch), shape (m,).

        From the nearest valid table point w_n (heights s_n), each slider i moved alone by
        one increment reaches table pose w_i (slider 1 alone is sliders 2 and 3 together
        the other way); then s*_i = s_n,i + (2/3) <w_d - w_n, w_i - w_n> / |w_i - w_n|^2 dh.
        Where w_i is off the table the step is taken the other way. The centre's height
        is interpolated with the same weights.

        Returns dict with ``heights`` (m, 3), ``center_z`` (m,), ``nearest`` (m,) rows,
        ``nearest_distance_deg`` (m,).
        """
        wd = np.stack([np.atleast_1d(np.asarray(roll_deg, float)), np.atleast_1d(np.asarray(pitch_deg, float))], 1)
        if not np.all(np.isfinite(wd)):
            raise OutOfTable("desired roll and pitch must be finite")
        rows, dist = self.nearest(wd[:, 0], wd[:, 1])
        ij = self._ij[rows]
        wn = np.stack([self.roll_deg[rows], self.pitch_deg[rows]], 1)
        heights = self.heights[rows].copy()
        center = self.center_z[rows].copy()
        n = self.index.shape[0]
        dh = self.step
        # slider 2: (i+1, j); slider 3: (i, j+1); slider 1: (i-1, j-1), i.e. +dh on slider 1
        for slider, (di, dj) in ((0, (-1, -1)), (1, (1, 0)), (2, (0, 1))):
            other = np.full(len(rows), -1)
            sign = np.ones(len(rows))
            for s in (1, -1):
                ti, tj = ij[:, 0] + s * di, ij[:, 1] + s * dj
                inside = (ti >= 0) & (ti < n) & (tj >= 0) & (tj < n)
                cand = np.full(len(rows), -1)
                cand[inside] = self.index[ti[inside], tj[inside]]
                take = (other < 0) & (cand >= 0)
                other[take], sign[take] = cand[take], s
            ok = other >= 0
            wi = np.stack([self.roll_deg[other], self.pitch_deg[other]], 1)
            step = wi - wn
            norm2 = np.einsum("ij,ij->i", step, step)
            ok &= norm2 > 0
            weight = np.zeros(len(rows))
            weight[ok] = (2.0 / 3.0) * np.einsum("ij,ij->i", (wd - wn)[ok], step[ok]) / norm2[ok]
            heights[:, slider] += weight * sign * dh
            center += weight * (self.center_z[np.where(ok, other, rows)] - self.center_z[rows])
        return {"heights": heights, "center_z": center, "nearest": rows, "nearest_distance_deg": dist}

    def save(self, path, inputs=()) -> None:
        """Write the table as .npz with its design and grid in ``meta`` (atomically), to a
        path that is absent or already holds a psr lookup table (nothing else is replaced)."""
        path = Path(path)
        if path.exists() and not is_table(path):
            raise FileError(f"{path}: exists and is not a psr lookup table: refusing to replace it "
                            "(name a new --table file)")
        buf = io.BytesIO()
        np.savez(buf, meta=json.dumps(self.meta), index=self.index, heights=self.heights, roll_deg=self.roll_deg,
                 pitch_deg=self.pitch_deg, yaw_deg=self.yaw_deg, center_z=self.center_z, corners=self.corners,
                 valid=self.valid)
        atomic_write(path, buf.getvalue(), inputs=inputs)


def is_table(path) -> bool:
    """Whether ``path`` is (or is a symbolic link to) a regular file holding a psr lookup
    table (of any design)."""
    try:
        if not Path(path).is_file():  # follows a link: one to a table is a table
            return False
        with np.load(path, allow_pickle=False) as z:
            return json.loads(str(z["meta"])).get("format") == FORMAT
    except Exception:  # any unreadable or foreign file is simply not a table
        return False


def table_meta(rig: Rig) -> dict:
    """What a lookup table records of the rig it was made for: a table whose ``meta``
    differs was made for another design (or grid)."""
    d = rig.design
    c = rig.constraints
    return {"format": FORMAT, "l_r": d.l, "d_r": d.d, "gamma_deg": d.gamma_deg,
            "ball_joint_limit_deg": d.ball_joint_limit_deg, "eq14": c.eq14, "eq16": c.eq16,
            "grid": {"h1": 2.5, "lo": 0.0, "hi": 5.0, "n": rig.lookup_increments + 1}}


def build(rig: Rig) -> LookupTable:
    """Solve the rig's design on the fine grid (by continuation from the home pose)."""
    from . import progress

    meta = table_meta(rig)
    g = meta["grid"]
    grid = SliderGrid(h1=g["h1"], lo=g["lo"], hi=g["hi"], n=g["n"])
    h = grid.heights
    with progress.phases(f"lookup table {g['n']} x {g['n']}", 3) as bar:
        bar.phase("solving the grid")
        sol = solve_grid(rig.design, h, h, grid.h1)
        index = np.full(sol.solved.shape, -1, np.int64)
        index[sol.solved] = np.arange(int(sol.solved.sum()))
        heights = sol.heights[sol.solved]
        corners = sol.corners[sol.solved].reshape(-1, 9)
        bar.phase("poses")
        pose = evaluate_pose(rig.design, corners, heights)
        bar.phase("constraints")
        valid = holds(pose, rig.constraints, rig.design.ball_joint_limit_deg)
    return LookupTable(meta, grid, index, heights, pose["roll_deg"], pose["pitch_deg"], pose["yaw_deg"],
                       pose["center"][:, 2], corners, valid)


def load(path, rig: Rig | None = None) -> LookupTable:
    """Read a table written by :meth:`LookupTable.save`; with ``rig``, refuse one made for
    another design. Every array is checked for its shape, type and range first: a file
    with the right header and wrong contents is refused, not used."""
    path = Path(path)
    data = read_regular(path, MAX_TABLE_BYTES, "lookup table")
    try:
        arrays = _stored_arrays(data, _ARRAYS + ("meta",))
        meta = json.loads(str(arrays.pop("meta")))
    except Exception:  # noqa: BLE001 - whatever numpy or json raise, it is no table of ours
        raise ValueError(f"{path}: not a psr lookup table (unreadable as one)") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ValueError(f"{path}: not a psr lookup table (format {meta.get('format') if isinstance(meta, dict) else meta!r})")
    if rig is not None and meta != table_meta(rig):
        raise ValueError(f"{path}: made for another design or grid ({meta}); rebuild it")
    try:
        g = meta["grid"]
        grid = SliderGrid(h1=g["h1"], lo=g["lo"], hi=g["hi"], n=g["n"])
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{path}: not a psr lookup table (its grid is {meta.get('grid')!r})") from None
    _check_arrays(path, grid, arrays)
    return LookupTable(meta, grid, arrays["index"], arrays["heights"], arrays["roll_deg"], arrays["pitch_deg"],
                       arrays["yaw_deg"], arrays["center_z"], arrays["corners"], arrays["valid"])


def _stored_arrays(data: bytes, names) -> dict[str, np.ndarray]:
    """The arrays ``names`` of the .npz held in ``data``, as np.load gives them. Each
    member :meth:`LookupTable.save` stores (uncompressed) is read where it lies in
    ``data``, its CRC checked as zipfile checks it, and copied out once: numpy's reader
    copied each in chunks through zipfile, half of a table's load (0.16 of 0.54 s for the
    rig's 78 MB table, with the file's bytes joined from 1 MB reads another 0.11 s).
    Anything else (a compressed member) goes through np.load."""
    import struct
    import zipfile
    import zlib

    fmt = np.lib.format
    view = memoryview(data)
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        out = {}
        for name in names:
            info = zf.getinfo(name + ".npy")
            if info.compress_type != zipfile.ZIP_STORED or info.flag_bits & 1:
                with np.load(io.BytesIO(data), allow_pickle=False) as z:
                    return {n: z[n] for n in names}
            signature, *_, name_len, extra_len = struct.unpack("<IHHHHHIIIHH", view[info.header_offset:
                                                                                     info.header_offset + 30])
            if signature != 0x04034B50:
                raise ValueError(f"{name}: no local header")
            start = info.header_offset + 30 + name_len + extra_len
            member = view[start:start + info.compress_size]
            if len(member) != info.file_size or zlib.crc32(member) != info.CRC:
                raise ValueError(f"{name}: bad CRC")
            head = io.BytesIO(member[:min(len(member), 1 << 16)])
            version = fmt.read_magic(head)
            shape, fortran, dtype = (fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0)(head)
            if dtype.hasobject:
                raise ValueError(f"{name}: object arrays are not read")
            count = int(np.prod(shape, dtype=np.int64))
            flat = np.frombuffer(member, dtype, count=count, offset=head.tell())
            out[name] = flat.reshape(shape, order="F" if fortran else "C").copy(order="K")  # owned, writable
    return out


_ARRAYS = ("index", "heights", "roll_deg", "pitch_deg", "yaw_deg", "center_z", "corners", "valid")
MAX_TABLE_BYTES = 4 * 2**30


def _check_arrays(path, grid: SliderGrid, a: dict) -> None:
    index = a["index"]
    if index.shape != (grid.n, grid.n) or not np.issubdtype(index.dtype, np.integer):
        raise ValueError(f"{path}: not a psr lookup table (index of shape {index.shape}, grid of {grid.n})")
    k = int(np.count_nonzero(index >= 0))
    shapes = {"heights": (k, 3), "corners": (k, 9), "roll_deg": (k,), "pitch_deg": (k,), "yaw_deg": (k,),
              "center_z": (k,), "valid": (k,)}
    for name, shape in shapes.items():
        if a[name].shape != shape:
            raise ValueError(f"{path}: not a psr lookup table ({name} of shape {a[name].shape}, expected {shape})")
        if name != "valid" and not (np.issubdtype(a[name].dtype, np.floating) and np.all(np.isfinite(a[name]))):
            raise ValueError(f"{path}: not a psr lookup table ({name} is not all finite numbers)")
    if a["valid"].dtype != bool or not a["valid"].any():
        raise ValueError(f"{path}: not a psr lookup table (no valid point)")
    rows = index[index >= 0]
    if not np.array_equal(np.sort(rows), np.arange(k)):
        raise ValueError(f"{path}: not a psr lookup table (its index does not number its rows)")


def load_or_build(path, rig: Rig, inputs=()) -> LookupTable:
    """The table at ``path`` if it was made for ``rig``; else build and save it there. A
    path that holds anything but a psr lookup table, or names a directory, is refused
    before any work."""
    text = os.fspath(path)
    if text.endswith(("/", os.sep)):  # Path() would drop the slash, and the table be written as a file of that name
        raise FileError(f"{text}: names a directory (it ends in '/'); name the lookup table file (e.g. "
                        f"{text}lookup_table.npz)")
    path = Path(path)
    if path.is_dir():
        raise FileError(f"{path}: is a directory; name the lookup table file (e.g. {path / 'lookup_table.npz'})")
    if path.exists() and not is_table(path):
        raise FileError(f"{path}: exists and is not a psr lookup table: refusing to replace it "
                        "(name a new --table file)")
    try:
        return load(path, rig)
    except (OSError, ValueError, KeyError):
        table = build(rig)
        table.save(path, inputs=inputs)
        return table


def interpolation_error(table: LookupTable, rig: Rig, spacing_deg: float = 0.25):
    """Accuracy of Eq. 17 over the table's workspace (the rig's constraints).

    Desired poses on a regular roll-pitch grid of ``spacing_deg`` inside the workspace
    (within one table spacing of a valid table point); each interpolated set of heights
    is solved forward (Newton from the nearest table point's corners) and compared with
    the desired pose. Returns a DataFrame with ``roll_deg, pitch_deg, error_deg`` (the
    interpolated pose's distance from the desired one) and ``nearest_deg`` (the nearest
    table point's: the table's own resolution).
    """
    import pandas as pd

    from .forward import evaluate_pose, solve_points

    rows = np.nonzero(table.valid)[0]
    r, p = table.roll_deg[rows], table.pitch_deg[rows]
    rr, pp = np.meshgrid(np.arange(r.min(), r.max(), spacing_deg), np.arange(p.min(), p.max(), spacing_deg))
    rr, pp = rr.ravel(), pp.ravel()
    _, dist = table.nearest(rr, pp)
    inside = dist < table.resolution_deg
    rr, pp = rr[inside], pp[inside]
    out = table.interpolate(rr, pp)
    sol = solve_points(rig.design, out["heights"], table.corners[out["nearest"]])
    pose = evaluate_pose(rig.design, np.nan_to_num(sol.corners), out["heights"])
    error = np.where(sol.converged, np.hypot(pose["roll_deg"] - rr, pose["pitch_deg"] - pp), np.nan)
    return pd.DataFrame({"roll_deg": rr, "pitch_deg": pp, "error_deg": error,
                         "nearest_deg": out["nearest_distance_deg"]})
