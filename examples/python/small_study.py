#!/usr/bin/env python3
"""A small study, notebook style: three solvers x five seeds on the paper's circle at one
budget, run on Python threads (kinetune releases the GIL while it computes), summarised as a
table of medians and drawn as convergence curves with Matplotlib when it is installed.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/small_study.py --output out/study-py

Each run is serial inside and seeded, so the table is the same whatever the thread count.
For large studies, `kinetune study` (resumable, statistics, reports) is the tool.
"""
import argparse
import os
import pathlib
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import kinetune

# %% The study: solvers x seeds at one budget.
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--case", default="paper-circle")
parser.add_argument("--budget", type=int, default=5000)
parser.add_argument("--seeds", type=int, default=5)
parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
parser.add_argument("--output", default="out/study-py", help="folder for the figure")
parser.add_argument("--smoke", action="store_true", help="a tiny budget (smoke test)")
args = parser.parse_args()
if args.smoke:
    args.budget, args.seeds = 300, 2

problem = kinetune.TrackingProblem(args.case)
solvers = ["cfa_abc", "abc", "pagmo_pso" if "pagmo_pso" in kinetune.solvers() else "firefly"]
runs = [(solver, seed) for solver in solvers for seed in range(1, args.seeds + 1)]


def run(solver_seed):
    solver, seed = solver_seed
    return kinetune.minimize(problem, solver, options={"preset": "kinetune", "parallel": False},
                             seed=seed, budget=args.budget)


with ThreadPoolExecutor(args.threads) as pool:
    summaries = dict(zip(runs, pool.map(run, runs)))

# %% The table: median and best J per solver.
print(f"{args.case}, {args.budget} evaluations, seeds 1-{args.seeds}")
print(f"{'solver':<12} {'median J':>12} {'best J':>12}")
for solver in solvers:
    J = np.array([summaries[(solver, seed)].J for seed in range(1, args.seeds + 1)])
    print(f"{solver:<12} {np.median(J):12.6g} {J.min():12.6g}")

# %% The figure: best-so-far J against evaluations, one line per run.
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("Matplotlib is not installed (Debian: python3-matplotlib): no figure")
else:
    figure, axes = plt.subplots(figsize=(7, 4.5))
    for i, solver in enumerate(solvers):
        for seed in range(1, args.seeds + 1):
            h = summaries[(solver, seed)].history
            axes.step(h["evaluations"], h["best_f"], where="post", color=f"C{i}", alpha=0.7,
                      label=solver if seed == 1 else None)
    axes.set_xlabel("objective evaluations")
    axes.set_ylabel("best J so far")
    axes.set_yscale("log")
    axes.set_title(f"{args.case}: convergence of {len(runs)} runs")
    axes.legend()
    folder = pathlib.Path(args.output)
    folder.mkdir(parents=True, exist_ok=True)
    figure.savefig(folder / "convergence.png", dpi=120, bbox_inches="tight")
    print(f"wrote {folder / 'convergence.png'}")
