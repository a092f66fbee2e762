"""kinetune.simulate, kinetune.design and kinetune.load_case: what the CLI writes and prints,
bit for bit, and its error messages for bad input."""
import csv
import json

import numpy as np
import pytest

import kinetune
from conftest import PAPER_CASES, WEIGHTS


@pytest.mark.parametrize("case", PAPER_CASES)
def test_simulate_is_the_clis_csv(cli, case, tmp_path):
    out = tmp_path / "run.csv"
    cli.run("simulate", "--case", case, "--weights", WEIGHTS, "--output", out)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    series = kinetune.simulate(case, kinetune.load_weights(WEIGHTS))
    assert list(series) == list(rows[0])  # the CSV's columns, in its order
    for column, values in series.items():
        assert values.shape == (len(rows),), column
        for value, row in zip(values, rows):
            cell = row[column]
            if cell == "" or cell == "nan":
                assert np.isnan(value), column
            else:
                assert value == (int(cell) if column == "k" else float(cell)), column


def test_simulate_checks_the_weights():
    with pytest.raises(ValueError, match="189 numbers"):
        kinetune.simulate("paper-circle", np.zeros(5))


def test_design_is_the_clis_design(cli, tmp_path):
    config = {"name": "tiny", "case": "paper-circle",
              "solver": {"name": "cfa_abc", "options": {"preset": "kinetune"}},
              "seed": 4, "budget": 400}
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(config))
    cli.run("design", path, "--no-figures", "--no-bound", "--quiet", "-o", tmp_path / "cli")
    record = json.loads((tmp_path / "cli" / "controller.json").read_text())

    result = kinetune.design(config, output=tmp_path / "py", figures=False, bound=False)
    assert result.J.hex() == float(record["J"]).hex()
    assert np.array_equal(result.x, np.array(record["weights"], dtype=float))
    assert result.output == str(tmp_path / "py")
    written = json.loads((tmp_path / "py" / "controller.json").read_text())
    assert written["weights"] == record["weights"]
    def read(folder, name):
        return (tmp_path / folder / name).read_text()

    assert read("py", "timeseries.csv") == read("cli", "timeseries.csv")
    # history.csv, but for its last column: elapsed_s
    assert [line.rsplit(",", 1)[0] for line in read("py", "history.csv").splitlines()] == \
        [line.rsplit(",", 1)[0] for line in read("cli", "history.csv").splitlines()]
    assert (tmp_path / "py" / "report.md").exists()
    # The same from the file, with the CLI's overrides.
    again = kinetune.design(str(path), seed=4, budget=400, bound=False)
    assert again.J == result.J and again.output is None
    assert again.summary.evaluations == record["evaluations"]
    case = again.cases[0]
    assert case["name"] == "paper-circle"
    assert case["metrics"]["J"] == record["metrics"]["J"]
    assert np.array_equal(case["series"]["x_m"],
                          kinetune.simulate("paper-circle", again.x)["x_m"], equal_nan=True)


def test_design_refuses_an_existing_folder_before_the_work(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "other.txt").write_text("not a design")
    with pytest.raises(ValueError, match="exists"):
        kinetune.design("paper-circle-cfa-abc", budget=10, output=tmp_path / "d")
    with pytest.raises(ValueError, match="controller.json|design"):
        kinetune.design("paper-circle-cfa-abc", budget=10, output=tmp_path / "d", force=True)
    assert [p.name for p in (tmp_path / "d").iterdir()] == ["other.txt"]


def test_load_case_round_trips_through_a_dict():
    case = kinetune.load_case("paper-lemniscate")
    again = kinetune.load_case(case.to_dict())
    assert again.to_dict() == case.to_dict()
    assert again.dimension == 189 and case.controller == "mlp"
    modified = kinetune.load_case({"extends": "paper-circle", "integrator": "exact_zoh"})
    assert modified.integrator == "exact_zoh"


def test_bad_input_raises_value_error_with_the_clis_message(cli, tmp_path):
    assert "paper-circle-cfa-abc" in kinetune.designs()
    with pytest.raises(ValueError) as unknown:
        kinetune.load_case("paper-square")
    assert str(unknown.value) == cli.error("show-case", "paper-square")

    bad = kinetune.load_case("paper-circle").to_dict()
    bad["integrator"] = "rk4"
    path = tmp_path / "bad-case.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(ValueError) as from_file:
        kinetune.load_case(path)
    assert str(from_file.value) == cli.error("show-case", path)
    with pytest.raises(ValueError, match="integrator"):
        kinetune.load_case(bad)

    design = tmp_path / "bad-design.json"
    design.write_text(json.dumps({"case": "paper-circle", "solver": {"name": "simplex"}}))
    with pytest.raises(ValueError) as bad_design:
        kinetune.design(design)
    assert str(bad_design.value) == cli.error("design", design)

    with pytest.raises(ValueError) as bad_weights:
        kinetune.load_weights(tmp_path / "missing.txt")
    assert str(bad_weights.value) == cli.error("evaluate", "--case", "paper-circle",
                                               "--weights", tmp_path / "missing.txt")
    with pytest.raises(TypeError, match="a case is"):
        kinetune.TrackingProblem(3.5)
    with pytest.raises(ValueError, match="not a JSON value"):
        kinetune.load_case({"extends": "paper-circle", "name": {1, 2}})
