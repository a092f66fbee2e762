"""Held-out paths for judging a design on the robot, from generators the training suites do not
use (the suites draw circles, lemniscates and twist profiles, toolbox/config/src/suite_*.cc):

  spline    a Catmull-Rom spline through random waypoints;
  clothoid  a chain of clothoid arcs (curvature piecewise linear in arc length);
  lissajous a Lissajous curve x = A sin(a s + d), y = B sin(b s) with a coprime ratio a:b;
  wave      curvature a biased sum of two sines in arc length.

Every path is driven forwards at a speed that varies slowly within [0.03, 0.2] m/s, turns at
most 1 rad/s either way (half the paths are mirrored), lasts 60-90 s and is written as a CSV
trajectory (t, x, y, theta every 10 ms). The robot starts uniformly within 0.4 m of the path's
start and 0.5 rad of its heading. The same (generator, seed) gives the same path everywhere.

  python3 validation/robot/paths.py OUT_DIR GENERATOR FIRST_SEED COUNT
writes OUT_DIR/<generator>-<seed>.csv and appends to OUT_DIR/paths.json.
"""
import json
import math
import os
import sys

import numpy as np

DS = 0.001  # arc-length step of the geometry (m)
SAMPLE_S = 0.01  # the CSV's time step (s)
SPEED = (0.03, 0.2)
MAX_TURN_RATE = 1.0
MAX_CURVATURE = 15.0
OFFSET_M = 0.4
OFFSET_RAD = 0.5


def _speed_profile(rng, duration):
    v0 = rng.uniform(0.05, 0.17)
    amplitude = rng.uniform(0.0, min(v0 - SPEED[0], SPEED[1] - v0))
    period = rng.uniform(20, 60)
    phase = rng.uniform(0, 2 * math.pi)
    t = np.arange(0.0, duration + 1e-9, SAMPLE_S)
    return t, v0 + amplitude * np.sin(2 * math.pi * t / period + phase)


def _integrate_curvature(kappa):
    theta = np.concatenate([[0.0], np.cumsum(kappa[:-1] * DS)])
    x = np.concatenate([[0.0], np.cumsum(np.cos(theta[:-1]) * DS)])
    y = np.concatenate([[0.0], np.cumsum(np.sin(theta[:-1]) * DS)])
    return x, y, theta


def _resample_by_arc_length(points):
    seg = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    grid = np.arange(0.0, s[-1], DS)
    x = np.interp(grid, s, points[:, 0])
    y = np.interp(grid, s, points[:, 1])
    theta = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x)))
    return x, y, theta


def clothoid(rng, length):
    knots = [0.0]
    while knots[-1] < length:
        knots.append(knots[-1] + rng.uniform(0.4, 2.0))
    values = [0.0] + [rng.uniform(-4.5, 4.5) * rng.choice([0.3, 1.0]) for _ in knots[1:]]
    s = np.arange(int(length / DS) + 2) * DS
    return _integrate_curvature(np.interp(s, knots, values))


def spline(rng, length):
    points = [np.zeros(2)]
    heading, total = 0.0, 0.0
    while total < length + 2.0:
        step = rng.uniform(0.6, 1.6)
        heading += rng.uniform(-1.4, 1.4)
        points.append(points[-1] + step * np.array([math.cos(heading), math.sin(heading)]))
        total += step
    p = np.array([points[0] - (points[1] - points[0])] + points +
                 [points[-1] + (points[-1] - points[-2])])
    dense = []
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        for u in np.linspace(0, 1, 400, endpoint=False):
            dense.append(0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
                                (3 * p1 - p0 - 3 * p2 + p3) * u ** 3))
    return _resample_by_arc_length(np.array(dense))


def lissajous(rng, length):
    a, b = [(1, 2), (2, 1), (2, 3), (3, 2), (1, 3), (3, 4)][rng.integers(6)]
    scale = rng.uniform(1.0, 3.0)
    amplitude = np.array([scale * rng.uniform(0.7, 1.3), scale * rng.uniform(0.7, 1.3)])
    delta = rng.uniform(0.2, math.pi - 0.2)
    u = np.linspace(0, 2 * math.pi * 4, 400000)
    points = np.stack([amplitude[0] * np.sin(a * u + delta), amplitude[1] * np.sin(b * u)], axis=1)
    x, y, theta = _resample_by_arc_length(points)
    start = int(rng.uniform(0, 0.3) * len(x))
    return x[start:], y[start:], theta[start:]


def wave(rng, length):
    """Curvature a sum of two sines in arc length with a bias: smooth everywhere (the clothoid's
    curvature has corners), meandering or spiralling by turns. Kept untouched until the final
    judgement of a choice made on the other three."""
    bias = rng.uniform(-1.0, 1.0)
    amplitudes = rng.uniform(0.5, 4.0, size=2)
    wavelengths = rng.uniform(0.8, 6.0, size=2)
    phases = rng.uniform(0, 2 * math.pi, size=2)
    s = np.arange(int(length / DS) + 2) * DS
    kappa = bias + sum(a * np.sin(2 * math.pi * s / w + p)
                       for a, w, p in zip(amplitudes, wavelengths, phases))
    return _integrate_curvature(kappa)


GENERATORS = {"spline": spline, "clothoid": clothoid, "lissajous": lissajous, "wave": wave}


def make(generator, seed, folder):
    """One path of `generator` drawn from `seed`; its CSV in `folder`; its record as a dict."""
    rng = np.random.default_rng([sum(map(ord, generator)), seed])
    for _ in range(500):
        duration = rng.uniform(60, 90)
        t, v = _speed_profile(rng, duration)
        s_of_t = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * SAMPLE_S)])
        x, y, theta = GENERATORS[generator](rng, s_of_t[-1] + 0.01)
        if len(x) * DS < s_of_t[-1] + 0.005:
            continue
        grid = np.arange(len(x)) * DS
        kappa = np.interp(s_of_t, grid, np.gradient(theta) / DS)
        if np.max(np.abs(kappa * v)) > MAX_TURN_RATE or np.max(np.abs(kappa)) > MAX_CURVATURE:
            continue
        if rng.random() < 0.5:  # turn the other way
            y, theta = -y, -theta
        X = np.interp(s_of_t, grid, x)
        Y = np.interp(s_of_t, grid, y)
        TH = np.interp(s_of_t, grid, theta)
        rotation = rng.uniform(-math.pi, math.pi)
        c, s = math.cos(rotation), math.sin(rotation)
        X, Y, TH = c * X - s * Y, s * X + c * Y, TH + rotation
        name = "%s-%d" % (generator, seed)
        path = os.path.join(folder, name + ".csv")
        with open(path, "w") as f:
            f.write("t,x,y,theta\n")
            for row in zip(t, X, Y, TH):
                f.write("%.6f,%.9f,%.9f,%.9f\n" % row)
        r = math.sqrt(rng.uniform(0, 1)) * OFFSET_M
        angle = rng.uniform(-math.pi, math.pi)
        start = {"x_m": float(X[0] + r * math.cos(angle)), "y_m": float(Y[0] + r * math.sin(angle)),
                 "theta_rad": float(TH[0] + rng.uniform(-OFFSET_RAD, OFFSET_RAD))}
        return {"name": name, "generator": generator, "seed": seed, "csv": os.path.abspath(path),
                "duration_s": float(t[-1]), "start": start, "speed_mps": [float(v.min()),
                                                                           float(v.max())],
                "max_turn_rate_radps": float(np.max(np.abs(kappa * v)))}
    raise RuntimeError("%s seed %d: no path within the bounds in 500 draws" % (generator, seed))


def main():
    folder, generator, first, count = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    os.makedirs(folder, exist_ok=True)
    index = os.path.join(folder, "paths.json")
    paths = json.load(open(index)) if os.path.exists(index) else []
    known = {p["name"] for p in paths}
    for seed in range(first, first + count):
        p = make(generator, seed, folder)
        if p["name"] not in known:
            paths.append(p)
        print("%-14s %5.1f s  %.3f-%.3f m/s  turn %.2f rad/s" % (
            p["name"], p["duration_s"], p["speed_mps"][0], p["speed_mps"][1],
            p["max_turn_rate_radps"]))
    with open(index, "w") as f:
        json.dump(paths, f, indent=1)


if __name__ == "__main__":
    main()
