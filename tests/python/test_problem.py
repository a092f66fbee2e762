"""kinetune.TrackingProblem: J, gradient, residuals and batches equal the C++ toolbox's (the
CLI's, to the last bit), NumPy in and out, and the GIL released while C++ runs."""
import json
import threading
import time

import numpy as np
import pytest

import kinetune
from conftest import PAPER_CASES, WEIGHTS


def test_cases_are_the_clis(cli):
    assert kinetune.cases() == cli.run("cases").stdout.split()


@pytest.mark.parametrize("case", PAPER_CASES)
def test_j_and_gradient_equal_kinetune_evaluate_bit_for_bit(cli, case):
    expected = cli.json("evaluate", "--case", case, "--weights", WEIGHTS, "--gradient")
    problem = kinetune.TrackingProblem(case)
    x = kinetune.load_weights(WEIGHTS)
    assert x.shape == (problem.dimension,)
    J = problem.evaluate(x)
    J_g, gradient = problem.evaluate_with_gradient(x)
    # float.hex: equal to the last bit, and a failure shows the bits. The paper's cases add
    # no objective terms: the objective is J.
    assert J.hex() == float(expected["J"]).hex()
    assert J.hex() == float(expected.get("objective", expected["J"])).hex()
    assert J_g.hex() == J.hex()
    assert [g.hex() for g in gradient] == [float(g).hex() for g in expected["gradient"]]
    # The side metrics too.
    metrics = problem.metrics(x)
    for key in ["mse_ex", "mse_ey", "mse_eth", "max_pos_err", "final_err_pos",
                "effort_mean_sq_wheel", "max_wheel_speed", "mean_linear_speed"]:
        assert metrics[key] == expected[key], key


def test_objective_terms_of_a_case_are_evaluated_as_the_cli_does(cli, tmp_path):
    case = {"extends": "paper-circle", "name": "effort",
            "objective": {"control_effort_weight": 0.01}}
    path = tmp_path / "effort.json"
    path.write_text(json.dumps(case))
    expected = cli.json("evaluate", "--case", path, "--weights", WEIGHTS, "--gradient")
    problem = kinetune.TrackingProblem(case)
    x = kinetune.load_weights(WEIGHTS)
    objective, gradient = problem.evaluate_with_gradient(x)
    assert objective.hex() == problem.evaluate(x).hex() == float(expected["objective"]).hex()
    assert objective > expected["J"]  # the effort term is added to the tracking error
    assert [g.hex() for g in gradient] == [float(g).hex() for g in expected["gradient"]]
    assert problem.metrics(x)["J"] == expected["J"]


def test_weights_read_by_numpy_are_the_same_numbers():
    assert np.array_equal(kinetune.load_weights(WEIGHTS),
                          np.loadtxt(WEIGHTS, delimiter=None).ravel())


def test_several_cases_are_their_weighted_mean(cli):
    x = kinetune.load_weights(WEIGHTS)
    circle = kinetune.TrackingProblem("paper-circle").evaluate(x)
    lemniscate = kinetune.TrackingProblem("paper-lemniscate").evaluate(x)
    both = kinetune.TrackingProblem([("paper-circle", 1.0), ("paper-lemniscate", 3.0)])
    assert both.cases[1].name == "paper-lemniscate"
    assert list(both.weights) == [1.0, 3.0]
    assert both.evaluate(x) == pytest.approx((circle + 3.0 * lemniscate) / 4.0, rel=1e-15)


def test_any_float_sequence_is_accepted_and_gives_the_same_j():
    problem = kinetune.TrackingProblem("paper-circle")
    x = kinetune.load_weights(WEIGHTS)
    J = problem.evaluate(x)
    assert problem.evaluate(list(x)) == J
    assert np.isfinite(problem.evaluate(x.astype(np.float32)))  # converted, not refused
    strided = np.zeros(2 * x.size)
    strided[::2] = x
    assert problem.evaluate(strided[::2]) == J


def test_wrong_shapes_raise_value_error():
    problem = kinetune.TrackingProblem("paper-circle")
    with pytest.raises(ValueError, match="expected a 1-D array of 189 numbers; got shape"):
        problem.evaluate(np.zeros(188))
    with pytest.raises(ValueError, match=r"got shape \(1, 189\)"):
        problem.evaluate(np.zeros((1, 189)))
    with pytest.raises(ValueError, match="189 columns"):
        problem.evaluate_batch(np.zeros(189))


def test_bounds_are_two_arrays_of_the_dimension():
    problem = kinetune.TrackingProblem("paper-circle")
    lower, upper = problem.bounds
    assert problem.dimension == 189 == kinetune.load_case("paper-circle").dimension
    assert lower.shape == upper.shape == (189,)
    assert np.all(lower < upper)


def test_non_finite_weights_give_infinity():
    problem = kinetune.TrackingProblem("paper-circle")
    x = kinetune.load_weights(WEIGHTS)
    x[3] = np.nan
    assert problem.evaluate(x) == np.inf
    J, g = problem.evaluate_with_gradient(x)
    assert J == np.inf and not g.any()


@pytest.mark.parametrize("case", PAPER_CASES)
def test_residuals_and_their_jacobian_agree_with_j_and_its_gradient(case):
    problem = kinetune.TrackingProblem(case)
    x = kinetune.load_weights(WEIGHTS)
    J, gradient = problem.evaluate_with_gradient(x)
    r = problem.residuals(x)
    r2, jac = problem.residuals(x, jacobian=True)
    assert r.shape == (problem.num_residuals,)
    assert jac.shape == (problem.num_residuals, problem.dimension)
    assert np.array_equal(r, r2)
    # sum r^2 = J and 2 J_r^T r = grad J, up to the rounding of the two summation orders.
    assert np.sum(r * r) == pytest.approx(J, rel=1e-13)
    assert np.allclose(2.0 * jac.T @ r, gradient, rtol=1e-9, atol=1e-12 * np.abs(gradient).max())


def test_batch_rows_equal_single_evaluations_bit_for_bit():
    problem = kinetune.TrackingProblem("paper-lemniscate")
    rng = np.random.default_rng(7)
    X = rng.uniform(-0.2, 0.2, size=(6, problem.dimension))
    X[2] = kinetune.load_weights(WEIGHTS)
    X[4, 0] = np.inf
    J = problem.evaluate_batch(X)
    assert J.shape == (6,)
    assert [v.hex() for v in J] == [problem.evaluate(row).hex() for row in X]
    assert J[4] == np.inf
    assert problem.evaluate_batch(np.empty((0, problem.dimension))).shape == (0,)
    # One by one (simd=False): the same bits.
    assert [v.hex() for v in problem.evaluate_batch(X, simd=False)] == [v.hex() for v in J]


def test_bench_reports_single_and_batched_speeds():
    report = kinetune.bench("paper-circle", batch=[4, 8], repetitions=1)
    assert report["case"] == "paper-circle"
    assert report["single"]["ns_per_step"] > 0
    assert [b["size"] for b in report["batch"]] == [4, 8]
    assert all(b["ns_per_step_per_candidate"] > 0 for b in report["batch"])
    assert report["lanes"] >= 1 and report["isa"]
    with pytest.raises(ValueError, match="batch size 0"):
        kinetune.bench("paper-circle", batch=[0], repetitions=1)


def test_python_threads_evaluate_while_cpp_runs():
    # Twenty copies of the circle: one evaluation is ~20 rollouts, 300 of them ~0.1 s.
    problem = kinetune.TrackingProblem(["paper-circle"] * 20)
    X = np.tile(kinetune.load_weights(WEIGHTS), (300, 1))
    window = {}

    def batch():
        window["start"] = time.perf_counter()
        window["J"] = problem.evaluate_batch(X)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=batch)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    inside = [t for t in ticks if window["start"] <= t <= window["end"]]
    span = window["end"] - window["start"]
    # With the GIL held through the batch, this thread could not tick inside it at all.
    assert len(inside) > 100, (len(inside), span)
    gaps = np.diff([window["start"], *inside, window["end"]])
    assert gaps.max() < 0.5 * span, (gaps.max(), span)
    assert np.all(window["J"] == problem.evaluate(X[0]))


def test_parallel_python_threads_give_the_serial_results():
    from concurrent.futures import ThreadPoolExecutor
    problem = kinetune.TrackingProblem("paper-circle")
    rng = np.random.default_rng(3)
    X = rng.uniform(-0.1, 0.1, size=(64, problem.dimension))
    serial = [problem.evaluate_with_gradient(x) for x in X]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(problem.evaluate_with_gradient, X))
    for (j1, g1), (j2, g2) in zip(serial, threaded):
        assert j1 == j2 and np.array_equal(g1, g2)


def test_integrator_override_and_constraints():
    x = kinetune.load_weights(WEIGHTS)
    euler = kinetune.TrackingProblem("paper-circle")
    zoh = kinetune.TrackingProblem("paper-circle", integrator="exact_zoh")
    assert zoh.cases[0].integrator == "exact_zoh"
    assert zoh.evaluate(x) != euler.evaluate(x)
    with pytest.raises(ValueError, match="must be one of"):
        kinetune.TrackingProblem("paper-circle", integrator="rk4")
    constrained = kinetune.TrackingProblem("paper-circle", wheel_speed_constraint_mps=0.5)
    c, jac = constrained.constraints(x, jacobian=True)
    assert c.shape == (constrained.num_constraints,)
    assert jac.shape == (constrained.num_constraints, constrained.dimension)
    vr = kinetune.simulate("paper-circle", x)["vr_mps"]
    assert np.array_equal(c[0::2], vr[:-1])
    with pytest.raises(ValueError, match="no constraints"):
        euler.constraints(x)
