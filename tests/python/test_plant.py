"""kinetune.simulate(..., plant=...): what `kinetune simulate --plant` writes, as arrays."""
import csv

import numpy as np
import pytest

import kinetune

from conftest import SOURCE_DIR

CASE = str(SOURCE_DIR / "examples" / "cases" / "paper-circle-kanayama.json")
GAINS = SOURCE_DIR / "examples" / "weights" / "kanayama-gains.txt"


def _built_with_mujoco():
    try:
        kinetune.simulate(CASE, kinetune.load_weights(GAINS), plant="bullet")
    except ValueError as e:
        return "without MuJoCo" not in str(e)
    return True


needs_plant = pytest.mark.skipif(not _built_with_mujoco(), reason="built without MuJoCo")


@needs_plant
def test_simulate_on_the_plant_is_the_clis_csv(cli, tmp_path):
    out = tmp_path / "plant.csv"
    cli.run("simulate", "--case", CASE, "--weights", GAINS, "--plant", "mujoco", "--output", out)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    series = kinetune.simulate(CASE, kinetune.load_weights(GAINS), plant="mujoco")
    assert list(series) == list(rows[0])
    assert list(series)[-4:] == ["torque_r_nm", "torque_l_nm", "torque_saturated_fraction",
                                 "max_slip_mps"]
    for column, values in series.items():
        for value, row in zip(values, rows):
            cell = row[column]
            if cell == "" or cell == "nan":
                assert np.isnan(value), column
            else:
                assert value == (int(cell) if column == "k" else float(cell)), column
    # The plant is not the model: the wheels made less than the first command from rest.
    model = kinetune.simulate(CASE, kinetune.load_weights(GAINS))
    assert series["x_m"][5] != model["x_m"][5]
    assert abs(series["vr_mps"][0]) < abs(series["vr_cmd_mps"][0])


@needs_plant
def test_a_bad_plant_is_a_value_error():
    with pytest.raises(ValueError, match="plant 'bullet': not a preset"):
        kinetune.simulate(CASE, kinetune.load_weights(GAINS), plant="bullet")
    with pytest.raises(ValueError, match="integrator and plant"):
        kinetune.simulate(CASE, kinetune.load_weights(GAINS), plant="mujoco",
                          integrator="exact_zoh")


@needs_plant
def test_a_tracking_problem_on_the_plant_evaluates_as_the_cli(cli):
    gains = kinetune.load_weights(GAINS)
    on_plant = kinetune.TrackingProblem(CASE, plant="mujoco")
    model = kinetune.TrackingProblem(CASE)
    assert on_plant.plant == "mujoco" and model.plant is None
    assert not on_plant.has_gradient and model.has_gradient
    expected = cli.json("evaluate", "--case", CASE, "--weights", GAINS, "--plant", "mujoco")
    # evaluate is `kinetune evaluate --plant`'s objective, bit for bit, and not the model's.
    assert on_plant.evaluate(gains) == expected["objective"]
    assert on_plant.evaluate(gains) != model.evaluate(gains)
    metrics = on_plant.metrics(gains)
    assert metrics["J"] == expected["J"]
    for key in ("torque_saturated_fraction", "max_slip_mps", "max_mean_torque_nm", "max_pos_err"):
        assert metrics[key] == expected[key], key
    assert "plant='mujoco'" in repr(on_plant)


@needs_plant
def test_a_tracking_problem_on_the_plant_refuses_what_it_cannot_do():
    gains = kinetune.load_weights(GAINS)
    problem = kinetune.TrackingProblem(CASE, plant="mujoco")
    for call in (lambda: problem.evaluate_with_gradient(gains),
                 lambda: problem.residuals(gains),
                 lambda: problem.evaluate_batch(np.array([gains])),
                 lambda: problem.constraints(gains),
                 lambda: kinetune.minimize(problem, "cfa_abc", budget=10)):
        with pytest.raises(ValueError, match="offers evaluate and metrics only"):
            call()
    with pytest.raises(ValueError, match="plant 'bullet': not a preset"):
        kinetune.TrackingProblem(CASE, plant="bullet")
    with pytest.raises(ValueError, match="integrator and plant"):
        kinetune.TrackingProblem(CASE, plant="mujoco", integrator="exact_zoh")
