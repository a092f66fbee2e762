#!/usr/bin/env python3
"""The paper's circle, polished two ways from the same start: SciPy's L-BFGS-B driven by
kinetune's exact gradient of J, beside kinetune's own Ceres fit on the residuals.

Gradient fits from small random weights often stop at poor local minima, so both start from a
short CFA-ABC run (1,000 evaluations), as the "CFA-ABC then Ceres" designs do.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/scipy_vs_ceres.py

SciPy is optional (Debian: python3-scipy); without it only the Ceres fit runs.
"""
import argparse
import time

import numpy as np

import kinetune


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="paper-circle")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--iterations", type=int, default=200,
                        help="iterations of each local fit")
    parser.add_argument("--smoke", action="store_true", help="a few iterations (smoke test)")
    parser.add_argument("--output", help="unused; accepted for the smoke test's uniform call")
    args = parser.parse_args()
    start_budget = 1000
    if args.smoke:
        args.iterations, start_budget = 3, 200

    problem = kinetune.TrackingProblem(args.case)
    lower, upper = problem.bounds
    start = kinetune.minimize(problem, "cfa_abc", options={"preset": "kinetune"},
                              seed=args.seed, budget=start_budget)
    print(f"{args.case}: start from CFA-ABC ({start.evaluations} evaluations): J = {start.J:.6g}")

    t0 = time.perf_counter()
    ceres = kinetune.minimize(problem, "ceres", options={"max_iterations": args.iterations},
                              x0=start.x)
    ceres_s = time.perf_counter() - t0
    print(f"  kinetune ceres (residuals, exact Jacobian): J = {ceres.J:.6g}  "
          f"({ceres.evaluations} evaluations, {ceres.termination}, {ceres_s:.2f} s)")

    try:
        from scipy.optimize import minimize as scipy_minimize
    except ImportError:
        print("  SciPy is not installed (Debian: python3-scipy): L-BFGS-B skipped")
        return
    t0 = time.perf_counter()
    fit = scipy_minimize(problem.evaluate_with_gradient, start.x, jac=True, method="L-BFGS-B",
                         bounds=list(zip(lower, upper)),
                         options={"maxiter": args.iterations})
    scipy_s = time.perf_counter() - t0
    print(f"  SciPy L-BFGS-B (exact gradient of J):       J = {fit.fun:.6g}  "
          f"({fit.nfev} evaluations, {fit.message}, {scipy_s:.2f} s)")


if __name__ == "__main__":
    main()
