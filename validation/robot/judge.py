"""The robot as the judge of `kinetune design general`: held-out paths from generators the
training suite does not use (paths.py), run on the MuJoCo plant, against Kanayama's law tuned on
each path alone.

  python3 validation/robot/judge.py --out out/robot-judge [--seeds 1 2 3] [--paths 8]
                                    [--first-seed 100] [--design general] [--plant mujoco]

For each seed, `kinetune design DESIGN --seed S`, then `kinetune export` with no other flags
(it must work: what the recipe recommends is what a robot runs), the exported C compiled and its
step timed. For each path: Kanayama's law tuned on it alone (J alone, gains in [0, 20], the
design's wheel limit and control period, on the exact arc: CFA-ABC then Ceres, 3,000
evaluations, seed 1) and each seed's controller, all run on the plant. The ratio of a path is
the median over seeds of the design's plant J over the tuned law's. On the paper circle, the
wheel-speed rate RMS on the plant of each seed's controller beside the paper design's. Writes
judge.md, judge.csv and ratios.png/.svg in --out; the designs, exports and paths stay there.
Kanayama's tuned gains are cached in --out/kanayama.json (delete it to tune again).
"""
import argparse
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

    def evaluate(self, case, weights, plant=None, tag="case"):
        case_file = os.path.join(self.scratch, tag + "-case.json")
        weights_file = os.path.join(self.scratch, tag + "-weights.txt")
        with open(case_file, "w") as f:
            json.dump(case, f)
        with open(weights_file, "w") as f:
            f.write(" ".join("%.17g" % w for w in weights))
        cmd = [self.kt, "evaluate", "--case", case_file, "--weights", weights_file]
        if plant:
            cmd += ["--plant", plant]
        return json.loads(run(cmd))


def judge_case(path, dt, controller, robot):
    """The path as a case on the judge's robot: the exact arc, no modelled actuator dynamics
    (on the plant, the plant's servo and torque limit are the real ones)."""
    horizon = int(math.floor(path["duration_s"] / dt + 1e-9)) - 2
    return {"extends": "paper-circle", "name": path["name"], "dt_s": dt, "horizon": horizon,
            "integrator": "exact_zoh", "initial_pose": path["start"],
            "trajectory": {"type": "csv", "file": path["csv"]},
            "robot": {"axle_length_m": robot["axle_length_m"],
                      "wheel_radius_m": robot["wheel_radius_m"],
                      "max_wheel_speed_mps": robot["max_wheel_speed_mps"]},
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
            case = judge_case(p, dt, c["controller"], robot)
            # On its design model: the exact arc with the design's robot, servo lag included.
            model_case = dict(case, robot=c["robot"])
            arc = tb.evaluate(model_case, d["weights"], tag="d")["J"]
            plant = tb.evaluate(case, d["weights"], plant=args.plant, tag="d")["J"]
            row["seed%d_J_model" % seed] = arc
            row["seed%d_J_plant" % seed] = plant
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
                                                "max_wheel_speed_mps")}}
    circle_rms = {}
    for seed, d in designs.items():
        c = dict(circle, controller=(d.get("case") or d["cases"][0]["config"])["controller"])
        m = tb.evaluate(c, d["weights"], plant=args.plant, tag="circle")
        circle_rms[seed] = (m["wheel_rate_rms"], m["J"])

    write_report(out, args, paths, rows, designs, paper_rms, circle_rms, dt)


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
            "set yrange [0:*]", "set style fill solid 0.6", "set boxwidth 0.7",
            "set key outside top center horizontal",
            "plot '%s/ratios.dat' using 1:3:xtic(2) with boxes title 'ratio', "
            "1.0 with lines lw 2 title '1.0', 0.85 with lines dt 2 lw 2 title '0.85'" % out])],
            check=True)
    print("median ratio %.3f, worst %.3f; wrote %s/judge.md" % (median, worst, out))


if __name__ == "__main__":
    main()
