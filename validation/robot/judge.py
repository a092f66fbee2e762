"""The robot as the judge of `kinetune design general`: held-out paths from generators the
training suite does not use (paths.py), run on the MuJoCo plant, against Kanayama's law tuned on
each path alone.

  python3 validation/robot/judge.py --out out/robot-judge [--seeds 1 2 3] [--paths 8]
                                    [--first-seed 100] [--design general] [--plant mujoco]

For each seed, `kinetune design DESIGN --seed S`, then `kinetune export` with no other flags
(it must work: what the recipe recommends is what a robot runs), the exported C compiled and its
step timed. For each path: Kanayama's law tuned on it alone (J alone, gains in [0, 20], the
design's wheel limit and control period, on the exact arc: CFA-ABC then Ceres, 3,000
evaluations, seed 1) and each seed's controller, all run on the plant (and, for a controller
under a receding horizon, the network alone beside it). The ratio of a path is the median over
seeds of the design's plant J over the tuned law's. An exported receding horizon is stepped
through every path's closed loop on the plant, timed step by step and checked against the
toolbox's commands. On the paper circle, the wheel-speed rate RMS on the plant of each seed's
controller beside the paper design's. Writes judge.md, judge.csv, ratios.png/.svg and
worst-path.png/.svg (the worst path in the plane and its errors over time) in --out; the
designs, exports and paths stay there.
Kanayama's tuned gains are cached in --out/kanayama.json (delete it to tune again).
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import paths as path_generators  # noqa: E402


def run(cmd, **kw):
    out = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if out.returncode != 0:
        raise RuntimeError("%s: exit %d\n%s" % (" ".join(cmd), out.returncode, out.stderr))
    return out.stdout


class Toolbox:
    def __init__(self, kt, scratch):
        self.kt = kt
        self.scratch = scratch
        os.makedirs(scratch, exist_ok=True)

    def command(self, verb, case, weights, plant, tag):
        """`kinetune VERB --case ... --weights ...` on files written in the scratch folder."""
        case_file = os.path.join(self.scratch, tag + "-case.json")
        weights_file = os.path.join(self.scratch, tag + "-weights.txt")
        with open(case_file, "w") as f:
            json.dump(case, f)
        with open(weights_file, "w") as f:
            f.write(" ".join("%.17g" % w for w in weights))
        cmd = [self.kt, verb, "--case", case_file, "--weights", weights_file]
        return cmd + (["--plant", plant] if plant else [])

    def evaluate(self, case, weights, plant=None, tag="case"):
        return json.loads(run(self.command("evaluate", case, weights, plant, tag)))

    def simulate(self, case, weights, plant=None, tag="case"):
        """`kinetune simulate`'s rows, each a dict of the CSV's text fields."""
        trace_file = os.path.join(self.scratch, tag + "-trace.csv")
        run(self.command("simulate", case, weights, plant, tag) + ["-o", trace_file])
        with open(trace_file) as f:
            return list(csv.DictReader(f))


def judge_case(path, dt, controller, robot, servo=False):
    """The path as a case on the judge's robot: the exact arc, no modelled actuator dynamics
    (on the plant, the plant's servo and torque limit are the real ones). servo: keep the
    robot's modelled servo lag, which a plant drops but a receding horizon predicts with (the
    design's own model of the robot's servos)."""
    horizon = int(math.floor(path["duration_s"] / dt + 1e-9)) - 2
    keys = ["axle_length_m", "wheel_radius_m", "max_wheel_speed_mps"]
    if servo and "servo_time_constant_s" in robot:
        keys.append("servo_time_constant_s")
    return {"extends": "paper-circle", "name": path["name"], "dt_s": dt, "horizon": horizon,
            "integrator": "exact_zoh", "initial_pose": path["start"],
            "trajectory": {"type": "csv", "file": path["csv"]},
            "robot": {k: robot[k] for k in keys},
            "controller": controller,
            "objective": {"wheel_rate_weight": 0.0, "control_effort_weight": 0.0}}


def tune_kanayama(case, budget=3000):
    sys.path.insert(0, os.path.join(ROOT, "build", "python"))
    import kinetune
    problem = kinetune.TrackingProblem(kinetune.load_case(case))
    summary = kinetune.minimize(problem, "cfa_abc_then_ceres",
                                options={"cfa_abc.preset": "kinetune"}, seed=1, budget=budget)
    return list(summary.x), summary.J


def export_and_time(kt, controller_json, folder):
    """`kinetune export` with no other flags, compiled; the worst time of a step over 100,000
    inputs that sweep the error and reference ranges (each the fastest of 7 runs)."""
    run([kt, "export", controller_json, "--language", "c", "--output", folder, "--force"])
    driver = os.path.join(folder, "time_step.c")
    with open(driver, "w") as f:
        f.write(r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "kt_controller.h"
static double now(void) {
  struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec;
}
int main(void) {
  /* Each input is stepped 7 times from the same state and its time is the fastest of those:
     the step's work is the same every time, so a slower run is the machine's (other jobs,
     interrupts), not the step's. The worst over the inputs is the step's worst case. */
  kt_controller_state s, start; kt_controller_reset(&s);
  double worst = 0, raw = 0, total = 0, sink = 0; const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double a = (i % 1000) / 1000.0 - 0.5, b = ((i * 7) % 1000) / 1000.0 - 0.5;
    double vr, vl, fastest = 1e9;
    start = s;
    for (int r = 0; r < 7; ++r) {
      s = start;
      const double t0 = now();
#ifdef KT_PREVIEW_STEPS
      kt_controller_step(&s, 0.8 * a, 0.8 * b, 3.0 * a * b, 0.1 + 0.1 * b, a, 0.1, -a, &vr, &vl);
#else
      kt_controller_step(&s, 0.8 * a, 0.8 * b, 3.0 * a * b, 0.1 + 0.1 * b, a, &vr, &vl);
#endif
      const double dt = now() - t0;
      if (dt < fastest) fastest = dt;
      if (dt > raw) raw = dt;
    }
    total += fastest; if (fastest > worst) worst = fastest; sink += vr + vl;
  }
  printf("%.9g %.9g %.9g %g\n", worst, total / n, raw, sink);
  return 0;
}
""")
    binary = os.path.join(folder, "time_step")
    sources = [os.path.join(folder, "kt_controller.c")]
    for extra in ("kt_horizon.c",):
        if os.path.exists(os.path.join(folder, extra)):
            sources.append(os.path.join(folder, extra))
    run(["cc", "-std=c99", "-O2", "-ffp-contract=off", "-I", folder, "-o", binary, driver] +
        sources + ["-lm"])
    worst, mean, raw, _ = run([binary]).split()
    return float(worst), float(mean), float(raw)


HORIZON_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "kt_horizon.h"
/* The exported receding horizon in the closed loop it ran on the plant: at step k it is given
   the pose the plant measured and the reference samples (rows k+1 .. k+count, as
   tests/export/horizon_driver.c), and its command is compared with the toolbox's. Each step is
   run 7 times from the same state; its time is the fastest (a slower run is the machine's). */
static double now(void) {
  struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec;
}
static double rows[4000][10];
static kt_reference_sample sample(int row, int n) {
  kt_reference_sample s;
  memset(&s, 0, sizeof s);
  s.x = rows[row][3]; s.y = rows[row][4]; s.theta = rows[row][5];
  s.v = rows[row][6]; s.w = rows[row][7];
#ifdef KT_PREVIEW_STEPS
  {
    const int ahead = row + KT_PREVIEW_STEPS < n ? row + KT_PREVIEW_STEPS : n - 1;
    s.v_ahead = rows[ahead][6]; s.w_ahead = rows[ahead][7];
  }
#else
  (void)n;
#endif
  return s;
}
static kt_horizon_state state, start;
int main(int argc, char **argv) {
  FILE *f = fopen(argv[1], "r");
  int n = 0, k, j, r;
  double worst = 0, deviation = 0, total = 0;
  kt_reference_sample next[KT_HORIZON_STEPS];
  if (f == NULL) return 2;
  while (n < 4000 && fscanf(f, "%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &rows[n][0],
                            &rows[n][1], &rows[n][2], &rows[n][3], &rows[n][4], &rows[n][5],
                            &rows[n][6], &rows[n][7], &rows[n][8], &rows[n][9]) == 10) ++n;
  if (!feof(f)) {
    /* More steps than it holds, or a row it cannot read: no timing of part of a loop. */
    fprintf(stderr, "%s: more than 4000 steps, or a malformed row %d\n", argv[1], n + 1);
    fclose(f);
    return 2;
  }
  fclose(f);
  kt_horizon_reset(&state);
  for (k = 0; k < n; ++k) {
    const kt_reference_sample here = sample(k, n);
    const int count = n - 1 - k < KT_HORIZON_STEPS ? n - 1 - k : KT_HORIZON_STEPS;
    double vr = 0, vl = 0, fastest = 1e9;
    kt_horizon_result result;
    for (j = 0; j < count; ++j) next[j] = sample(k + 1 + j, n);
    start = state;
    for (r = 0; r < 7; ++r) {
      double t0, dt;
      state = start;
      t0 = now();
      kt_horizon_step(&state, rows[k][0], rows[k][1], rows[k][2], &here, next, count,
                      KT_HORIZON_MAX_ITERATIONS, &vr, &vl, &result);
      dt = now() - t0;
      if (dt < fastest) fastest = dt;
    }
    total += fastest;
    if (fastest > worst) worst = fastest;
    if (fabs(vr - rows[k][8]) > deviation) deviation = fabs(vr - rows[k][8]);
    if (fabs(vl - rows[k][9]) > deviation) deviation = fabs(vl - rows[k][9]);
  }
  printf("%.9g %.9g %.9g %d\n", worst, total / n, deviation, n);
  return 0;
}
"""


def time_horizon(tb, folder, cases, weights):
    """The exported horizon (`folder` holds the export) stepped through each case's closed loop
    on the plant: the worst and mean step time and the largest deviation of its commands from
    the toolbox's. None when the export has no horizon."""
    if not os.path.exists(os.path.join(folder, "kt_horizon.h")):
        return None
    driver = os.path.join(folder, "time_horizon.c")
    with open(driver, "w") as f:
        f.write(HORIZON_DRIVER)
    binary = os.path.join(folder, "time_horizon")
    run(["cc", "-std=c99", "-O2", "-ffp-contract=off", "-I", folder, "-o", binary, driver,
         os.path.join(folder, "kt_controller.c"), os.path.join(folder, "kt_horizon.c"), "-lm"])
    worst, total, steps, deviation = 0.0, 0.0, 0, 0.0
    for case in cases:
        trace = tb.simulate(case, weights, plant="mujoco")
        feed = os.path.join(folder, "loop.txt")
        with open(feed, "w") as f:
            for row in trace[:-1]:  # the last row is the final pose, with no command
                f.write(" ".join(row[c] for c in ("x_m", "y_m", "theta_rad", "xr_m", "yr_m",
                                                  "thetar_rad", "vref_mps", "wref_radps",
                                                  "vr_cmd_mps", "vl_cmd_mps")) + "\n")
        w, mean, dev, n = run([binary, feed]).split()
        worst = max(worst, float(w))
        total += float(mean) * int(n)
        steps += int(n)
        deviation = max(deviation, float(dev))
    return worst, total / steps, deviation, steps


def other_controllers(args, out, dt):
    """The controllers generalisation.md compares beside the design: Kanayama's law tuned once
    on the design's training suite (at the design's rate), the 2 Hz recipe `general-2hz` under
    its receding horizon (seed 1), and the paper's network (`paper-circle-cfa-abc`, seed 1), each
    at its own control period."""
    others = {}
    design = json.loads(run([args.kt, "show-design", args.design]))
    suite = design["suite"]
    suite["case"]["controller"] = {"type": "kanayama", "gain_bound": 20}
    suite["case"]["objective"] = {"wheel_rate_weight": 0.0, "control_effort_weight": 0.0}
    suite.pop("case_weights", None)
    kanayama = {"name": "kanayama-suite", "suite": suite, "seed": 1, "budget": 3000,
                "solver": {"name": "cfa_abc_then_ceres", "options": {"preset": "kinetune"}}}
    for name, config, extra in (
            ("kanayama_suite", kanayama, []),
            ("general_2hz", "general-2hz", ["--seed", "1"]),
            ("paper_network", "paper-circle-cfa-abc", [])):
        folder = os.path.join(out, "others", name)
        record = os.path.join(folder, "controller.json")
        if not os.path.exists(record):
            if isinstance(config, dict):
                config_file = os.path.join(out, "others", name + ".json")
                os.makedirs(os.path.dirname(config_file), exist_ok=True)
                with open(config_file, "w") as f:
                    json.dump(config, f, indent=1)
                config = config_file
            run([args.kt, "design", config, "--output", folder, "--force", "--quiet",
                 "--no-figures", "--no-bound"] + extra)
        d = json.load(open(record))
        c = d.get("case") or d["cases"][0]["config"]
        others[name] = {"dt": c["dt_s"], "controller": c["controller"], "weights": d["weights"]}
        print("other controller %s: dt %g s" % (name, c["dt_s"]), flush=True)
    return others


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--paths", type=int, default=8, help="paths per generator")
    ap.add_argument("--first-seed", type=int, default=100)
    ap.add_argument("--generators", nargs="+", default=["spline", "clothoid", "lissajous"])
    ap.add_argument("--design", default="general")
    ap.add_argument("--design-args", nargs="*", default=[],
                    help="more arguments for `kinetune design` (e.g. --rate 20)")
    ap.add_argument("--plant", default="mujoco")
    ap.add_argument("--kt", default=os.path.join(ROOT, "build", "kinetune"))
    ap.add_argument("--reuse", action="store_true", help="keep designs already in --out")
    ap.add_argument("--no-others", action="store_true",
                    help="skip the other controllers (Kanayama tuned on the suite, the 2 Hz "
                         "recipe with its receding horizon, the paper's network)")
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    tb = Toolbox(args.kt, os.path.join(out, "scratch"))

    # The paths.
    path_dir = os.path.join(out, "paths")
    os.makedirs(path_dir, exist_ok=True)
    paths = [path_generators.make(g, args.first_seed + i, path_dir)
             for g in args.generators for i in range(args.paths)]

    # The designs and their exports.
    designs = {}
    for seed in args.seeds:
        folder = os.path.join(out, "designs", "seed-%d" % seed)
        record = os.path.join(folder, "controller.json")
        if not (args.reuse and os.path.exists(record)):
            start = time.time()
            run([args.kt, "design", args.design, "--seed", str(seed), "--output", folder,
                 "--force", "--quiet", "--no-figures"] + args.design_args)
            print("design seed %d: %.0f s" % (seed, time.time() - start), flush=True)
        with open(record) as f:
            designs[seed] = json.load(f)
        designs[seed]["_export"] = export_and_time(args.kt, record,
                                                   os.path.join(out, "export", "seed-%d" % seed))
    first = designs[args.seeds[0]]
    case0 = (first.get("case") or first["cases"][0]["config"])
    dt = case0["dt_s"]
    robot = case0["robot"]
    kanayama_controller = {"type": "kanayama", "gain_bound": 20}

    others = {} if args.no_others else other_controllers(args, out, dt)

    # Kanayama tuned on each path alone, then everything on the plant.
    cache_file = os.path.join(out, "kanayama.json")
    cache = json.load(open(cache_file)) if os.path.exists(cache_file) else {}
    rows = []
    for p in paths:
        key = "%s@%g" % (p["name"], dt)
        kcase = judge_case(p, dt, kanayama_controller, robot)
        if key not in cache:
            gains, model_j = tune_kanayama(kcase)
            cache[key] = {"gains": gains, "J_exact_arc": model_j}
            with open(cache_file, "w") as f:
                json.dump(cache, f, indent=1)
        k = cache[key]
        k_plant = tb.evaluate(kcase, k["gains"], plant=args.plant, tag="k")["J"]
        row = {"path": p["name"], "generator": p["generator"], "kanayama_gains": k["gains"],
               "kanayama_J_exact_arc": k["J_exact_arc"], "kanayama_J_plant": k_plant}
        for seed, d in designs.items():
            c = d.get("case") or d["cases"][0]["config"]
            case = judge_case(p, dt, c["controller"], robot, servo=True)
            # On its design model: the exact arc with the design's robot, servo lag included.
            model_case = dict(case, robot=c["robot"])
            arc = tb.evaluate(model_case, d["weights"], tag="d")["J"]
            plant = tb.evaluate(case, d["weights"], plant=args.plant, tag="d")["J"]
            row["seed%d_J_model" % seed] = arc
            row["seed%d_J_plant" % seed] = plant
            if "receding_horizon" in c["controller"]:
                # The network alone, without the horizon it runs under.
                alone = dict(case, controller={k: v for k, v in c["controller"].items()
                                               if k != "receding_horizon"})
                row["seed%d_alone_J_plant" % seed] = tb.evaluate(
                    alone, d["weights"], plant=args.plant, tag="d")["J"]
        for name, o in others.items():
            ocase = judge_case(p, o["dt"], o["controller"], robot)
            row[name + "_J_model"] = tb.evaluate(ocase, o["weights"], tag="o")["J"]
            row[name + "_J_plant"] = tb.evaluate(ocase, o["weights"], plant=args.plant,
                                                 tag="o")["J"]
        ratios = [row["seed%d_J_plant" % s] / k_plant if row["seed%d_J_plant" % s] is not None
                  else math.inf for s in designs]
        row["ratio"] = statistics.median(ratios)
        rows.append(row)
        print("%-14s Kanayama %.5f  design %s  ratio %.3f" % (
            p["name"], k_plant, " ".join("%.5f" % row["seed%d_J_plant" % s] for s in designs),
            row["ratio"]), flush=True)

    # The exported horizon, stepped through each path's closed loop on the plant.
    for seed, d in designs.items():
        c = d.get("case") or d["cases"][0]["config"]
        d["_horizon"] = time_horizon(
            tb, os.path.join(out, "export", "seed-%d" % seed),
            [judge_case(p, dt, c["controller"], robot, servo=True) for p in paths], d["weights"])

    # The paper circle: wheel-speed rate RMS on the plant.
    paper_dir = os.path.join(out, "paper-circle")
    if not os.path.exists(os.path.join(paper_dir, "controller.json")):
        run([args.kt, "design", "paper-circle-cfa-abc", "--output", paper_dir, "--force",
             "--quiet", "--no-figures", "--no-bound"])
    paper = json.load(open(os.path.join(paper_dir, "controller.json")))
    paper_rms = tb.evaluate(paper["case"], paper["weights"], plant=args.plant,
                            tag="paper")["wheel_rate_rms"]
    circle = {"extends": "paper-circle", "dt_s": dt, "horizon": int(round(126 * 0.5 / dt)),
              "integrator": "exact_zoh",
              "robot": {k: robot[k] for k in ("axle_length_m", "wheel_radius_m",
                                                "max_wheel_speed_mps", "servo_time_constant_s")
                        if k in robot}}
    circle_rms = {}
    for seed, d in designs.items():
        c = dict(circle, controller=(d.get("case") or d["cases"][0]["config"])["controller"])
        m = tb.evaluate(c, d["weights"], plant=args.plant, tag="circle")
        circle_rms[seed] = (m["wheel_rate_rms"], m["J"])

    write_report(out, args, paths, rows, designs, paper_rms, circle_rms, dt)
    worst = max(range(len(rows)), key=lambda i: rows[i]["ratio"])
    plot_worst_path(tb, out, paths[worst], dt, robot, rows[worst]["kanayama_gains"],
                    designs[args.seeds[0]], args.plant)


def write_report(out, args, paths, rows, designs, paper_rms, circle_rms, dt):
    ratios = [r["ratio"] for r in rows]
    median = statistics.median(ratios)
    worst = max(ratios)
    with open(os.path.join(out, "judge.csv"), "w") as f:
        keys = [k for k in rows[0] if k != "kanayama_gains"]
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(str(r[k]) for k in keys) + "\n")
    lines = ["# `kinetune design %s` judged on the plant" % args.design, "",
             "Command: `python3 validation/robot/judge.py %s`" % " ".join(sys.argv[1:]), "",
             "Plant `%s`; %d held-out paths (%s, seeds %d-%d each); control period %g s; "
             "seeds %s." % (args.plant, len(paths), ", ".join(args.generators), args.first_seed,
                            args.first_seed + args.paths - 1, dt,
                            ", ".join(map(str, designs))), "",
             "**Median ratio over paths %.3f; worst path %.3f** (the design's plant J over that of "
             "Kanayama's law tuned on the path alone; per path the median over seeds)." % (
                 median, worst), "",
             "| path | Kanayama gains | Kanayama J (arc) | Kanayama J (plant) | " +
             " | ".join("seed %d J (model / plant)" % s for s in designs) + " | ratio |",
             "|---|---|---:|---:|" + "---:|" * len(designs) + "---:|"]
    for r in rows:
        lines.append("| %s | %s | %.5f | %.5f | %s | %.3f |" % (
            r["path"], ", ".join("%.2f" % g for g in r["kanayama_gains"]),
            r["kanayama_J_exact_arc"], r["kanayama_J_plant"],
            " | ".join("%.5f / %.5f" % (r["seed%d_J_model" % s], r["seed%d_J_plant" % s])
                       for s in designs), r["ratio"]))
    other_names = sorted({k[:-len("_J_plant")] for r in rows for k in r
                          if k.endswith("_J_plant") and not k.startswith("seed")
                          and not k.startswith("kanayama_J")})
    if other_names:
        lines += ["", "## The other controllers on the same paths and plant", "",
                  "J on the exact arc at its own control period / on the plant; ratio: the "
                  "plant J over Kanayama tuned per path.", "",
                  "| path | " + " | ".join(other_names) + " |",
                  "|---|" + "---:|" * len(other_names)]
        for r in rows:
            cells = []
            for n in other_names:
                model, plant = r[n + "_J_model"], r[n + "_J_plant"]
                cells.append("%s / %s (%s)" % (
                    "diverged" if model is None else "%.5f" % model,
                    "diverged" if plant is None else "%.5f" % plant,
                    "-" if plant is None else "%.2f" % (plant / r["kanayama_J_plant"])))
            lines.append("| %s | %s |" % (r["path"], " | ".join(cells)))
        lines.append("")
        for n in other_names:
            rs = [(r[n + "_J_plant"] / r["kanayama_J_plant"]) if r[n + "_J_plant"] is not None
                  else math.inf for r in rows]
            lines.append("- %s: median ratio %.3f, worst %.3f, above 1.0 on %d of %d paths" % (
                n, statistics.median(rs), max(rs), sum(x > 1.0 for x in rs), len(rs)))
    for g in args.generators:
        sub = [r["ratio"] for r in rows if r["generator"] == g]
        lines.append("")
        lines.append("- %s: median %.3f, worst %.3f over %d paths" % (
            g, statistics.median(sub), max(sub), len(sub)))
    lines += ["", "## The paper circle on the plant", "",
              "| controller | wheel-speed rate RMS, step to step (m/s) | per second (m/s^2) | J |",
              "|---|---:|---:|---:|",
              "| the paper design (`paper-circle-cfa-abc`, dt 0.5 s) | %.4f | %.4f | - |" % (
                  paper_rms, paper_rms / 0.5)]
    for s, (rms, j) in circle_rms.items():
        lines.append("| seed %d (dt %g s) | %.4f | %.4f | %.5f |" % (s, dt, rms, rms / dt, j))
    lines += ["", "## The exported step", "",
              "`kinetune export controller.json --language c` with no other flags, compiled with "
              "`cc -std=c99 -O2`; 100,000 inputs, each stepped 7 times: the worst over the inputs "
              "of each input's fastest run, the mean of those, and the slowest single run (which "
              "includes the machine's interruptions).", "",
              "| seed | worst (us) | mean (us) | slowest single run (us) |", "|---|---:|---:|---:|"]
    for s, d in designs.items():
        worst_s, mean_s, raw_s = d["_export"]
        lines.append("| %d | %.2f | %.3f | %.1f |" % (s, 1e6 * worst_s, 1e6 * mean_s,
                                                     1e6 * raw_s))
    timed = {s: d["_horizon"] for s, d in designs.items() if d.get("_horizon")}
    if timed:
        lines += ["", "The exported controller under its receding horizon (`kt_horizon_step`), "
                  "stepped through each path's closed loop on the plant, given the pose the "
                  "plant measured; each step run 7 times from the same state, its time the "
                  "fastest. Deviation: the largest difference of its wheel commands from the "
                  "toolbox's on the plant.", "",
                  "| seed | steps | worst (us) | mean (us) | deviation (m/s) |",
                  "|---|---:|---:|---:|---:|"]
        for s, (worst_s, mean_s, deviation, steps) in timed.items():
            lines.append("| %d | %d | %.1f | %.1f | %.3g |" % (s, steps, 1e6 * worst_s,
                                                           1e6 * mean_s, deviation))
        alone = [k for k in rows[0] if k.endswith("_alone_J_plant")]
        if alone:
            rs = [statistics.median(r[k] for k in alone) / r["kanayama_J_plant"] for r in rows]
            lines += ["", "The network alone, without its horizon (median over seeds): median "
                      "ratio %.3f, worst %.3f, above 1.0 on %d of %d paths." % (
                          statistics.median(rs), max(rs), sum(x > 1.0 for x in rs), len(rs))]
    with open(os.path.join(out, "judge.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out, "ratios.dat"), "w") as f:
        for i, r in enumerate(rows):
            f.write("%d %s %.6g\n" % (i, r["path"], r["ratio"]))
    for term, ext in (("pngcairo size 1000,500", "png"), ("svg size 1000,500", "svg")):
        subprocess.run(["gnuplot", "-e", "; ".join([
            "set terminal %s" % term, "set output '%s/ratios.%s'" % (out, ext),
            "set title 'design J on the plant / Kanayama tuned per path (median over seeds)'",
            "set ylabel 'ratio'", "set xtics rotate by -60 font ',8'", "set grid ytics",
            "set yrange [0:1.2<*]", "set style fill solid 0.6", "set boxwidth 0.7",
            "set key outside top center horizontal",
            "plot '%s/ratios.dat' using 1:3:xtic(2) with boxes title 'ratio', "
            "1.0 with lines lw 2 title '1.0', 0.85 with lines dt 2 lw 2 title '0.85'" % out])],
            check=True)
    print("median ratio %.3f, worst %.3f; wrote %s/judge.md" % (median, worst, out))


def plot_worst_path(tb, out, path, dt, robot, kanayama_gains, design, plant):
    """The worst path on the plant: the reference, Kanayama's law tuned on it and the design
    (its first seed) in the plane, and their position errors over time (worst-path.png/.svg)."""
    c = design.get("case") or design["cases"][0]["config"]
    runs = {"kanayama": (judge_case(path, dt, {"type": "kanayama", "gain_bound": 20}, robot),
                         kanayama_gains),
            "design": (judge_case(path, dt, c["controller"], robot, servo=True),
                       design["weights"])}
    for name, (case, weights) in runs.items():
        rows = tb.simulate(case, weights, plant=plant, tag="worst-" + name)
        with open(os.path.join(out, "worst-%s.dat" % name), "w") as f:
            for r in rows:
                if r["xr_m"] == "":
                    continue
                err = math.hypot(float(r["ex_m"]), float(r["ey_m"]))
                f.write("%s %s %s %s %s %.9g\n" % (r["t_s"], r["x_m"], r["y_m"], r["xr_m"],
                                                   r["yr_m"], err))
    for term, ext in (("pngcairo size 1200,500", "png"), ("svg size 1200,500", "svg")):
        subprocess.run(["gnuplot", "-e", "; ".join([
            "set terminal %s" % term, "set output '%s/worst-path.%s'" % (out, ext),
            "set multiplot layout 1,2 title 'the worst path, %s, on the plant'" % path["name"],
            "set size ratio -1", "set xlabel 'x (m)'", "set ylabel 'y (m)'", "set grid",
            "set key bottom right",
            "plot '%s/worst-kanayama.dat' using 4:5 with lines lw 3 lc rgb '#999999' "
            "title 'reference', '' using 2:3 with lines lw 1.5 title 'Kanayama tuned on it', "
            "'%s/worst-design.dat' using 2:3 with lines lw 1.5 title 'design (seed 1)'" % (
                out, out),
            "set size noratio", "set xlabel 't (s)'", "set ylabel 'position error (m)'",
            "set logscale y", "set key top right",
            "plot '%s/worst-kanayama.dat' using 1:6 with lines title 'Kanayama tuned on it', "
            "'%s/worst-design.dat' using 1:6 with lines title 'design (seed 1)'" % (out, out),
            "unset multiplot"])], check=True)


if __name__ == "__main__":
    main()
