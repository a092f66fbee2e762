"""kinetune.minimize: every registered solver from Python, on a TrackingProblem (the same runs
as the CLI's designs) and on objectives written in Python."""
import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import kinetune

BUDGET = 300


class Rosenbrock:
    """f(x) = sum 100 (x[i+1] - x[i]^2)^2 + (1 - x[i])^2, minimum 0 at (1, ..., 1), with its
    residuals r = (10 (x[i+1] - x[i]^2), 1 - x[i]) for least squares; no derivatives."""

    name = "rosenbrock"

    def __init__(self, n=2):
        self.dimension = n
        self.bounds = (np.full(n, -2.0), np.full(n, 2.0))
        self.calls = 0

    def residuals(self, x):
        return np.concatenate([10.0 * (x[1:] - x[:-1] ** 2), 1.0 - x[:-1]])

    def evaluate(self, x):
        self.calls += 1
        r = self.residuals(x)
        return float(r @ r)


class RosenbrockWithGradient(Rosenbrock):
    def evaluate_with_gradient(self, x):
        g = np.zeros_like(x)
        g[:-1] = -400.0 * x[:-1] * (x[1:] - x[:-1] ** 2) - 2.0 * (1.0 - x[:-1])
        g[1:] += 200.0 * (x[1:] - x[:-1] ** 2)
        return self.evaluate(x), g


class RosenbrockWithJacobian(Rosenbrock):
    def residuals_jacobian(self, x):
        n = self.dimension
        jac = np.zeros((2 * (n - 1), n))
        for i in range(n - 1):
            jac[i, i], jac[i, i + 1] = -20.0 * x[i], 10.0
            jac[n - 1 + i, i] = -1.0
        return jac


class EvaluateOnly:
    """Only the three things a problem must have: Rosenbrock without any derivative."""

    def __init__(self, n=2):
        self.inner = Rosenbrock(n)
        self.dimension = n
        self.bounds = self.inner.bounds

    def evaluate(self, x):
        return self.inner.evaluate(x)


@pytest.fixture(scope="module")
def circle():
    return kinetune.TrackingProblem("paper-circle")


def test_every_native_and_pagmo_solver_is_listed():
    names = kinetune.solvers()
    for expected in ["firefly", "cfa", "abc", "cfa_abc", "ceres", "ipopt", "pagmo_pso",
                     "pagmo_cmaes"]:
        assert expected in names


@pytest.mark.parametrize("solver", kinetune.solvers())
def test_every_solver_minimizes_the_tracking_problem(circle, solver):
    summary = kinetune.minimize(circle, solver, seed=2, budget=BUDGET)
    assert summary.ok, summary.message
    assert summary.solver == solver
    assert summary.max_evaluations == BUDGET
    assert 0 < summary.evaluations
    lower, upper = circle.bounds
    assert summary.x.shape == (circle.dimension,)
    assert np.all((lower <= summary.x) & (summary.x <= upper))
    # The reported J is the objective of the reported point, and the best ever seen.
    assert summary.J == circle.evaluate(summary.x)
    best = summary.history["best_f"]
    assert best[-1] == summary.J
    assert np.all(np.diff(best) <= 0)
    assert summary.J <= summary.initial_J
    assert isinstance(summary.termination, str) and summary.termination


def test_minimize_is_the_clis_design_bit_for_bit(cli, circle, tmp_path):
    cli.run("design", "paper-circle-cfa-abc", "--seed", 3, "--budget", 600, "--no-figures",
            "--no-bound", "--quiet", "-o", tmp_path / "d")
    record = json.loads((tmp_path / "d" / "controller.json").read_text())
    # Every option the run used; JSON writes the infinite ones (target_f) as null, so those
    # are left to their defaults.
    options = {k: v for k, v in record["solver"]["options"].items()
               if k not in ("seed", "max_evaluations") and v is not None}
    summary = kinetune.minimize(circle, record["solver"]["name"], options=options, seed=3,
                                budget=600)
    assert summary.J.hex() == float(record["J"]).hex()
    assert np.array_equal(summary.x, np.array(record["weights"], dtype=float))
    assert summary.evaluations == record["evaluations"]


def test_same_seed_same_run_other_seed_other_run(circle):
    a = kinetune.minimize(circle, "abc", seed=5, budget=BUDGET)
    b = kinetune.minimize(circle, "abc", seed=5, budget=BUDGET)
    c = kinetune.minimize(circle, "abc", seed=6, budget=BUDGET)
    assert np.array_equal(a.history["best_f"], b.history["best_f"])
    assert np.array_equal(a.x, b.x)
    assert not np.array_equal(a.x, c.x)
    assert a.seed == 5 and c.seed == 6


def test_a_start_point_is_used(circle):
    x0 = np.zeros(circle.dimension)
    summary = kinetune.minimize(circle, "ceres", options={"max_iterations": 2}, x0=x0)
    assert summary.initial_J == circle.evaluate(x0)


def test_bad_solver_input_raises_value_error_with_the_registrys_message(circle):
    with pytest.raises(ValueError, match="cfa_abc") as unknown:
        kinetune.minimize(circle, "simplex")
    assert "simplex" in str(unknown.value)
    with pytest.raises(ValueError, match="gamma"):
        kinetune.minimize(circle, "firefly", options={"gamma": -1.0})
    with pytest.raises(ValueError, match="budget="):
        kinetune.minimize(circle, "abc", options={"max_evaluations": 10})
    with pytest.raises(ValueError, match="x0"):
        kinetune.minimize(circle, "abc", x0=np.zeros(3))
    with pytest.raises(TypeError, match="option value"):
        kinetune.minimize(circle, "abc", options={"gamma": [1]})


def test_solver_options_are_documented():
    docs = {d["name"]: d for d in kinetune.solver_options("firefly")}
    assert "gamma" in docs and docs["gamma"]["doc"]
    assert "paper" in kinetune.solver_presets()
    with pytest.raises(ValueError):
        kinetune.solver_options("simplex")


def test_cfa_abc_minimizes_a_python_rosenbrock():
    problem = Rosenbrock(2)
    summary = kinetune.minimize(problem, "cfa_abc", options={"preset": "kinetune"}, seed=1,
                                budget=20000)
    assert summary.ok and summary.problem == "rosenbrock"
    assert summary.evaluations <= 20000
    assert problem.calls == summary.evaluations  # every evaluation is a Python call, counted
    assert summary.J < 1e-4, summary.J
    assert np.allclose(summary.x, 1.0, atol=2e-2)


@pytest.mark.parametrize("make", [Rosenbrock, RosenbrockWithJacobian],
                         ids=["numerical-jacobian", "user-jacobian"])
def test_ceres_minimizes_a_python_rosenbrock(make):
    problem = make(4)
    summary = kinetune.minimize(problem, "ceres", x0=np.full(4, -1.2))
    assert summary.ok, summary.message
    assert summary.J < 1e-12, summary.J
    assert np.allclose(summary.x, 1.0, atol=1e-6)


@pytest.mark.parametrize("make", [RosenbrockWithGradient, Rosenbrock],
                         ids=["user-gradient", "numerical-gradient"])
def test_ipopt_minimizes_a_python_rosenbrock(make):
    problem = make(4)
    summary = kinetune.minimize(problem, "ipopt", x0=np.full(4, -1.2))
    assert summary.ok, summary.message
    assert summary.J < 1e-8, summary.J
    assert np.allclose(summary.x, 1.0, atol=1e-3)


def test_ceres_without_residuals_says_what_is_missing():
    with pytest.raises(ValueError, match="ceres needs residuals"):
        kinetune.minimize(EvaluateOnly(), "ceres", x0=np.zeros(2))


def test_parallel_evaluation_of_a_python_problem_gives_the_serial_run():
    serial = kinetune.minimize(Rosenbrock(3), "firefly", seed=4, budget=2000)
    threaded = kinetune.minimize(Rosenbrock(3), "firefly", options={"parallel": True,
                                                                    "threads": 3},
                                 seed=4, budget=2000)
    assert serial.threads == 1 and threaded.threads == 3
    assert np.array_equal(serial.history["best_f"], threaded.history["best_f"])
    assert np.array_equal(serial.x, threaded.x)


def test_an_exception_in_a_python_objective_is_raised_again():
    class Failing(EvaluateOnly):
        def evaluate(self, x):
            if x[0] > 0.5:
                raise ZeroDivisionError("boom at x[0] = %g" % x[0])
            return super().evaluate(x)

    with pytest.raises(ZeroDivisionError, match="boom"):
        kinetune.minimize(Failing(), "abc", seed=1, budget=1000)


def test_problem_protocol_errors_name_what_is_wrong():
    class NoBounds:
        dimension = 2

        def evaluate(self, x):
            return 0.0

    with pytest.raises(TypeError, match="no `bounds`"):
        kinetune.minimize(NoBounds(), "abc")

    class BadBounds(NoBounds):
        bounds = (np.zeros(3), np.ones(3))

    with pytest.raises(ValueError, match="2 numbers"):
        kinetune.minimize(BadBounds(), "abc")

    class StringObjective(BadBounds):
        bounds = (np.zeros(2), np.ones(2))

        def evaluate(self, x):
            return "small"

    with pytest.raises(TypeError, match="expected a float"):
        kinetune.minimize(StringObjective(), "abc", budget=10)


def test_methods_for_dimension_and_bounds_are_accepted():
    class Sphere:
        def dimension(self):
            return 3

        def bounds(self):
            return [-1.0] * 3, [1.0] * 3

        def evaluate(self, x):
            return float(np.sum(x * x))

    summary = kinetune.minimize(Sphere(), "pagmo_pso", seed=1, budget=500)
    assert summary.ok and summary.dimension == 3 and summary.problem == "Sphere"
    assert summary.J < 0.1


def test_summary_reports():
    summary = kinetune.minimize(Rosenbrock(2), "cfa_abc", seed=1, budget=300)
    assert "cfa_abc" in summary.brief_report()
    assert "cfa_abc" in summary.full_report() and "History" in summary.full_report()
    assert summary.population.shape[1] == 2
    assert summary.population_J[0] == summary.population_J.min()
    assert [stage.solver for stage in summary.stages] == ["cfa"]  # the budget ends in CFA
    assert set(summary.history) == {"iteration", "evaluations", "best_f", "elapsed_s"}


def test_ctrl_c_stops_a_run_and_raises_keyboard_interrupt(circle):
    # SIGINT arrives while C++ runs without the GIL: the run stops at the end of its iteration.
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        kinetune.minimize(circle, "abc", seed=1, budget=10_000_000)  # minutes, uninterrupted
    timer.join()
    assert time.perf_counter() - start < 30
