"""Actuator forces (psr.dynamics), on one core.

1. Forces, torques and margins along a 6,000-tick trajectory (boat motion in sea state 4,
   600 s at 10 Hz, as bench_export.py; the rig of config.yaml), against a per-tick Python
   loop over the same CasADi Function. The corners along the trajectory (the export's
   forward pass, which its checks compute anyway) are timed apart.
2. Force maps of the rig's design on the study's 200 x 200 slider grid (static forces,
   payload force ratio, Jacobian condition, sweep included), against a per-point loop.
3. ``--paper`` (or by default, after 1 and 2): the paper's claim, 15 kg in sea state 4 on
   8.5 N m NEMA 34 motors at r = 0.40 m, 0.2 m a turn, on
   ``boat_profile(sea_state=4, duration_s=120, seed=1)``, with the default masses and
   motor of psr.dynamics and one assumption varied at a time (the table in docs/forces.md).

    .venv/bin/python benchmarks/bench_dynamics.py [--speed | --paper]
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import platform  # noqa: E402
import sys  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from psr import dynamics as dy  # noqa: E402
from psr import export, lookup, motion  # noqa: E402
from psr.inverse import InverseSolver  # noqa: E402
from psr.config import rig_from_config  # noqa: E402
from psr.workspace import SliderGrid, sweep  # noqa: E402

from timing import best_of  # benchmarks/timing.py, beside this script

ROOT = Path(__file__).resolve().parents[1]


def solver_for(config):
    # A coarser lookup table than the rig's keeps the set-up short: the exact inverse does
    # not depend on it, only its warm start does (tests/conftest.py).
    config = {**config, "rig": {**config.get("rig", {}), "lookup_table": {"increments": 400}}}
    rig = rig_from_config(config)
    return InverseSolver(rig, lookup.build(rig))


def travel_per_rev(config) -> float:
    return float(config.get("rig", {}).get("motors", {}).get("travel_per_rev_m", 0.2))


def loop_forces(design, r_m, masses, motor, h, v, a, corners_r):
    """The baseline: one call of the CasADi Function per tick, torque and margin in Python."""
    fn = dy.inverse_dynamics()
    metric = dy.metre_design(design, r_m)
    scale = metric.r / design.r
    params, mv = metric.params, masses.vector
    force = np.empty_like(h)
    for k in range(len(h)):
        force[k] = np.asarray(fn(corners_r[k] * scale, h[k], v[k], a[k], params, mv)).ravel()
    torque = motor.torque_nm(force, a)
    return force, torque, motor.available_torque_nm(motor.speed_rev_s(v)) / np.abs(torque)


def speed(config):
    solver = solver_for(config)
    rig = solver.rig
    motor = dy.Motor(travel_per_rev_m=travel_per_rev(config))
    masses = dy.Masses()
    profile = motion.boat_profile(sea_state=4, duration_s=600, seed=1, tick_hz=rig.tick_hz, n=64, domain_m=300)
    traj = export.trajectory(solver, profile)
    h, v, a = traj.heights_m[:6000], traj.velocity_mps[:6000], traj.accel_mps2[:6000]
    n = len(h)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, timing on one")
    print(f"1. trajectory: {n} ticks of boat motion, sea state 4, at {rig.tick_hz:g} Hz; rig r = {rig.r_m} m, "
          f"l = {rig.design.l} r, d = {rig.design.d} r")
    dy.forces_over_profile(rig.design, rig.r_m, masses, motor, h[:10], rig.tick_hz, velocity_mps=v[:10],
                           accel_mps2=a[:10])  # build the Functions outside the timing
    t_corners, corners = best_of(3, lambda: dy.solve_corners(rig.design, h / rig.r_m))
    t_fast, out = best_of(5, lambda: dy.forces_over_profile(rig.design, rig.r_m, masses, motor, h, rig.tick_hz,
                                                            corners, v, a))
    t_loop, (f_loop, tq_loop, _) = best_of(1, lambda: loop_forces(rig.design, rig.r_m, masses, motor, h, v, a,
                                                                   corners))
    assert np.allclose(f_loop, out.force_n, rtol=1e-12, atol=1e-9) and np.allclose(tq_loop, out.torque_nm)
    print(f"   {'corners along the trajectory (export.follow)':54s}{t_corners * 1e3:8.1f} ms")
    print(f"   {'forces + torques + margins, CasADi map (given corners)':54s}{t_fast * 1e3:8.1f} ms  "
          f"({n / t_fast:,.0f} ticks/s)")
    print(f"   {'the same, per-tick loop over the CasADi Function':54s}{t_loop * 1e3:8.1f} ms  "
          f"(speed-up {t_loop / t_fast:.1f}x)")
    print(f"   {'total with corners':54s}{(t_corners + t_fast) * 1e3:8.1f} ms  "
          f"(target < 500 ms)")

    design = rig.design
    grid = SliderGrid()
    dy.force_map(design, rig.r_m, masses, SliderGrid(n=20))
    t_map, fmap = best_of(3, lambda: dy.force_map(design, rig.r_m, masses, grid, constraints=rig.constraints))
    t_sweep, sw = best_of(3, lambda: sweep(design, grid))

    def point_loop():
        sol = sw.solution
        fs, fj = dy.static_force(), dy.corner_jacobian()
        params, mv, scale = dy.metre_design(design, rig.r_m).params, masses.vector, rig.r_m
        out = []
        for hk, xk in zip(sol.heights[sol.solved], sol.corners[sol.solved].reshape(-1, 9)):
            f = np.asarray(fs(xk * scale, hk * scale, params, mv)).ravel()
            out.append((f, np.linalg.cond(np.asarray(fj(xk, hk, design.params)))))
        return out

    t_points, _ = best_of(1, point_loop)
    print(f"2. force map: {grid.n} x {grid.n} grid, {int(fmap.solved.sum())} solved, {int(fmap.valid.sum())} valid")
    print(f"   {f'force_map (sweep {t_sweep * 1e3:.0f} ms included)':54s}{t_map * 1e3:8.1f} ms  (target < 2000 ms)")
    print(f"   {'per-point loop, static force + np.linalg.cond':54s}{t_points * 1e3:8.1f} ms  "
          f"(speed-up {t_points / (t_map - t_sweep):.1f}x on the force part)")
    print(f"   largest static force {fmap.max_force_n:.1f} N, force per payload weight {fmap.max_payload_ratio:.3f}, "
          f"condition {fmap.max_condition:.2f} over the valid points")
    print(f"trajectory_ms={t_fast * 1e3:.1f} corners_ms={t_corners * 1e3:.1f} trajectory_loop_ms={t_loop * 1e3:.1f} "
          f"force_map_ms={t_map * 1e3:.1f} force_map_loop_ms={t_points * 1e3:.1f}")


def paper(config):
    solver = solver_for(config)
    rig = solver.rig
    profile = motion.boat_profile(sea_state=4, duration_s=120, seed=1, tick_hz=rig.tick_hz)
    traj, report = export.plan(solver, profile)
    if not report.ok:
        print(report.text())
    h, v, a = traj.heights_m, traj.velocity_mps, traj.accel_mps2
    corners = dy.solve_corners(rig.design, h / rig.r_m)
    sea = slice(traj.lead_in, len(h) - traj.lead_out)
    print(f"3. the paper's claim: boat_profile(sea_state=4, duration_s=120, seed=1), {len(h)} ticks at "
          f"{rig.tick_hz:g} Hz ({traj.lead_in} lead-in, {traj.lead_out} lead-out); r = {rig.r_m} m, "
          f"l = {rig.design.l} r, d = {rig.design.d} r")
    print(f"   slider speed up to {np.abs(v[sea]).max():.2f} m/s, acceleration up to {np.abs(a[sea]).max():.2f} m/s^2 "
          f"on the sea; {np.abs(v).max():.2f} m/s, {np.abs(a).max():.2f} m/s^2 with the leads")
    base_m, base_motor = dy.Masses(), dy.Motor(travel_per_rev_m=travel_per_rev(config))
    print(f"   defaults: {base_m}")
    print(f"             Motor(travel_per_rev_m={base_motor.travel_per_rev_m}, pullout_curve=NEMA34_8_5NM_EXAMPLE, "
          f"rotor_inertia_kgm2={base_motor.rotor_inertia_kgm2}, efficiency={base_motor.efficiency}, "
          f"safety_factor={base_motor.safety_factor})")
    cases = [("defaults", base_m, base_motor)]
    for cw in (0.0, 3.0, 9.0, 12.0):
        cases.append((f"counterweight {cw:g} kg", replace(base_m, counterweight_kg=cw), base_motor))
    cases += [("payload 30 kg", replace(base_m, payload_kg=30.0), base_motor),
              ("payload centre 0.3 m up", replace(base_m, payload_com_m=(0.0, 0.0, 0.3)), base_motor),
              ("payload 0.1 m off-centre", replace(base_m, payload_com_m=(0.1, 0.0, 0.1)), base_motor),
              ("carriage 4 kg", replace(base_m, carriage_kg=4.0), base_motor),
              ("safety factor 1", base_m, replace(base_motor, safety_factor=1.0)),
              ("safety factor 2", base_m, replace(base_motor, safety_factor=2.0)),
              ("travel 0.1 m a turn", base_m, replace(base_motor, travel_per_rev_m=0.1)),
              ("travel 0.3 m a turn", base_m, replace(base_motor, travel_per_rev_m=0.3)),
              ("no counterweight, safety factor 1", replace(base_m, counterweight_kg=0.0),
               replace(base_motor, safety_factor=1.0)),
              ("no counterweight, 0.1 m a turn", replace(base_m, counterweight_kg=0.0),
               replace(base_motor, travel_per_rev_m=0.1))]
    print(f"   {'case':36s} {'peak F':>8s} {'peak T':>8s} {'at':>9s} {'min margin':>10s} {'at':>9s} {'when':>8s} "
          f"{'peak P':>7s}   (sea only; margin with leads)")
    for name, masses, motor in cases:
        out = dy.forces_over_profile(rig.design, rig.r_m, masses, motor, h, rig.tick_hz, corners, v, a)
        f, tq, m, sp = out.force_n[sea], out.torque_nm[sea], out.margin[sea], out.speed_rev_s[sea]
        kt = np.unravel_index(np.argmax(np.abs(tq)), tq.shape)
        km = np.unravel_index(np.argmin(m), m.shape)
        print(f"   {name:36s} {np.abs(f).max():6.1f} N {np.abs(tq[kt]):5.2f} Nm {sp[kt]:+5.2f} r/s {m[km]:10.2f} "
              f"{sp[km]:+5.2f} r/s {out.t_s[sea][km[0]]:6.1f} s {np.abs(out.power_w[sea]).max():5.0f} W   "
              f"({out.min_margin.min():.2f})")


def main():
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    which = sys.argv[1] if len(sys.argv) > 1 else ""
    if which in ("", "--speed"):
        speed(config)
    if which in ("", "--paper"):
        paper(config)


if __name__ == "__main__":
    main()
