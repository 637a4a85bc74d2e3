"""The same runs from Python and from the command line give the same branches: every
point and special point equal to 1e-12 and byte-identical branch files."""

from __future__ import annotations

import json

import numpy as np

import bifurcar
from conftest import MODELS, assert_same_branch, close


def test_duffing_branch_equals_the_cli(cli, tmp_path):
    cli("continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3", "--out", "d.json")
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    assert [sp.label for sp in br.special_points] == ["LP1", "LP2"]
    assert_same_branch(br, tmp_path / "d.json", tmp_path)


def test_duffing_options_map_onto_the_cli_flags(cli, tmp_path):
    cli(
        "continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3",
        "--direction", "both", "--set", "k=0.2", "--set", "mu=0.15", "--start", "p=-0.1",
        "--ds", "0.02", "--ds-max", "0.1", "--ds-min", "1e-7", "--max-steps", "300",
        "--out", "d.json",
    )
    br = bifurcar.continuation(
        bifurcar.problem("duffing"), "sigma", min=-1, max=3, direction="both",
        set={"k": 0.2, "mu": 0.15}, start={"p": -0.1}, ds=0.02, ds_max=0.1, ds_min=1e-7,
        max_steps=300,
    )
    assert_same_branch(br, tmp_path / "d.json", tmp_path)


def test_tolerances_outputs_and_stops_map_onto_the_cli_flags(cli, tmp_path):
    cli(
        "continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3",
        "--tolerance", "1e-12", "--residual-tolerance", "1e-11", "--at", "sigma=0,0.5",
        "--stop-at", "LP2", "--out", "d.json",
    )
    br = bifurcar.continuation(
        bifurcar.problem("duffing"), "sigma", min=-1, max=3, tolerance=1e-12,
        residual_tolerance=1e-11, outputs={"sigma": [0.0, 0.5]}, stop_at="LP2",
    )
    assert [sp.label for sp in br.special_points] == ["UZ1", "UZ2", "LP1", "UZ3", "LP2"]
    assert abs(br["sigma"][-1] - br.special_point("LP2").parameter) < 1e-8
    assert_same_branch(br, tmp_path / "d.json", tmp_path)
    one = bifurcar.continuation(
        bifurcar.problem("duffing"), "sigma", min=-1, max=3, outputs={"sigma": 0.5},
        stop_at=["UZ2", "H"],
    )
    assert [sp.kind for sp in one.special_points] == ["UZ", "LP", "UZ"]


def test_model_file_hopf_point_and_its_cycles_equal_the_cli(cli, tmp_path):
    model_file = MODELS / "brusselator.toml"
    cli("continue", model_file, "--param", "B", "--max", "3", "--out", "b.json")
    cli(
        "continue", "b.json", "--from", "H1", "--cycles", "--param", "B", "--max", "3",
        "--model", model_file, "--out", "cycles.json",
    )
    model = bifurcar.Model.from_toml(str(model_file))
    br = bifurcar.continuation(model, "B", max=3)
    assert_same_branch(br, tmp_path / "b.json", tmp_path)
    hopf = br.special_point("H1")
    assert hopf.kind == "H" and close(hopf.parameter, 2.0) and close(hopf.frequency, 1.0)
    assert hopf.normal_form["l1"] < 0
    cycles = bifurcar.continuation(br, "B", at="H1", cycles=True, max=3)
    assert "period" in cycles.names and len(cycles) > 10
    assert_same_branch(cycles, tmp_path / "cycles.json", tmp_path)
    # The period back in the arclength (AUTO's THL default): another family of steps.
    cli(
        "continue", "b.json", "--from", "H1", "--cycles", "--param", "B", "--max", "3",
        "--period-weight", "1", "--parameter-weight", "0.5", "--model", model_file,
        "--out", "weighted.json",
    )
    weighted = bifurcar.continuation(
        br, "B", at="H1", cycles=True, max=3, period_weight=1, parameter_weight=0.5
    )
    # Same family, other steps (the period hardly changes here, so they differ little):
    # the points differ, the start and the bound do not.
    assert np.abs(weighted["period"][1:5] - cycles["period"][1:5]).max() > 1e-9
    assert close(weighted["B"][-1], cycles["B"][-1])
    assert_same_branch(weighted, tmp_path / "weighted.json", tmp_path)


def test_hopf_curve_from_a_loaded_branch_file_equals_the_cli(cli, tmp_path):
    model_file = MODELS / "brusselator.toml"
    cli("continue", model_file, "--param", "B", "--max", "3", "--out", "b.json")
    cli(
        "continue", "b.json", "--from", "H1", "--param", "B", "--param2", "A",
        "--min2", "0.5", "--max2", "2", "--model", model_file, "--out", "hopf.json",
    )
    model = bifurcar.Model.from_toml(str(model_file))
    loaded = bifurcar.load(tmp_path / "b.json", model=model)
    curve = bifurcar.continuation(loaded, "B", at="H1", param2="A", min2=0.5, max2=2)
    assert curve.continuation_parameters == ["B", "A"]
    assert_same_branch(curve, tmp_path / "hopf.json", tmp_path)


def test_fold_curve_and_branch_switching_equal_the_cli(cli, tmp_path):
    cli(
        "continue", "cusp", "--param", "mu", "--min", "-2", "--max", "2", "--direction", "both",
        "--out", "c.json",
    )
    cli(
        "continue", "c.json", "--from", "LP1", "--param", "mu", "--param2", "lambda",
        "--min", "-2", "--max", "2", "--min2", "-1", "--max2", "2", "--direction", "both",
        "--out", "fold.json",
    )
    br = bifurcar.continuation(bifurcar.problem("cusp"), "mu", min=-2, max=2, direction="both")
    assert_same_branch(br, tmp_path / "c.json", tmp_path)
    fold = bifurcar.continuation(
        br, "mu", at="LP1", param2="lambda", min=-2, max=2, min2=-1, max2=2, direction="both"
    )
    assert "CP" in [sp.kind for sp in fold.special_points]
    assert_same_branch(fold, tmp_path / "fold.json", tmp_path)

    cli("continue", "pitchfork", "--param", "mu", "--min", "-1", "--max", "1", "--out", "p.json")
    cli("continue", "p.json", "--from", "BP1", "--param", "mu", "--out", "switch.json")
    pitchfork = bifurcar.load(tmp_path / "p.json")
    other = bifurcar.continuation(pitchfork, "mu", at="BP1")
    assert_same_branch(other, tmp_path / "switch.json", tmp_path)


def test_halfcar_isolas_from_explore_equal_the_cli(cli, tmp_path):
    cli(
        "explore", "halfcar-1to1", "--param", "sigma", "--min", "-70", "--max", "-50",
        "--out-dir", "x",
    )
    index = json.loads((tmp_path / "x" / "halfcar-1to1-sigma-index.json").read_text())
    curves = bifurcar.explore(bifurcar.problem("halfcar-1to1"), "sigma", min=-70, max=-50)
    assert len(curves) == len(index["curves"]) == 5
    for k, curve in enumerate(curves, start=1):
        assert_same_branch(curve, tmp_path / "x" / f"halfcar-1to1-sigma-{k}.json", tmp_path)
    assert [c.termination for c in curves] == [c["termination"] for c in index["curves"]]
    assert [len(c) for c in curves] == [c["points"] for c in index["curves"]]


def test_family_equals_the_cli_family(cli, tmp_path):
    cli(
        "continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3",
        "--family", "k=0.2:0.5:4", "--out-dir", "f",
    )
    values = [0.2, 0.3, 0.4, 0.5]
    branches = bifurcar.family(bifurcar.problem("duffing"), "sigma", "k", values, min=-1, max=3)
    assert len(branches) == 4
    for value, br in zip(values, branches):
        assert br.parameters["k"] == value
        assert_same_branch(br, tmp_path / "f" / f"duffing-sigma-k={value}.json", tmp_path)


def test_fold_curve_of_cycles_equals_the_cli(cli, tmp_path):
    cli(
        "continue", "bautin", "--param", "beta1", "--set", "beta2=1", "--max", "0.5",
        "--out", "b.json",
    )
    cli(
        "continue", "b.json", "--from", "H1", "--cycles", "--param", "beta1", "--min", "-1",
        "--max", "0.5", "--out", "c.json",
    )
    cli(
        "continue", "c.json", "--from", "LPC1", "--param", "beta1", "--param2", "beta2",
        "--min2", "0.3", "--max2", "2", "--direction", "both", "--out", "lpc.json",
    )
    br = bifurcar.continuation(bifurcar.problem("bautin"), "beta1", set={"beta2": 1}, max=0.5)
    cycles = bifurcar.continuation(br, "beta1", at="H1", cycles=True, min=-1, max=0.5)
    curve = bifurcar.continuation(
        cycles, "beta1", at="LPC1", param2="beta2", min2=0.3, max2=2, direction="both"
    )
    assert curve.continuation_parameters == ["beta1", "beta2"]
    # The Bautin fold of cycles: beta1 = -beta2^2 / 4.
    assert np.abs(curve["beta1"] + curve["beta2"] ** 2 / 4).max() < 1e-8
    assert_same_branch(curve, tmp_path / "lpc.json", tmp_path)
