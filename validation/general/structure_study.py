#!/usr/bin/env python3
"""How the structure of `kinetune design general` was chosen.

Each variant designs one network over a training suite (seed 11, 32 cases: circles both ways,
figure-eights, weaves, lane changes, curves, straights; 0.03-0.2 m/s, starts up to 0.5 m and
1 rad off) with CFA-ABC (kinetune preset) then Ceres, seed 1, 20,000 evaluations, and scores it
on a validation suite (seed 99, 20 cases) written as CSV paths, beside Kanayama's law tuned on
each validation path alone (CFA-ABC then Ceres, 3,000 evaluations, seed 1) under the same
robot limits and objective.

    validation/general/structure_study.py [--kinetune build/kinetune] [--work /tmp/structure]
        [VARIANT ...]        (default: every variant; the table goes to stdout)

Uses only the kinetune command line (design, show-suite, evaluate) and Python's standard
library. validation/results/general_structure.md records its output.
"""
import argparse
import json
import os
import statistics
import subprocess
import time

ALL_SIGNALS = "ex,ey,eth,ex_prev,ey_prev,eth_prev,v_ref,w_ref"
# name: (hidden, inputs, output, robot, objective)
VARIANTS = {
    "twist-h10": (10, "ex,ey,eth,v_ref,w_ref", "twist", {}, {}),
    "twist-h16": (16, "ex,ey,eth,v_ref,w_ref", "twist", {}, {}),
    "wheels-h10": (10, "ex,ey,eth,v_ref,w_ref", "wheel_speeds", {}, {}),
    "twist-h16-prev-wheels": (16, "ex,ey,eth,v_ref,w_ref,vr_prev,vl_prev", "twist", {}, {}),
    "ff-h10": (10, "ex,ey,eth,v_ref,w_ref", "feedforward_twist", {}, {}),
    "ff-h16": (16, "ex,ey,eth,v_ref,w_ref", "feedforward_twist", {}, {}),
    "ff-h10-prev-errors": (10, ALL_SIGNALS, "feedforward_twist", {}, {}),
    "ff-limit": (10, ALL_SIGNALS, "feedforward_twist", {"max_wheel_speed_mps": 0.5}, {}),
    "ff-limit-rate1": (10, ALL_SIGNALS, "feedforward_twist", {"max_wheel_speed_mps": 0.5},
                       {"wheel_rate_weight": 1.0}),
    "ff-limit-rate2": (10, ALL_SIGNALS, "feedforward_twist", {"max_wheel_speed_mps": 0.5},
                       {"wheel_rate_weight": 2.0}),
    "ff-limit-rate5": (10, ALL_SIGNALS, "feedforward_twist", {"max_wheel_speed_mps": 0.5},
                       {"wheel_rate_weight": 5.0}),
    "ff-limit-rate10": (10, ALL_SIGNALS, "feedforward_twist", {"max_wheel_speed_mps": 0.5},
                        {"wheel_rate_weight": 10.0}),
    "ff-limit-accel0.5-rate1": (10, ALL_SIGNALS, "feedforward_twist",
                                {"max_wheel_speed_mps": 0.5, "max_wheel_acceleration_mps2": 0.5},
                                {"wheel_rate_weight": 1.0}),
}
TRAINING = {"circle": 8, "figure_eight": 4, "weave": 4, "lane_change": 4, "curve": 10,
            "straight": 2}
VALIDATION = {"circle": 4, "figure_eight": 3, "weave": 3, "lane_change": 3, "curve": 6,
              "straight": 1}


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True, check=False)


def evaluate(kinetune, case, controller):
    out = run([kinetune, "evaluate", "--case", case, "--weights", controller])
    return json.loads(out.stdout) if out.returncode == 0 else {"J": float("inf")}


def design(kinetune, config, folder):
    out = run([kinetune, "design", config, "-o", folder, "--force", "--no-figures",
               "--no-bound", "-q"])
    if out.returncode != 0:
        raise SystemExit(out.stderr)
    return os.path.join(folder, "controller.json")


def kanayama(kinetune, case_file):
    case = json.load(open(case_file))
    case["controller"] = {"type": "kanayama", "gain_bound": 20}
    stem = case_file[:-len(".json")]
    json.dump(case, open(stem + "-kanayama.json", "w"))
    d = {"name": "kanayama", "case": os.path.basename(stem) + "-kanayama.json",
         "solver": {"name": "cfa_abc_then_ceres", "options": {"preset": "kinetune"}},
         "seed": 1, "budget": 3000}
    json.dump(d, open(stem + "-kanayama-design.json", "w"))
    controller = design(kinetune, stem + "-kanayama-design.json", stem + "-kanayama-out")
    return evaluate(kinetune, stem + "-kanayama.json", controller)["J"]


def study(kinetune, work, name):
    hidden, inputs, output, robot, objective = VARIANTS[name]
    folder = os.path.join(work, name)
    os.makedirs(folder, exist_ok=True)
    base = {"extends": "paper-circle", "name": "general", "robot": robot, "objective": objective,
            "controller": {"type": "mlp", "inputs": inputs.split(","), "hidden_size": hidden,
                           "output": output, "wheel_speed_limit_mps": 0.5, "weight_bound": 3}}
    json.dump(base, open(os.path.join(folder, "base.json"), "w"))
    json.dump({"name": name, "suite": {"name": "train", "seed": 11, "counts": TRAINING,
                                       "case": "base.json"},
               "solver": {"name": "cfa_abc_then_ceres",
                          "options": {"preset": "kinetune", "parallel": True}},
               "seed": 1, "budget": 20000}, open(os.path.join(folder, "design.json"), "w"))
    json.dump({"name": "val", "seed": 99, "counts": VALIDATION, "case": "base.json"},
              open(os.path.join(folder, "validation.json"), "w"))
    paths = os.path.join(folder, "validation")
    run([kinetune, "show-suite", os.path.join(folder, "validation.json"), "--paths", paths])
    t0 = time.time()
    controller = design(kinetune, os.path.join(folder, "design.json"), os.path.join(folder, "out"))
    wall = time.time() - t0
    train = json.load(open(controller))["J"]
    circle = evaluate(kinetune, os.path.join(folder, "base.json"), controller)
    rows = []
    for f in sorted(os.listdir(paths)):
        if f.endswith(".json") and "kanayama" not in f:
            case = os.path.join(paths, f)
            rows.append((evaluate(kinetune, case, controller)["J"], kanayama(kinetune, case)))
    return {"variant": name, "train_J": train, "wall_s": wall,
            "validation_median_J": statistics.median(g for g, _ in rows),
            "kanayama_median_J": statistics.median(k for _, k in rows),
            "wins": sum(g < k for g, k in rows), "paths": len(rows),
            "median_ratio": statistics.median(g / k for g, k in rows),
            "circle_rate_rms": circle.get("wheel_rate_rms"),
            "circle_max_wheel": circle.get("max_wheel_speed")}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--kinetune", default="build/kinetune")
    p.add_argument("--work", default="/tmp/kinetune-structure-study")
    p.add_argument("variants", nargs="*", default=list(VARIANTS))
    args = p.parse_args()
    print("| variant | training J | validation median J | Kanayama per path, median J | "
          "wins | median ratio | paper circle: rate RMS (m/s) | max wheel (m/s) | design (s) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in args.variants:
        r = study(os.path.abspath(args.kinetune), args.work, name)
        print(f"| {name} | {r['train_J']:.4g} | {r['validation_median_J']:.4g} | "
              f"{r['kanayama_median_J']:.4g} | {r['wins']}/{r['paths']} | "
              f"{r['median_ratio']:.3f} | {r['circle_rate_rms']:.3g} | "
              f"{r['circle_max_wheel']:.3g} | {r['wall_s']:.0f} |", flush=True)


if __name__ == "__main__":
    main()
