"""A motion file run in the twin (docs/twin.md, "What it checks").

Each slider is driven as the controller drives it: at every tick its steps, spread
linearly over the tick. Its motor is a stiff position servo (:mod:`psr.twin.mjcf`)
whose force is limited, every integrator step, by the motor's pull-out torque at the
carriage's current speed (``psr.dynamics.Motor.available_torque_nm`` with no safety
factor: the twin asks what the motor physically does, the export keeps the margin).

The lost-steps rule: a slider whose position falls more than one step's length
(1 / steps_per_m) from its command at a tick has lost steps there. Within its curve
the servo tracks to a quarter step at standstill force; a stepper that falls a whole
step behind has slipped, and an open-loop controller never learns of it.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..forward import evaluate_pose
from ..rig import Rig
from . import TwinError, mujoco_module, servo
from .mjcf import Layout, build_model

#: Before tick 0 the twin settles at the file's first position for this long (the rig
#: standing at home before it starts): the platform's sag under gravity, not reported.
SETTLE_S = 0.3
#: The video: its frame size, and at most this many frames (longer runs skip ticks).
VIDEO_SIZE = (320, 240)
VIDEO_MAX_FRAMES = 600
#: The light's shadow map, texels a side, for the video's frames. MuJoCo's default, 4096,
#: cost half to two thirds of a 320 x 240 frame in software GL; at 1024 the shadows fall
#: the same, their edges differ in 0.5 % of the pixels (benchmarks/bench_motion.py
#: --shadow-maps). Drawing only: the physics never reads it.
VIDEO_SHADOW_SIZE = 1024
#: CPU per MuJoCo integrator step with the Python loop that drives it (52 us measured on
#: the tiny study's validation file: 134,784 steps in 7.0 CPU s), for the estimate a long
#: run prints first ...
CPU_S_PER_STEP = 55e-6
#: ... and with the compiled loop (psr.twin.servo: 11.4 us on the default config's
#: validation file, 1182 ticks of 216 steps in 2.9 CPU s; about MuJoCo's own step).
CPU_S_PER_STEP_COMPILED = 12e-6
#: A run estimated longer than this says so, with its estimate, before it starts.
ANNOUNCE_CPU_S = 60.0
NO_GL = ("no OpenGL for offscreen rendering: install EGL (apt-get install libegl1) or OSMesa (apt-get install "
         "libosmesa6, then MUJOCO_GL=osmesa); no video written")


@dataclass
class Run:
    """The twin's motion at every tick of a file, N ticks (tick 0 the file's first).

    Arrays per tick are (N,) or (N, 3) one column per slider; lengths in metres, angles
    in degrees, forces in newtons (the belt's on its carriage, upward positive)."""

    t_s: np.ndarray
    heights_m: np.ndarray
    commanded_m: np.ndarray
    force_n: np.ndarray
    torque_nm: np.ndarray
    roll_deg: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray
    heave_m: np.ndarray
    surge_m: np.ndarray
    sway_m: np.ndarray
    corners_m: np.ndarray  # (N, 3, 3) world frame
    step_m: float
    contacts: list = field(default_factory=list)  # [{"t_s", "tick", "bodies": [a, b]}]
    video_note: str | None = None

    @property
    def tracking_error_m(self) -> np.ndarray:
        return self.heights_m - self.commanded_m

    @property
    def lost_steps(self) -> np.ndarray:
        """Per slider, the whole steps of its worst tracking error (0: within a step)."""
        worst = np.max(np.abs(self.tracking_error_m), axis=0)
        return np.floor(worst / self.step_m + 1e-9).astype(int)

    @property
    def first_lost(self) -> tuple[int, int] | None:
        """(tick, slider index) of the first tracking error beyond one step, or None."""
        over = np.abs(self.tracking_error_m) > self.step_m
        if not over.any():
            return None
        k = int(np.argmax(over.any(axis=1)))
        return k, int(np.argmax(over[k]))

    @property
    def peak_force_n(self) -> np.ndarray:
        cols = np.arange(3)
        return self.force_n[np.argmax(np.abs(self.force_n), axis=0), cols]


def _names(model, mujoco):
    """Each geom's body as the report names it: the world's beams are the frame."""
    out = []
    for g in range(model.ngeom):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g]))
        out.append("frame" if name == "world" else name)
    return out


class _Video:
    """Frames of the run, offscreen; a GIF (Pillow) or an MP4 (ffmpeg)."""

    def __init__(self, model, path, mujoco, ticks: int, every: int = 1):
        self.path, self.frames, self.note = path, [], None
        self.stride = max(1, every, math.ceil(ticks / VIDEO_MAX_FRAMES))
        self.renderer = None
        suffix = str(path).lower().rsplit(".", 1)[-1]
        if suffix == "mp4":
            import shutil

            if shutil.which("ffmpeg") is None:
                self.note = "no ffmpeg for an MP4: install it (apt-get install ffmpeg) or name a .gif; no video written"
                return
        import warnings

        with warnings.catch_warnings(record=True) as said:  # GLFW warns its errors before raising
            warnings.simplefilter("always")
            try:
                model.vis.quality.shadowsize = VIDEO_SHADOW_SIZE
                self.renderer = mujoco.Renderer(model, VIDEO_SIZE[1], VIDEO_SIZE[0])
            except Exception:  # noqa: BLE001 (no GL: EGL's, OSMesa's or GLFW's error, each its own type)
                self.note = NO_GL  # the one line that says what to install, not GLFW's own
        for w in said if self.renderer is not None else ():
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)

    def frame(self, data, tick: int) -> None:
        if self.renderer is None or tick % self.stride:
            return
        from PIL import Image

        self.renderer.update_scene(data, camera="side")
        self.frames.append(Image.fromarray(self.renderer.render()).quantize(colors=128))

    def write(self, tick_hz: float) -> None:
        if self.renderer is None:
            return
        import io

        from .. import files

        self.renderer.close()
        ms = 1000.0 * self.stride / tick_hz
        if str(self.path).lower().endswith(".mp4"):
            data = _mp4(self.frames, 1000.0 / ms)
        else:
            buf = io.BytesIO()
            self.frames[0].save(buf, format="GIF", save_all=True, append_images=self.frames[1:],
                                duration=int(round(ms)), loop=0, comment=b"psr twin")
            data = buf.getvalue()
        files.atomic_write(self.path, data)


def _mp4(frames, fps: float) -> bytes:
    import subprocess
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "v.mp4"
        w, h = frames[0].size
        raw = b"".join(f.convert("RGB").tobytes() for f in frames)
        run = subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
                              "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-", "-pix_fmt", "yuv420p", str(out)],
                             input=raw, capture_output=True)
        if run.returncode != 0:
            raise TwinError(f"ffmpeg failed: {run.stderr.decode(errors='replace').strip()[:200]}")
        return out.read_bytes()


def _from_home(pos_steps) -> np.ndarray:
    """``pos_steps`` as floats (N, 3), refused unless tick 0 is home on every slider."""
    pos = np.asarray(pos_steps, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or not len(pos) or np.any(pos[0] != 0):
        # the model is built at home: a run that starts elsewhere would start torn apart
        raise ValueError("the twin runs positions (N, 3) from home: tick 0 at step 0 on every slider, as in a "
                         "motion file")
    return pos


def _servo_constants(g: Layout):
    """(lead, curve_speed, curve_force): the servo's velocity feed-forward and the motor's
    pull-out curve as belt force (N) against carriage speed (m/s)."""
    motor = replace(g.motor, safety_factor=1.0)  # the curve itself: what the motor can do, no margin
    lead = g.damping / g.stiffness  # velocity feed-forward: the servo's damping acts on the velocity error
    # The pull-out curve as belt force against carriage speed, once: the step runs a few
    # hundred times a tick, and motor.available_torque_nm's own conversions were a
    # quarter of a run (0 beyond the curve's last speed, as there).
    curve = np.asarray(motor.pullout_curve, dtype=float)
    return lead, curve[:, 0] * motor.travel_per_rev_m, curve[:, 1] * g.newtons_per_nm


def _servo(mujoco, model, data, g: Layout, vadr):
    """``step(target_m, speed_mps) -> belt forces``: one integrator step with each
    slider's servo aimed at ``target_m`` (velocity feed-forward ``speed_mps``) and its
    force limited by the motor's pull-out curve at the slider's current speed."""
    forcerange = model.actuator_forcerange
    lead, curve_speed, curve_force = _servo_constants(g)
    qvel, qfrc, qacc, ctrl = data.qvel, data.qfrc_actuator, data.qacc, data.ctrl
    dofs = slice(vadr[0], vadr[0] + 3) if np.all(np.diff(vadr) == 1) else vadr  # a view, not a copy, a step
    armature = model.dof_armature[dofs].copy()

    def step(target_m, speed_mps):
        limit = np.interp(np.abs(qvel[dofs]), curve_speed, curve_force, right=0.0)
        forcerange[:, 0] = -limit
        forcerange[:, 1] = limit
        ctrl[:] = g.efficiency * (target_m + lead * speed_mps)
        mujoco.mj_step(model, data)
        return qfrc[dofs] - armature * qacc[dofs]  # the belt's force (the rotor's share left out)

    return step


def estimated_cpu_s(rig: Rig, n_ticks: int) -> float:
    """About how many seconds of CPU the twin takes for ``n_ticks`` ticks of ``rig``."""
    substeps = max(1, math.ceil(1.0 / (rig.tick_hz * Layout(rig).timestep_s)))
    per_step = CPU_S_PER_STEP_COMPILED if servo.library() is not None else CPU_S_PER_STEP
    return n_ticks * substeps * per_step


def _ticks(n_ticks: int, phase=None):
    """Ticks 1 .. n_ticks - 1, calling ``phase("tick k of N")`` at each twentieth of them."""
    chunk = max(1, n_ticks // 20)
    for k in range(1, n_ticks):
        if phase is not None and k % chunk == 1 % chunk:
            phase(f"tick {k} of {n_ticks}")
        yield k


def compiled_ticks(loop, model, data, g: Layout, commanded, tick_hz: float, substeps: int, qadr, vadr, sites, out):
    """``ticks(k0, k1) -> (k, pairs)``: ticks k0 .. k1 - 1 in the compiled loop
    (:mod:`psr.twin.servo`), stopping after a tick k - 1 with contacts (their geom pairs)."""
    lead, curve_speed, curve_force = _servo_constants(g)
    total, heights, accel, corners = out
    armature = np.ascontiguousarray(model.dof_armature[vadr], dtype=float)
    qadr, vadr, sites = (np.ascontiguousarray(a, dtype=np.int64) for a in (qadr, vadr, sites))
    curve_speed, curve_force = np.ascontiguousarray(curve_speed), np.ascontiguousarray(curve_force)
    cap = model.ngeom * model.ngeom
    pairs, npairs = np.zeros(2 * cap, dtype=np.int32), np.zeros(1, dtype=np.int64)
    ptrs = [a.ctypes.data if a is not None else None for a in (heights, accel, corners)]
    message = ctypes.create_string_buffer(512)

    def ticks(k0, k1):
        k = loop.ticks(loop.step, loop.kinematics, model._address, data._address, k0, k1, substeps, substeps // 2,
                       commanded, float(tick_hz), float(lead), float(g.efficiency), qadr, vadr, sites,
                       armature, curve_speed, curve_force, len(curve_speed), total, *ptrs, pairs, cap, npairs,
                       loop.user_error, message, len(message))
        if k < 0:  # as the bindings' mj_step raises it
            raise mujoco_module().FatalError(message.value.decode(errors="replace"))
        return int(k), pairs[:2 * int(npairs[0])].reshape(-1, 2).tolist()

    return ticks


def _tick_chunks(n_ticks: int, phase=None):
    """Ticks 1 .. n_ticks - 1 as (k0, k1) runs, calling ``phase`` where :func:`_ticks` does."""
    chunk = max(1, n_ticks // 20)
    starts = [k for k in range(1, n_ticks) if k % chunk == 1 % chunk]  # 1 first
    for k0, k1 in zip(starts, starts[1:] + [n_ticks]):
        if phase is not None:
            phase(f"tick {k0} of {n_ticks}")
        yield k0, k1


def run_positions(rig: Rig, pos_steps, video=None, video_fps: float | None = None, phase=None,
                  compiled: bool = True) -> Run:
    """Run positions (N, 3), steps from home at each tick, in the twin of ``rig``.

    Parameters
    ----------
    rig : Rig
        With masses and motors (the config's).
    pos_steps : array_like (N, 3)
        The commanded position of each slider at each tick, steps from home (a motion
        file's ``MotionFile.pos``); tick 0, home (step 0), is where the twin starts and settles.
    video : path, optional
        A .gif or .mp4 of the run, rendered offscreen; where that cannot be done,
        ``Run.video_note`` says why and nothing is written.
    video_fps : float, optional
        Frames per second of the video (default: one a tick, at most 600 frames).
    phase : callable, optional
        Called with a name (``"tick k of N"``) at each twentieth of the run: a progress bar.
    compiled : bool
        Step in the compiled loop (:mod:`psr.twin.servo`) where it builds; False: the
        Python loop (the same numbers, bit for bit; about four times the CPU a step).
    """
    mujoco = mujoco_module()
    g = Layout(rig)
    model = build_model(rig)
    data = mujoco.MjData(model)
    pos = _from_home(pos_steps)
    n_ticks = len(pos)
    commanded = rig.home_height_m + pos * g.step_m
    substeps = max(1, math.ceil(1.0 / (rig.tick_hz * model.opt.timestep)))
    model.opt.timestep = 1.0 / (rig.tick_hz * substeps)  # whole integrator steps per tick
    qadr = np.array([model.jnt_qposadr[model.joint(f"slider_{i + 1}").id] for i in range(3)])
    vadr = np.array([model.jnt_dofadr[model.joint(f"slider_{i + 1}").id] for i in range(3)])
    corner_sites = [model.site(f"corner_{i + 1}").id for i in range(3)]
    names = _names(model, mujoco)
    data.qpos[qadr] = commanded[0]
    mujoco.mj_forward(model, data)
    step = _servo(mujoco, model, data, g, vadr)

    rest = np.zeros(3)
    for _ in range(int(round(SETTLE_S * rig.tick_hz)) * substeps):
        step(commanded[0], rest)
    every = max(1, int(round(rig.tick_hz / video_fps))) if video_fps else 1
    vid = _Video(model, video, mujoco, n_ticks, every) if video else None
    heights = np.empty((n_ticks, 3))
    accel = np.empty((n_ticks, 3))
    corners = np.empty((n_ticks, 3, 3))
    contacts = []

    def record(k):
        mujoco.mj_kinematics(model, data)  # mj_step leaves the positions of the state before its step
        heights[k] = data.qpos[qadr]
        accel[k] = data.qacc[vadr]
        corners[k] = data.site_xpos[corner_sites]
        if vid is not None:
            vid.frame(data, k)

    # The force at tick k is the mean over the half ticks either side of it: the command's
    # speed changes at the ticks, so its acceleration is there (and psr's differences too).
    total = np.zeros((n_ticks, 3))  # per tick, the force summed over the half ticks either side
    count = np.zeros(n_ticks)
    half = substeps // 2
    record(0)
    loop = servo.library() if compiled else None
    if loop is not None:  # the same steps in C (psr.twin.servo), bit for bit
        ticks = compiled_ticks(loop, model, data, g, commanded, rig.tick_hz, substeps, qadr, vadr, corner_sites,
                                (total, heights, accel, corners))
    for k0, k1 in (_tick_chunks(n_ticks, phase) if loop is not None else ()):
        k = k0  # one tick a call where frames are taken
        while k < k1:
            k, pairs = ticks(k, k1 if vid is None else k + 1)
            if vid is not None:
                vid.frame(data, k - 1)
            touching = {tuple(sorted((names[a], names[b]))) for a, b in pairs}
            contacts += [{"t_s": (k - 1) / rig.tick_hz, "tick": k - 1, "bodies": list(pair)} for pair in sorted(touching)]
    if loop is not None:
        count[:-1] += half
        count[1:] += substeps - half
    for k in (_ticks(n_ticks, phase) if loop is None else ()):
        speed = (commanded[k] - commanded[k - 1]) * rig.tick_hz
        touching = set()
        for j in range(substeps):  # the tick's steps, linear within the tick
            # the servo's target at the state's own time: one aimed a step ahead would lead by v dt
            f = step(commanded[k - 1] + (j / substeps) * (commanded[k] - commanded[k - 1]), speed)
            near = k - 1 if j < half else k
            total[near] += f
            count[near] += 1
            if data.ncon:
                for c in range(data.ncon):
                    con = data.contact[c]
                    touching.add(tuple(sorted((names[con.geom1], names[con.geom2]))))
        record(k)
        contacts += [{"t_s": k / rig.tick_hz, "tick": k, "bodies": list(pair)} for pair in sorted(touching)]
    if n_ticks == 1:
        total[0], count[0] = step(commanded[0], rest), 1
    if vid is not None:
        vid.write(rig.tick_hz)
    return _run(rig, g, commanded, heights, total / count[:, None], accel, corners, contacts, vid)


def _run(rig: Rig, g: Layout, commanded, heights, force, accel, corners, contacts, vid) -> Run:
    """The run's record from what the twin measured at each tick: the platform's pose
    solved from its corners, as psr.forward solves it."""
    pose = evaluate_pose(rig.design, corners.reshape(-1, 9) / rig.r_m, heights / rig.r_m)
    center = pose["center"] * rig.r_m
    return Run(t_s=np.arange(len(heights)) / rig.tick_hz, heights_m=heights, commanded_m=commanded, force_n=force,
               torque_nm=g.motor.torque_nm(force, accel), roll_deg=pose["roll_deg"], pitch_deg=pose["pitch_deg"],
               yaw_deg=pose["yaw_deg"], heave_m=rig.z_r_to_heave(center[:, 2] / rig.r_m), surge_m=center[:, 1],
               sway_m=center[:, 0], corners_m=corners, step_m=g.step_m, contacts=contacts,
               video_note=vid.note if vid is not None else None)


@dataclass
class Simulation:
    """A motion file simulated (:func:`simulate`): the run, what its poses are compared
    with, and the verdict."""

    run: Run
    lead_in: int
    lead_out: int
    against: str  # "profile" or "file"
    pose_error_deg: np.ndarray  # per compared tick
    heave_error_m: np.ndarray
    #: psr's own verdict on the file (psr check's first failure on this rig; with a
    #: profile, psr replay --profile's first error), or None: the twin runs the file
    #: either way, but a file psr refuses is never reported as fine
    checks_failure: str | None = None

    @property
    def max_pose_error_deg(self) -> float:
        return float(np.max(self.pose_error_deg)) if self.pose_error_deg.size else 0.0

    @property
    def max_heave_error_m(self) -> float:
        return float(np.max(self.heave_error_m)) if self.heave_error_m.size else 0.0

    @property
    def safe(self) -> bool:
        return self.run.first_lost is None and not self.run.contacts

    def failure(self) -> str | None:
        """The first thing wrong, naming its tick and slider (or bodies), or None."""
        r = self.run
        lost = r.first_lost
        touch = r.contacts[0] if r.contacts else None
        if lost is not None and (touch is None or lost[0] <= touch["tick"]):
            k, i = lost
            err = r.tracking_error_m[k, i]
            return (f"tick {k} (t = {r.t_s[k]:.1f} s file time), slider {i + 1}: lost steps: "
                    f"{abs(err) * 1e3:.3f} mm from its command, more than one step ({r.step_m * 1e3:.3g} mm); "
                    f"belt force {r.force_n[k, i]:.1f} N")
        if touch is not None:
            return (f"tick {touch['tick']} (t = {touch['t_s']:.1f} s file time): {touch['bodies'][0]} touches "
                    f"{touch['bodies'][1]}")
        return self.checks_failure

    def as_json(self) -> dict:
        r = self.run
        return {"t_s": r.t_s, "roll_deg": r.roll_deg, "pitch_deg": r.pitch_deg, "heave_m": r.heave_m,
                "yaw_deg": r.yaw_deg, "surge_m": r.surge_m, "sway_m": r.sway_m,
                "tracking_error_m": r.tracking_error_m, "force_N": r.force_n, "peak_force_N": r.peak_force_n,
                "max_pose_error_deg": self.max_pose_error_deg, "max_heave_error_m": self.max_heave_error_m,
                "lost_steps": r.lost_steps, "contacts": [{"t_s": c["t_s"], "bodies": c["bodies"]} for c in r.contacts],
                "safe": self.safe, "checks_safe": self.checks_failure is None}


def simulate(path, rig: Rig, profile=None, video=None, profile_name=None, note=None) -> Simulation:
    """Run a steps or G-code file in the twin of ``rig``.

    The file is read and verified by :func:`psr.motionfile.replay` (made for this rig;
    with ``profile``, sampled on the file's ticks), which also gives the poses it
    commands. The twin's roll and pitch (hypot of the two errors, degrees) and heave
    (metres) are compared with ``profile`` over its ticks, else with the file's own
    commanded poses at every tick. ``note``, if given, is called with one line before a
    run estimated at more than ANNOUNCE_CPU_S of CPU starts: its ticks and that estimate.
    """
    from .. import motionfile, progress

    out = motionfile.replay(path, rig, profile, profile_name=profile_name)
    v = out["verification"]
    a, b = int(v.file.header["lead_in_ticks"]), len(v.file.pos) - int(v.file.header["lead_out_ticks"])
    n = len(v.file.pos)
    cost_s = estimated_cpu_s(rig, n)
    if note is not None and cost_s > ANNOUNCE_CPU_S:
        # the checks take seconds; the twin, milliseconds a tick: a long file would run for hours unannounced
        note(f"{path}: {n} ticks ({n / rig.tick_hz / 60:.1f} min of file time) in the twin: about "
             f"{cost_s / 60:.0f} min of CPU (Ctrl-C stops it, nothing written)")
    with progress.phases(f"twin, {n} ticks", 20) as bar:
        run = run_positions(rig, v.file.pos, video=video, phase=bar.phase)
    if profile is not None:
        err = np.hypot(run.roll_deg[a:b] - profile.roll_deg, run.pitch_deg[a:b] - profile.pitch_deg)
        heave = np.abs(run.heave_m[a:b] - profile.heave_m)
        against = "profile"
    else:
        err = np.hypot(run.roll_deg - v.pose["roll_deg"], run.pitch_deg - v.pose["pitch_deg"])
        heave = np.abs(run.heave_m - rig.z_r_to_heave(v.pose["center"][:, 2]))
        against = "file"
    checks = v.report.first_failure() or ("left the physical branch" if not v.branch_ok.all() else "")
    if checks:
        checks = f"psr's checks refuse it on this rig (psr check): {checks}"
    elif out["first_error"]:  # psr replay --profile's verdict: the file does not command this profile
        checks = f"the file does not follow {profile_name or 'the profile'} (psr replay --profile): {out['first_error']}"
    return Simulation(run, a, len(v.file.pos) - b, against, err, heave, checks or None)
