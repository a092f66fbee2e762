#!/usr/bin/env python3
"""What calling kinetune from Python costs on top of the rollout itself.

TrackingProblem.evaluate(x) from Python (argument checks, the GIL released and taken back, the
float returned) against the same rollouts run back to back in C++: evaluate_batch(X,
simd=False) over rows that are all x runs the C++ Evaluate in a loop, with one Python call for
the whole batch (simd=True would put the rows in SIMD lanes: a faster rollout, not the same
one). Both are timed in interleaved blocks by this thread's CPU clock (time.thread_time: the
time other jobs on a shared machine take the core away is not counted), and the best block of
each kind is kept.

    PYTHONPATH=build/python /usr/bin/python3 python/bench/evaluate_overhead.py [--quick]

Prints the per-call overhead in ns and as a percentage of one rollout (the aim: < 5%).
"""
import argparse
import time

import numpy as np

import kinetune


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="paper-circle")
    parser.add_argument("--calls", type=int, default=2000, help="evaluations per block")
    parser.add_argument("--blocks", type=int, default=25, help="timed blocks of each kind")
    parser.add_argument("--quick", action="store_true", help="a few blocks (smoke test)")
    args = parser.parse_args()
    if args.quick:
        args.calls, args.blocks = 50, 2

    problem = kinetune.TrackingProblem(args.case)
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.1, 0.1, problem.dimension)  # a rollout that stays finite
    X = np.tile(x, (args.calls, 1))
    J = problem.evaluate(x)
    assert np.all(problem.evaluate_batch(X, simd=False) == J)

    evaluate = problem.evaluate
    clock = time.thread_time
    per_call_python, per_call_cpp = [], []
    for _ in range(args.blocks):
        start = clock()
        for _ in range(args.calls):
            evaluate(x)
        per_call_python.append((clock() - start) / args.calls)
        start = clock()
        problem.evaluate_batch(X, simd=False)
        per_call_cpp.append((clock() - start) / args.calls)

    python_s, cpp_s = min(per_call_python), min(per_call_cpp)
    overhead_s = python_s - cpp_s
    print(f"case {args.case}: {args.blocks} blocks of {args.calls} evaluations each way, "
          f"best block, thread CPU time")
    print(f"  rollout in C++ (one by one)      {cpp_s * 1e6:9.3f} us per evaluation")
    print(f"  evaluate(x) from Python           {python_s * 1e6:9.3f} us per call")
    print(f"  overhead of the Python call       {overhead_s * 1e9:9.0f} ns = "
          f"{100.0 * overhead_s / cpp_s:.2f}% of a rollout")


if __name__ == "__main__":
    main()
