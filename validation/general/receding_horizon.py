#!/usr/bin/env python3
"""The general network under a receding-horizon optimiser, on the held-out paths.

A prototype study, not a toolbox feature: it asks whether an online optimiser on top of the
designed network wins the paths where one network for all paths loses to Kanayama's law tuned
on each path. At every control step k it minimises, over the next `steps` wheel commands
u[k..k+h-1] within the wheel-speed box,

    sum_{j=1..h} |r[k+j+lead] - q[k+j]|^2  +  w_r sum_{j=0..h-1} |u[k+j] - u[k+j-1]|^2

(eq. 38's error, heading wrapped, and the recipe's wheel-rate term with its weight) on the
paper's Euler model, applies u[k] and starts again at k+1. Modes:

  network            the designed network alone (the recipe as it ships; a check of this file)
  mpc                the optimiser started from zero commands, then from its previous solution
  network-mpc        started from the network's own rollout over the horizon and from the
                     previous solution shifted by one step; the better of the two is applied
  network-tail-mpc   the network also drives `--tail` more steps after the horizon, and their
                     cost counts (the network's cost-to-go as the terminal cost)

The network's rollout and J are computed here from paper-preset sections 1, 3 and 5; before
scoring, the script checks both against the toolbox (kinetune.simulate's wheel speeds and
kinetune.TrackingProblem's J) on every held-out path and stops if they differ by more than 1e-12.

    validation/general/receding_horizon.py --kanayama DIR/generalisation.csv --path-seed 3 \\
        --mode network-mpc --steps 20 [--tail 40] [--seeds 1,2,3] [--work /tmp/rh]

where DIR is the held-out program's output for the same path seed
(`build/validation/bound/generalisation --path-seed 3 --no-bound --out-dir DIR`), which holds
Kanayama's law tuned on each path. The designs are `kinetune design general-2hz --seed s` (in
--work when missing; the 2 Hz recipe this study measured). Needs the Python module
(build/python), numpy and scipy (python3-numpy, python3-scipy). Prints one row per path and
the bar's summary (wins, median and worst ratio of the median over the design seeds to the
tuned law); validation/results/general_structure.md
records its output.
"""
import argparse
import csv
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import least_squares

DT = 0.5  # the bar's sampling period


def held_out_suite(base_case, seed):
    """The held-out generator of validation/bound/generalisation.cc (HeldOutPaths), 20 paths."""
    return {"name": "held-out", "seed": seed,
            "counts": {"circle": 4, "figure_eight": 4, "weave": 4, "lane_change": 4, "curve": 3,
                       "straight": 1},
            "speed_mps": [0.03, 0.2], "max_turn_rate_radps": 0.95, "max_curvature_1pm": 14.2,
            "horizon_s": [60, 90], "offset": {"position_m": 0.5, "heading_rad": 1.0},
            "case": base_case}


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


class Path:
    """One held-out case: its reference every DT, start, horizon and the network's inputs."""

    def __init__(self, case, kt):
        self.case = case
        self.name = case["name"]
        self.N = case["horizon"]
        self.lead = case["objective"]["reference_lead"]
        self.L = case["robot"]["axle_length_m"]
        self.limit = case["robot"]["max_wheel_speed_mps"] or 5.0
        self.rate_weight = case["objective"]["wheel_rate_weight"]
        rows = np.loadtxt(case["trajectory"]["file"], delimiter=",", skiprows=1)
        every = int(round(DT / (rows[1, 0] - rows[0, 0])))
        self.R = rows[::every, 1:4]
        p = case["initial_pose"]
        self.q0 = np.array([p["x_m"], p["y_m"], p["theta_rad"]])
        self.kt = kt

    def step(self, q, u):
        v, w = (u[0] + u[1]) / 2, (u[0] - u[1]) / self.L
        return np.array([q[0] + v * math.cos(q[2]) * DT, q[1] + v * math.sin(q[2]) * DT,
                         q[2] + w * DT])

    def error_robot(self, j, q):
        e = self.R[j + self.lead] - q
        e[2] = wrap(e[2])
        c, s = math.cos(q[2]), math.sin(q[2])
        return np.array([c * e[0] + s * e[1], -s * e[0] + c * e[1], e[2]])

    def J(self, U):
        q, total = self.q0, 0.0
        for k in range(self.N):
            e = self.R[k + self.lead] - q
            e[2] = wrap(e[2])
            total += float(e @ e)
            q = self.step(q, U[k])
        return total / (2 * self.N)


class Network:
    """The recipe's MLP (feedforward_twist output, bipolar sigmoid, 8 inputs), as the toolbox
    runs it: d = V in - B1, out = W F(d) - B2, (V, Omega) = twist_ref + out, wheels clipped."""

    def __init__(self, weights, structure, path, kt):
        h, n = structure["hidden_size"], len(structure["inputs"])
        assert structure["inputs"] == ["ex", "ey", "eth", "ex_prev", "ey_prev", "eth_prev",
                                       "v_ref", "w_ref"], "the recipe's inputs only"
        assert structure["output"] == "feedforward_twist"
        x = np.asarray(weights)
        self.V = x[:h * n].reshape(h, n)
        self.b1 = x[h * n:h * n + h]
        self.W = x[h * n + h:h * n + 3 * h].reshape(2, h)
        self.b2 = x[h * n + 3 * h:]
        sim = kt.simulate(path.case, x)
        self.v_ref, self.w_ref = sim["vref_mps"], sim["wref_radps"]
        self.sim_wheels = np.stack([sim["vr_mps"], sim["vl_mps"]], 1)[:path.N]
        self.path = path

    def command(self, j, em, em_prev):
        p = self.path
        d = self.V @ np.array([*em, *em_prev, self.v_ref[j], self.w_ref[j]]) - self.b1
        o = self.W @ (2 / (1 + np.exp(-d)) - 1) - self.b2
        v, w = self.v_ref[j] + o[0], self.w_ref[j] + o[1]
        return np.clip([v + w * p.L / 2, v - w * p.L / 2], -p.limit, p.limit)

    def rollout(self, k, q, em_prev, steps):
        """The network's commands for steps k..k+steps-1 on the model, from q at step k."""
        out = []
        for j in range(k, k + steps):
            em = self.path.error_robot(j, q)
            u = self.command(j, em, em if j == 0 else em_prev)
            out.append(u)
            em_prev, q = em, self.path.step(q, u)
        return np.array(out), q, em_prev


def receding_horizon(path, net, mode, steps, tail):
    """The applied wheel speeds of the whole horizon under `mode`."""
    q, u_prev, em_prev, previous = path.q0.copy(), np.zeros(2), None, None
    U = []
    for k in range(path.N):
        em = path.error_robot(k, q)
        if mode == "network":
            u = net.command(k, em, em if k == 0 else em_prev)
        else:
            h = min(steps, path.N - k)
            t = min(tail, path.N - k - h) if mode == "network-tail-mpc" else 0

            def residuals(z, h=h, t=t, k=k, q=q, u_prev=u_prev, em_prev=em_prev):
                # The optimised commands, then (network-tail-mpc) the network's own.
                Z = z.reshape(h, 2)
                qq, r, last, e_prev = q, [], u_prev, em if em_prev is None else em_prev
                for j in range(k, k + h + t):
                    e_robot = path.error_robot(j, qq)
                    u = Z[j - k] if j < k + h else net.command(j, e_robot, e_prev)
                    e_prev, qq = e_robot, path.step(qq, u)
                    e = path.R[j + 1 + path.lead] - qq
                    e[2] = wrap(e[2])
                    r += [*e, *(math.sqrt(path.rate_weight) * (u - last))]
                    last = u
                return np.array(r)

            starts = []
            if mode == "mpc":
                starts.append(np.zeros((h, 2)) if previous is None else previous[:h])
            else:
                starts.append(net.rollout(k, q, em_prev, h)[0])
                if previous is not None and mode == "network-mpc":
                    starts.append(previous[:h])
            best, best_cost = None, math.inf
            for z0 in starts:
                z0 = np.clip(z0.ravel(), -path.limit, path.limit)
                sol = least_squares(residuals, z0, bounds=(-path.limit, path.limit),
                                    method="trf", xtol=1e-9, ftol=1e-9)
                if sol.cost < best_cost:
                    best, best_cost = sol.x.reshape(h, 2), sol.cost
            u = best[0]
            # The previous solution shifted by one step, its last command held.
            previous = np.vstack([best[1:], best[-1:]]) if h > 1 else best
            if len(previous) < steps:
                previous = np.vstack([previous, np.repeat(previous[-1:], steps - len(previous), 0)])
        U.append(u)
        em_prev, q, u_prev = em, path.step(q, u), u
    return np.array(U)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kinetune", default=os.path.join(root, "build", "kinetune"))
    ap.add_argument("--python-path", default=os.path.join(root, "build", "python"))
    ap.add_argument("--kanayama", required=True, help="the held-out program's generalisation.csv")
    ap.add_argument("--path-seed", type=int, required=True)
    ap.add_argument("--mode", choices=["network", "mpc", "network-mpc", "network-tail-mpc"],
                    default="network-mpc")
    ap.add_argument("--steps", type=int, default=20, help="the optimised horizon, in steps")
    ap.add_argument("--tail", type=int, default=40, help="network-tail-mpc: the network's steps")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--work", default="/tmp/receding-horizon")
    args = ap.parse_args()
    sys.path.insert(0, args.python_path)
    import kinetune as kt

    seeds = [int(s) for s in args.seeds.split(",")]
    os.makedirs(args.work, exist_ok=True)
    general = json.loads(subprocess.run([args.kinetune, "show-design", "general-2hz"],
                                        check=True, capture_output=True, text=True).stdout)
    base = general["suite"]["case"]
    paths_dir = os.path.join(args.work, f"paths-{args.path_seed}")
    if not os.path.isdir(paths_dir):
        suite_file = os.path.join(args.work, f"held-out-{args.path_seed}.json")
        with open(suite_file, "w") as f:
            json.dump(held_out_suite(base, args.path_seed), f)
        subprocess.run([args.kinetune, "show-suite", suite_file, "--paths", paths_dir],
                       check=True, capture_output=True)
    weights = {}
    for s in seeds:
        out = os.path.join(args.work, f"general-{s}")
        if not os.path.exists(os.path.join(out, "controller.json")):
            subprocess.run([args.kinetune, "design", "general-2hz", "--seed", str(s), "--output",
                            out, "--no-bound", "--no-figures", "-q", "--force"], check=True)
        with open(os.path.join(out, "controller.json")) as f:
            weights[s] = json.load(f)["weights"]
    tuned = {r["path"]: float(r["J"]) for r in csv.DictReader(open(args.kanayama))
             if r["controller"] == "kanayama-per-path"}

    rows, started = [], time.time()
    for case_file in sorted(glob.glob(os.path.join(paths_dir, "held-out-*.json"))):
        with open(case_file) as f:
            case = json.load(f)
        case["trajectory"]["file"] = os.path.join(paths_dir, case["trajectory"]["file"])
        path = Path(case, kt)
        Js = []
        for s in seeds:
            net = Network(weights[s], case["controller"], path, kt)
            plain = receding_horizon(path, net, "network", 0, 0)
            toolbox_J = kt.TrackingProblem(case).metrics(np.asarray(weights[s]))["J"]
            if (np.abs(plain - net.sim_wheels).max() > 1e-12 or
                    abs(path.J(plain) - toolbox_J) > 1e-12 * max(1.0, toolbox_J)):
                sys.exit(f"{path.name}, seed {s}: this file's network or J differs from the "
                         "toolbox's; fix it before trusting its numbers")
            U = plain if args.mode == "network" else receding_horizon(path, net, args.mode,
                                                                        args.steps, args.tail)
            Js.append(path.J(U))
        median = statistics.median(Js)
        ratio = median / tuned[path.name]
        rows.append((path.name, median, tuned[path.name], ratio))
        print(f"{path.name:26s} median J {median:.6f}  tuned Kanayama {tuned[path.name]:.6f}  "
              f"ratio {ratio:.3f}  ({time.time() - started:.0f} s)", flush=True)
    ratios = [r[3] for r in rows]
    worst = max(rows, key=lambda r: r[3])
    print(f"mode {args.mode}, steps {args.steps}, path seed {args.path_seed}, design seeds "
          f"{args.seeds}: wins {sum(r < 1 for r in ratios)}/{len(rows)}, median ratio "
          f"{statistics.median(ratios):.3f}, worst {worst[3]:.3f} ({worst[0]})")


if __name__ == "__main__":
    main()
