"""The cost of a boat profile on the grid chosen for its sea (docs/motion.md).

A 120 s profile at 10 Hz (psr.motion.boat_profile, in this process) for sea states 1, 4
(the default 400 m x 128 grid), 6-9, swells of Hs 2 m at Tp 15 and 20 s and a 50 m hull on a
1 s sea (256 modes per side, the most a chosen grid has), each on the grid
psr.waves.choose_grid takes for it: the grid, its modes, the sea's Hs and the time, best
of ``--repeat`` runs, with the load average (the cost is the modes', not the domain's).

    .venv/bin/python benchmarks/bench_sea_grid.py [--repeat 1]
"""

import argparse
import os
import time

from psr import motion

CASES = [("sea state 1", dict(sea_state=1)), ("sea state 4", dict(sea_state=4)), ("sea state 6", dict(sea_state=6)),
         ("sea state 7", dict(sea_state=7)), ("sea state 8", dict(sea_state=8)), ("sea state 9", dict(sea_state=9)),
         ("swell Hs 2 m, Tp 15 s", dict(sea_state=None, significant_height_m=2.0, peak_period_s=15.0)),
         ("swell Hs 2 m, Tp 20 s", dict(sea_state=None, significant_height_m=2.0, peak_period_s=20.0)),
         # the most a chosen grid costs: 256 modes per side (waves.CHOSEN_MAX_N)
         ("50 m hull, Tp 1 s", dict(sea_state=None, significant_height_m=0.1, peak_period_s=1.0, length_m=50.0))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    for label, kw in CASES:
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            profile = motion.boat_profile(duration_s=120.0, tick_hz=10.0, **kw)
            times.append(time.perf_counter() - start)
        sea, _, _ = motion.boat_sea_and_hull(**kw)
        print(f"{label:24s} grid {profile.meta['domain_m']:g} m x {profile.meta['n']}, {sea.kx.size} modes, "
              f"Hs {sea.significant_height_m:.3f} m of {profile.meta['significant_height_m']:g}: "
              f"{min(times):.2f} s (load {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
