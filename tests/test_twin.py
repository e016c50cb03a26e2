"""The MuJoCo twin (psr.twin, psr mjcf, psr simulate; docs/twin.md): issue 27's "How it is
checked". Every test that runs MuJoCo skips without it, saying what to install."""

import copy
import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from scipy.optimize import fsolve

from psr.cli import main
from psr.twin import INSTALL_HINT

import reference
from conftest import ROOT, SMALL_RIG_CONFIG

needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason=INSTALL_HINT)

#: The twin's loop closure is a stiff soft constraint (psr.twin.mjcf): its arms stretch by
#: a few nanometres under the rig's loads (measured 4.4e-9 m on the boat file), about 1e-8
#: rad over the 0.46 m platform. Poses are held to 1e-6 deg, lengths to 1e-7 m.
POSE_DEG = 1e-6
LENGTH_M = 1e-7


@pytest.fixture(scope="module")
def boat(solver, tmp_path_factory):
    """A config, its lookup table, and a sea-state-4 boat profile of 5 s exported to steps
    with the command line (35 ticks of lead-in and of lead-out around it)."""
    d = tmp_path_factory.mktemp("twin")
    cfg = d / "config.yaml"
    cfg.write_text(yaml.safe_dump(SMALL_RIG_CONFIG))
    table = d / "table.npz"
    solver.table.save(table)
    prof, steps = d / "boat.csv", d / "boat.steps.csv"
    rig = ["--config", str(cfg), "--table", str(table)]
    assert main(["profile", "boat", "--sea-state", "4", "--spectrum", "phillips", "--fit", "scale", "--duration", "5",
                 "--n", "32", "--quiet", "--out", str(prof), *rig]) == 0
    assert main(["export", str(prof), "--quiet", "--out", str(steps), *rig]) == 0
    return {"dir": d, "cfg": cfg, "profile": prof, "steps": steps, "rig": solver.rig}


@pytest.fixture(scope="module")
def boat_run(boat):
    from psr import motion
    from psr.twin import simulate

    return simulate.simulate(boat["steps"], boat["rig"], motion.read_profile(boat["profile"]))


def _config_with(boat, **rig) -> str:
    cfg = copy.deepcopy(SMALL_RIG_CONFIG)
    for key, value in rig.items():
        cfg["rig"][key] = value
    path = boat["dir"] / f"config_{len(list(boat['dir'].glob('config_*')))}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return str(path)


@needs_mujoco
def test_mjcf_loads_with_three_driven_sliders(boat, tmp_path, capsys):
    import mujoco

    out = tmp_path / "rig.xml"
    assert main(["mjcf", "--config", str(boat["cfg"]), "--out", str(out)]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 3
    for i in range(3):
        joint = m.actuator_trnid[i, 0]
        assert m.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT
        assert m.jnt_type[joint] == mujoco.mjtJoint.mjJNT_SLIDE
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, joint) == f"slider_{i + 1}"
        assert m.jnt_axis[joint].tolist() == [0, 0, 1]
    assert list(m.eq_type) == [mujoco.mjtEq.mjEQ_CONNECT] * 3
    assert sum(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE) == 1 and sum(m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE) == 3
    # the overwrite rule of psr export: its own file is replaced, another is not without --force
    assert main(["mjcf", "--config", str(boat["cfg"]), "--out", str(out)]) == 0
    notes = tmp_path / "notes.xml"
    notes.write_text("mine\n")
    capsys.readouterr()
    assert main(["mjcf", "--config", str(boat["cfg"]), "--out", str(notes)]) == 1
    assert "not replaced (--force replaces it)" in capsys.readouterr().err
    assert notes.read_text() == "mine\n"
    assert main(["mjcf", "--config", str(boat["cfg"]), "--out", str(notes), "--force"]) == 0
    assert mujoco.MjModel.from_xml_path(str(notes)).nu == 3


def _settle(rig, targets_m, accel_mps2=2.0, hold_ticks=3):
    """The twin driven from home to each set of heights in turn and held there: the
    positions of every tick, and a held tick of each set whose force window (half a tick
    either side) is all at rest."""
    from psr.twin import simulate

    pos, last, here = [np.zeros(3)], [], np.zeros(3)
    for h in targets_m:
        goal = np.rint((h - rig.home_height_m) * rig.steps_per_m)
        # a cosine ramp peaking at the boat file's accelerations: its tick-to-tick speed
        # changes are what the stiff servo follows (docs/twin.md, "Limits")
        travel = np.max(np.abs(goal - here)) / rig.steps_per_m
        ramp_ticks = max(4, int(np.ceil(np.pi * np.sqrt(travel / (2 * accel_mps2)) * rig.tick_hz)))
        ramp = here + (goal - here) * (0.5 - 0.5 * np.cos(np.pi * np.arange(1, ramp_ticks + 1) / ramp_ticks))[:, None]
        pos += list(np.rint(ramp)) + [goal] * hold_ticks
        last.append(len(pos) - 2)
        here = goal
    return simulate.run_positions(rig, np.array(pos)), last


@pytest.fixture(scope="module")
def settled(solver):
    rig = solver.rig
    rng = np.random.default_rng(27)
    base = np.sort(rng.uniform(0.4, 1.8, size=20))  # in order: short moves the motors follow
    targets = base[:, None] + rng.uniform(-0.2, 0.2, size=(20, 3))
    run, last = _settle(rig, targets)
    assert run.first_lost is None  # the twin went where it was sent
    return rig, run, last


@needs_mujoco
def test_settled_poses_match_forward(settled):
    """20 random heights, reached from home and settled under gravity: the twin's roll,
    pitch, yaw and centre against psr.forward at the twin's own slider heights."""
    from psr import forward

    rig, run, last = settled
    worst = 0.0
    for k in last:
        pose = forward(rig.design, run.heights_m[k] / rig.r_m)
        for key in ("roll_deg", "pitch_deg", "yaw_deg"):
            worst = max(worst, abs(getattr(run, key)[k] - getattr(pose, key)))
        assert np.allclose(run.corners_m[k], pose.corners * rig.r_m, rtol=0, atol=LENGTH_M)
        assert run.heave_m[k] == pytest.approx(rig.z_r_to_heave(pose.center[2]), abs=LENGTH_M)
    assert worst < POSE_DEG


@needs_mujoco
def test_static_forces_match_dynamics(settled):
    """At rest the belt force is psr.dynamics' static force: gravity, the counterweights'
    pull and the payload's offset, to 1e-6 relative."""
    from psr.dynamics import static_forces

    rig, run, last = settled
    expected = static_forces(rig.design, rig.r_m, rig.masses, run.heights_m[last])
    # relative to the largest force: a slider near zero load has no relative error to speak of
    assert np.max(np.abs(run.force_n[last] - expected)) < 1e-6 * np.max(np.abs(expected))
    assert np.ptp(expected) > 1.0  # the poses load the sliders differently: a real comparison


@needs_mujoco
def test_boat_file_follows_its_profile(boat, boat_run, capsys):
    sim = boat_run
    assert sim.against == "profile" and sim.safe
    assert sim.max_pose_error_deg < 0.05  # the export's tolerance: step rounding (about 0.011 deg)
    assert sim.max_heave_error_m < 1e-3
    assert np.all(sim.run.lost_steps == 0) and not sim.run.contacts
    assert np.max(np.abs(sim.run.tracking_error_m)) < sim.run.step_m
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--profile", str(boat["profile"]), "--config", str(boat["cfg"]),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    keys = {"t_s", "roll_deg", "pitch_deg", "heave_m", "yaw_deg", "surge_m", "sway_m", "tracking_error_m", "force_N",
            "peak_force_N", "max_pose_error_deg", "max_heave_error_m", "lost_steps", "contacts", "safe"}
    assert keys <= set(out) and out["safe"] is True and out["lost_steps"] == [0, 0, 0]
    assert len(out["t_s"]) == len(sim.run.t_s) and np.shape(out["tracking_error_m"]) == (len(sim.run.t_s), 3)
    assert out["max_pose_error_deg"] == pytest.approx(sim.max_pose_error_deg, rel=1e-9)


@needs_mujoco
def test_uncommanded_motion_against_an_independent_forward_solution(boat_run, boat):
    """Yaw, surge and sway at the file's ticks against tests/reference.py's equations,
    solved by scipy from the home pose tick to tick (no psr solver involved)."""
    rig, run = boat["rig"], boat_run.run
    d = rig.design.scaled(rig.r_m)
    gap = d.r - d.d / np.sqrt(3)
    corners = d.d / np.sqrt(3) * reference.T.copy()
    corners[:, 2] = rig.home_height_m - np.sqrt(d.l**2 - gap**2)
    assert np.ptp(run.yaw_deg) > 0.05 and np.ptp(run.surge_m) > 0.02  # the boat moves the platform uncommanded
    for k in range(len(run.t_s)):
        h = run.heights_m[k]
        corners = fsolve(lambda x: reference.residual(x.reshape(3, 3), h, d.r, d.l, d.d), corners.ravel(),
                         xtol=1e-13).reshape(3, 3)
        angles, center, _ = reference.pose(corners, h, d.r, d.l, rig.design.gamma_deg)
        assert run.yaw_deg[k] == pytest.approx(angles[2], abs=POSE_DEG)
        assert run.surge_m[k] == pytest.approx(center[1], abs=LENGTH_M)
        assert run.sway_m[k] == pytest.approx(center[0], abs=LENGTH_M)


@needs_mujoco
def test_a_slider_pushed_past_its_torque_curve_loses_steps(boat, capsys):
    """The boat file on motors whose curve holds the rig at rest (0.9 N m needed) but
    falls below what its speeds need: the twin loses steps, names the tick and slider."""
    weak = _config_with(boat, motors={"torque_curve": [[0, 1.5], [2, 1.2], [5, 0.6], [10, 0.2], [25, 0.05]]})
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--config", weak, "--json"]) == 1
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["safe"] is False and max(out["lost_steps"]) >= 1
    assert "lost steps" in captured.err and "slider" in captured.err and "tick" in captured.err
    first = int(captured.err.split("tick ")[1].split()[0])
    assert first >= 1  # not at rest, where these motors hold the rig: while it moves


@needs_mujoco
def test_a_150_kg_payload_on_the_default_motors_fails(boat, capsys):
    heavy = _config_with(boat, masses={"payload_kg": 150.0})
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--config", heavy]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"psr simulate: {boat['steps']}: tick 0 ") and "slider" in err[0]


@needs_mujoco
def test_video_without_opengl_writes_nothing_and_says_what_to_install(boat, tmp_path):
    """OSMesa is not on this machine: MUJOCO_GL=osmesa is a machine without GL."""
    video = tmp_path / "boat.gif"
    run = subprocess.run([sys.executable, "-m", "psr", "simulate", str(boat["steps"]), "--config", str(boat["cfg"]),
                          "--video", str(video)], capture_output=True, text=True, cwd=ROOT,
                         env={"PATH": "/usr/bin:/bin", "MUJOCO_GL": "osmesa", "PYTHONPATH": str(ROOT)})
    if "warning" not in run.stderr:
        pytest.skip("OSMesa renders here: no machine without GL to test on")
    assert run.returncode == 0, run.stderr
    assert "install" in run.stderr and "no video written" in run.stderr
    assert not video.exists() and not list(tmp_path.iterdir())


def test_without_mujoco_the_commands_say_what_to_install(boat, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    capsys.readouterr()
    assert main(["mjcf", "--config", str(boat["cfg"]), "--out", str(tmp_path / "rig.xml")]) == 1
    assert main(["simulate", str(boat["steps"]), "--config", str(boat["cfg"])]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [f"psr mjcf: MuJoCo is not installed: {INSTALL_HINT}",
                   f"psr simulate: MuJoCo is not installed: {INSTALL_HINT}"]
    assert not (tmp_path / "rig.xml").exists()


@needs_mujoco
def test_a_payload_wider_than_the_platform_touches_the_arms(boat, capsys):
    """A uniform 0.5 x 0.5 x 0.2 m box of 15 kg (its moments): corners 2 and 3 of the
    0.46 m platform lie inside its footprint, so arms 2 and 3 run into it."""
    m, a, b, c = 15.0, 0.5, 0.5, 0.2
    inertia = [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12]
    wide = _config_with(boat, masses={"payload_inertia_kgm2": inertia})
    capsys.readouterr()
    assert main(["simulate", str(boat["steps"]), "--config", wide, "--json"]) == 1
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["safe"] is False and out["contacts"]
    assert {tuple(sorted(c["bodies"])) for c in out["contacts"]} <= {("arm_2", "payload"), ("arm_3", "payload")}
    assert "touches" in captured.err and "tick 1 " in captured.err


@needs_mujoco
def test_a_refusal_is_one_json_object_and_one_line(boat, tmp_path, capsys):
    bad = tmp_path / "bad.steps.csv"
    bad.write_text(boat["steps"].read_text().replace("\n1,", "\n1,x", 1))
    capsys.readouterr()
    assert main(["simulate", str(bad), "--config", str(boat["cfg"]), "--json"]) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out)["ok"] is False
    assert len(captured.err.strip().splitlines()) == 1 and captured.err.startswith(f"psr simulate: {bad}")
    assert main(["simulate", str(boat["steps"]), "--config", str(boat["cfg"]), "--video", str(tmp_path / "v.avi")]) == 2


def _rig_of(path):
    import psr.config

    return psr.config.rig_from_config(psr.config.load(path), path)


@needs_mujoco
@pytest.mark.parametrize("case", ["boat", "weak motors", "wide payload"])
def test_the_compiled_loop_runs_the_python_loops_numbers_bit_for_bit(boat, case):
    """psr.twin.servo's C loop against run_positions' Python loop on the boat file: as
    it is, on motors that lose steps (the curve's far end, the force limit in play) and
    with a payload that touches arms 2 and 3 (the contacts, tick by tick). Equal, not
    close: the C does numpy's operations in numpy's order."""
    from psr import motionfile
    from psr.twin import servo, simulate

    if servo.library() is None:
        pytest.skip("the twin's loop does not build here (no C compiler or no MuJoCo headers)")
    m, a, b, c = 15.0, 0.5, 0.5, 0.2
    rig = {"boat": lambda: boat["rig"],
           "weak motors": lambda: _rig_of(_config_with(
               boat, motors={"torque_curve": [[0, 1.5], [2, 1.2], [5, 0.6], [10, 0.2], [25, 0.05]]})),
           "wide payload": lambda: _rig_of(_config_with(boat, masses={"payload_inertia_kgm2": [
               m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12]}))}[case]()
    pos = motionfile.read(boat["steps"]).pos[:60]
    fast, slow = (simulate.run_positions(rig, pos, compiled=flag) for flag in (True, False))
    for name in ("heights_m", "force_n", "torque_nm", "roll_deg", "pitch_deg", "yaw_deg", "heave_m", "corners_m"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
    assert fast.contacts == slow.contacts
    assert (case == "wide payload") == bool(slow.contacts)
    assert (case == "weak motors") == (slow.first_lost is not None)


@needs_mujoco
def test_a_twin_loop_that_does_not_build_leaves_the_python_loop(boat, tmp_path, monkeypatch):
    """A compiler that fails: one warning saying so, and the twin runs in Python."""
    import subprocess as sp

    from psr import compiled, motionfile
    from psr.twin import servo, simulate

    def broken(cc, src, timeout_s=None, flags=()):
        raise sp.CalledProcessError(1, [cc], "", "cc: error: broken on purpose")

    monkeypatch.setenv("PSR_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(compiled, "compile_library", broken)
    servo.library.cache_clear()
    try:
        with pytest.warns(RuntimeWarning, match="could not compile the twin's loop.*broken on purpose"):
            assert servo.library() is None
        run = simulate.run_positions(boat["rig"], motionfile.read(boat["steps"]).pos[:3])
    finally:
        servo.library.cache_clear()
    assert run.heights_m.shape == (3, 3) and np.all(np.isfinite(run.force_n))


@needs_mujoco
def test_a_mujoco_error_in_the_compiled_loop_is_the_bindings_fatal_error(boat):
    """mju_error's default handler prints and exits the process: inside the compiled loop
    it comes back as mujoco.FatalError, as the bindings' own mj_step raises it, and
    MuJoCo's handler is as it was after."""
    import ctypes

    import mujoco

    from psr.twin import servo, simulate
    from psr.twin.mjcf import Layout, build_model

    loop = servo.library()
    if loop is None:
        pytest.skip("the twin's loop does not build here (no C compiler or no MuJoCo headers)")
    rig = boat["rig"]
    model = build_model(rig)
    model.opt.integrator = 99  # no such integrator: mj_step stops with mju_error
    data = mujoco.MjData(model)
    with pytest.raises(mujoco.FatalError) as bindings:
        mujoco.mj_step(model, data)
    ids = [model.joint(f"slider_{i + 1}").id for i in range(3)]
    qadr, vadr = model.jnt_qposadr[ids], model.jnt_dofadr[ids]
    sites = [model.site(f"corner_{i + 1}").id for i in range(3)]
    n = 3
    commanded = np.full((n, 3), rig.home_height_m)
    out = (np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3)))
    ticks = simulate.compiled_ticks(loop, model, data, Layout(rig), commanded, rig.tick_hz, 4, qadr, vadr, sites, out)
    with pytest.raises(mujoco.FatalError, match="integrator") as ours:
        ticks(1, n)
    assert str(ours.value).split(":")[0] in str(bindings.value)
    assert ctypes.c_void_p.from_address(loop.user_error).value is None
