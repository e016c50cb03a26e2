"""A sea state, not one sample of it (docs/sizing.md): what each realisation of the sea
asks of the sized rig, the statistics over the realisations it is sized to, and the check
of the realisations it was not sized to.

The rule. A rig is sized to ``N`` realisations of the sea (seeds ``seed .. seed + N - 1``,
each of the requirement's duration): psr size accepts it only when every one of them
passes every check (:func:`psr.export.plan`), so for each of rail travel, slider speed,
acceleration and torque the rig holds the largest of the ``N`` realisations' maxima. For
maxima that are independent and identically distributed (realisations of one sea at
independent seeds), an unseen realisation's maximum exceeds the largest of ``N`` with
probability exactly ``1 / (N + 1)`` (an order statistic: each of the ``N + 1`` is the
largest with equal chance), whatever the distribution; for all four quantities at once the
chance is at most ``4 / (N + 1)`` (each other check, the joint angles', is held the same
way: ``k`` checks, at most ``k / (N + 1)``). The probability itself is uncertain with one set of
``N``: it is Beta(1, N) distributed, below ``1 - 0.1 ** (1 / N)`` nine times in ten. The
rig's margins (rail margin, the screen's 2 % on speed and acceleration, a torque margin of
1.03, rounding up) only lower it. The held-out realisations (the next seeds) measure it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: The quantities a realisation asks of the rig: (key, the check that passes or fails
#: it, unit of the demand). Each is measured over the sea's own ticks (the export's leads
#: from and to home, the same for every realisation and within 80 % of the limits, are
#: left out): rail travel, a slider's largest distance from the middle of the usable rail
#: (the travel less its margin at both ends) against half of it; speed and acceleration as
#: the checks measure them (per tick or smoothed, the larger), against the limit; torque,
#: the largest share of the available torque required (1 / the least margin) against 1.
QUANTITIES = (("travel", "rail travel", "m"), ("speed", "speed", "m/s"), ("acceleration", "acceleration", "m/s^2"),
              ("torque", "torque", "of the available torque"))


def demands(rig, traj, forces=None) -> dict[str, tuple[float, float]] | None:
    """What one realisation's trajectory ``traj`` (:func:`psr.export.plan`'s, on ``rig``)
    asks: ``{quantity: (demand, capacity)}`` for each of :data:`QUANTITIES`; None without
    a trajectory (a sample out of reach). ``forces``: the trajectory's
    :func:`psr.safety.commanded_forces`, computed here if not given."""
    from ..safety import commanded_forces, follow

    if traj is None:
        return None
    sea = slice(traj.lead_in, len(traj.t_s) - traj.lead_out)
    if forces is None:
        corners, _ = follow(rig.design, traj.heights_m / rig.r_m)
        forces = commanded_forces(rig, traj.commanded, corners)
    lim = rig.limits
    lo, hi = rig.travel_m[0] + lim.rail_margin_m, rig.travel_m[1] - lim.rail_margin_m
    h = traj.heights_m[sea]
    margin = np.asarray(forces.margin)[sea]
    least = float(np.min(margin)) if margin.size else math.inf
    return {"travel": (float(np.max(np.abs(h - (lo + hi) / 2))), (hi - lo) / 2),
            "speed": (float(np.max(np.abs(traj.commanded.speed_mps[sea]))), lim.speed_mps),
            "acceleration": (float(np.max(np.abs(traj.commanded.accel_mps2[sea]))), lim.acceleration_mps2),
            "torque": (0.0 if math.isinf(least) else 1.0 / least if least > 0 else math.inf, 1.0)}


@dataclass
class Realisation:
    """One realisation of the sea planned on the sized rig: its seed, whether every check
    passes, the first failure (empty if none) and :func:`demands`."""

    seed: int
    ok: bool
    first_failure: str
    demand: dict | None
    estimated: bool = False  # out of reach: the screen's estimate (no torque), not the plan's

    @classmethod
    def of(cls, seed: int, rig, traj, report, forces=None) -> Realisation:
        """The realisation at ``seed`` from its plan on ``rig`` (``traj``, ``report``)."""
        return cls(int(seed), bool(report.ok), "" if report.ok else report.first_failure(),
                   demands(rig, traj, forces))

    def in_hand(self, key: str) -> float | None:
        """The share of the rig's capacity this realisation leaves unused, 1 - demand /
        capacity (negative: it asks more than the rig has); None without figures."""
        if self.demand is None or self.demand.get(key) is None:
            return None
        need, have = self.demand[key]
        return 1.0 - need / have

    def least_in_hand(self) -> tuple[str, float | None]:
        """The quantity this realisation leaves least of, and that share."""
        known = [k for k, _, _ in QUANTITIES if self.in_hand(k) is not None]
        if not known:
            return "reachable", None
        key = min(known, key=self.in_hand)
        return key, self.in_hand(key)

    def as_json(self) -> dict:
        return {"seed": self.seed, "ok": self.ok, "first_failure": self.first_failure, "estimated": self.estimated,
                "in_hand": {k: self.in_hand(k) for k, _, _ in QUANTITIES},
                "demand": {k: (self.demand[k][0] if self.demand and self.demand.get(k) else None)
                           for k, _, _ in QUANTITIES}}


@dataclass
class SeaState:
    """The realisations a rig was sized to and those it was checked against."""

    sized: list[Realisation]
    held_out: list[Realisation] = field(default_factory=list)

    @property
    def exceedance(self) -> float:
        """The chance an unseen realisation's maximum of one quantity exceeds the largest
        of the sizing's: 1 / (N + 1)."""
        return 1.0 / (len(self.sized) + 1)

    @property
    def exceedance_90(self) -> float:
        """The exceedance's upper bound at 90 % confidence: 1 - 0.1 ** (1 / N)."""
        return 1.0 - 0.1 ** (1.0 / len(self.sized))

    def statistics(self, key: str) -> dict:
        """Over the sizing's realisations, the maxima of ``key`` (its demand): the mean, the
        standard deviation, the mean's standard error, the largest (what the rig holds) and
        its seed, and the rig's capacity."""
        rows = [(r.demand[key][0], r.seed, r.demand[key][1]) for r in self.sized if r.demand]
        x = np.array([v for v, _, _ in rows])
        k = int(np.argmax(x))
        sd = float(np.std(x, ddof=1)) if len(x) > 1 else 0.0
        return {"mean": float(np.mean(x)), "sd": sd, "standard_error": sd / math.sqrt(len(x)),
                "largest": float(x[k]), "largest_seed": rows[k][1], "capacity": rows[k][2]}

    def worst_held_out(self) -> tuple[Realisation, str, float | None] | None:
        """The held-out realisation that leaves least in hand, its quantity and share: a
        failing one first (the first by seed), else the smallest share."""
        if not self.held_out:
            return None
        bad = [r for r in self.held_out if not r.ok]
        if bad:
            r = bad[0]
            key, share = r.least_in_hand()
            return r, key, share
        r = min(self.held_out, key=lambda r: r.least_in_hand()[1])
        return (r, *r.least_in_hand())

    def as_json(self) -> dict:
        worst = self.worst_held_out()
        return {"seeds": [r.seed for r in self.sized], "exceedance_per_quantity": self.exceedance,
                "exceedance_per_quantity_90": self.exceedance_90,
                "quantities": {k: {"unit": unit, **self.statistics(k)} for k, _, unit in QUANTITIES},
                "holdout": {"seeds": [r.seed for r in self.held_out], "fit": all(r.ok for r in self.held_out),
                            "failing": [r.seed for r in self.held_out if not r.ok],
                            "worst": None if worst is None else {"seed": worst[0].seed, "quantity": worst[1],
                                                                 "in_hand": worst[2]},
                            "realisations": [r.as_json() for r in self.held_out]}}


def hold_out(req, solver, tick_hz: float, screen=None) -> list[Realisation]:
    """Each held-out realisation of ``req``'s sea (``req.holdout_seeds``) planned on the
    sized rig of ``solver`` by :func:`psr.export.plan`, every check, as the sizing's own.
    One with a sample out of reach has no trajectory: its rail travel, speed and
    acceleration are then the sizing's screen's (``screen(profile)``, a
    :class:`psr.sizing.Screen` of it), marked estimated, its torque unknown."""
    from .. import export

    rig = solver.rig
    lim = rig.limits
    out = []
    for seed in req.holdout_seeds:
        profile = req.sea_profile(seed, tick_hz)
        traj, report = export.plan(solver, profile)
        r = Realisation.of(seed, rig, traj, report)
        if traj is None and screen is not None:
            s = screen(profile)
            if s.angles_ok:
                half = (rig.travel_m[1] - rig.travel_m[0]) / 2 - lim.rail_margin_m
                r.demand = {"travel": (s.excursion_m(rig.r_m), half), "speed": (s.speed_mps(rig.r_m), lim.speed_mps),
                            "acceleration": (s.accel_mps2(rig.r_m), lim.acceleration_mps2), "torque": None}
                r.estimated = True
        out.append(r)
    return out
