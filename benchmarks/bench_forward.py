"""Forward solver on one 200 x 200 grid (l = d = 1, the paper's sweep), on one core.

Prints, for psr's compiled continuation and for the plain batched-numpy Newton
(same continuation, same CasADi model, np.linalg.solve per layer): grid size,
solved points, Newton iterations, wall time, solves per second, and the ratio.

    .venv/bin/python benchmarks/bench_forward.py
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import platform  # noqa: E402

import numpy as np  # noqa: E402

from psr import Design, solve_grid  # noqa: E402
from psr import compiled  # noqa: E402

from timing import best_of  # benchmarks/timing.py, beside this script


def main():
    design = Design(1.0, 1.0)
    h = np.linspace(0.0, 5.0, 200)
    if compiled.library() is None:
        raise SystemExit("no compiled solver on this machine: nothing to compare")
    solve_grid(design, h, h)  # build and load the library outside the timing
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, timing on one")
    print(f"grid: slider 1 at 2.5 r, sliders 2 and 3 at {h.size} x {h.size} heights in [0, 5] r, l = d = 1")
    rows = {}
    for name, use, repeat in (("psr compiled", True, 20), ("numpy batched baseline", False, 3)):
        seconds, grid = best_of(repeat, lambda c=use: solve_grid(design, h, h, use_compiled=c))
        its = grid.iterations[grid.solved]
        rows[name] = seconds
        print(f"{name:24s} solved {grid.solved.sum():6d} / {h.size**2}  iterations mean {its.mean():.2f} "
              f"max {its.max():2d}  {seconds * 1e3:8.1f} ms  {grid.solved.sum() / seconds:12,.0f} solves/s")
    fast, base = rows["psr compiled"], rows["numpy batched baseline"]
    print(f"speed-up {base / fast:.1f}x")
    print(f"forward_grid_ms={fast * 1e3:.1f} baseline_ms={base * 1e3:.1f}")


if __name__ == "__main__":
    main()
