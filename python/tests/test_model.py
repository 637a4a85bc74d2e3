"""Models from dicts of text equations, TOML text and files, the built-in list; pickling
(for Dask workers); branches as numpy arrays and DataFrames; Ctrl-C keeps what was
computed."""

from __future__ import annotations

import json
import os
import pickle
import signal
import threading

import numpy as np
import pytest

import bifurcar
from conftest import MODELS, close

BRUSSELATOR = {"x": "A - (B + 1)*x + x^2*y", "y": "B*x - x^2*y"}


def brusselator_from_dicts():
    return bifurcar.Model(
        equations=BRUSSELATOR,
        parameters={"A": 1.0, "B": 1.0},
        start={"x": 1.0, "y": 1.0},
        name="brusselator-model",
    )


def test_every_builtin_problem_is_a_model():
    names = bifurcar.problems()
    assert "duffing" in names and "halfcar-1to1" in names
    for name in names:
        model = bifurcar.problem(name)
        assert model.name == name and model.variables and model.parameters


def test_dict_toml_text_and_file_models_give_the_same_branch():
    from_file = bifurcar.Model.from_toml(str(MODELS / "brusselator.toml"))
    from_text = bifurcar.Model.from_toml((MODELS / "brusselator.toml").read_text())
    from_dicts = brusselator_from_dicts()
    assert from_dicts.variables == ["x", "y"] and from_dicts.parameters == {"A": 1.0, "B": 1.0}
    runs = [bifurcar.continuation(m, "B", max=3) for m in (from_file, from_text, from_dicts)]
    assert runs[0].to_json() == runs[1].to_json()
    # A branch of model-file text carries the text (and its sha256); the rest is the same.
    from_toml = json.loads(runs[0].to_json())
    assert from_toml.pop("model")["text"] == (MODELS / "brusselator.toml").read_text()
    assert from_toml == json.loads(runs[2].to_json())
    hopf = runs[2].special_point("H1")
    # Hopf point of the Brusselator at B = 1 + A^2 with omega = A.
    assert close(hopf.parameter, 2.0) and close(hopf.frequency, 1.0)
    assert hopf.x == pytest.approx({"x": 1.0, "y": 2.0}, abs=1e-12)


def test_rhs_and_derived_quantities_are_the_compiled_equations():
    model = bifurcar.Model(
        equations={"x": "mu*x - x^3"}, parameters={"mu": 0.5}, derived={"x2": "x^2"}
    )
    assert model.rhs([2.0]) == [0.5 * 2 - 8]
    assert model.rhs([2.0], set={"mu": 1.0}) == [2 - 8]
    br = bifurcar.continuation(model, "mu", start={"x": 1.0}, set={"mu": 1.0}, max=2)
    assert close(br["x2"], br["x"] ** 2)
    with pytest.raises(bifurcar.InputError, match="x has 2 entries"):
        model.rhs([1.0, 2.0])


def test_models_and_branches_pickle_for_other_processes():
    for model in (bifurcar.problem("duffing"), bifurcar.Model.from_toml(str(MODELS / "cusp.toml")), brusselator_from_dicts()):
        again = pickle.loads(pickle.dumps(model))
        assert repr(again) == repr(model)
        first = list(model.parameters)[0]
        a = bifurcar.continuation(model, first, max_steps=20)
        b = bifurcar.continuation(again, first, max_steps=20)
        assert a.to_json() == b.to_json()
        copy = pickle.loads(pickle.dumps(a))
        assert copy.to_json() == a.to_json() and copy.model is not None


def test_branch_arrays_and_special_points():
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    n = len(br)
    assert br["sigma"].dtype == np.float64 and br["sigma"].shape == (n,)
    assert np.array_equal(br["sigma"], br.parameter)
    assert br.stable.dtype == np.bool_ and br.unstable.dtype == np.int64
    assert np.array_equal(br.stable, br.unstable == 0)
    assert br.eigenvalues.shape == (n, 2) and br.eigenvalues.dtype == np.complex128
    assert np.all(br["k"] == 0.3)
    assert br.names == ["p", "q", "a", "sigma", "mu", "alpha", "k"]
    lp1, lp2 = br.special_points
    assert (lp1.label, lp1.kind, lp2.kind) == ("LP1", "LP", "LP")
    assert set(lp1.normal_form) == {"a"} and lp1.normal_form["a"] != 0
    assert lp1["sigma"] == lp1.parameter == lp1.parameters["sigma"]
    assert lp1["a"] == lp1.derived["a"]
    assert lp1.residual < 1e-12 and lp1.frequency is None
    assert br.termination == "parameter bound reached (3)" and br.steps == n - 1
    assert br.settings["param_max"] == 3.0 and br.settings["param_min"] == -1.0


def test_to_pandas_and_plot():
    pandas = pytest.importorskip("pandas")
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    frame = br.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and len(frame) == len(br)
    assert list(frame.columns) == br.names + ["stable", "unstable"]
    ax = br.plot(y="a")
    styles = {line.get_linestyle() for line in ax.get_lines()}
    assert {"-", "--"} <= styles  # stable and unstable parts
    assert [t.get_text() for t in ax.texts] == ["LP1", "LP2"]
    assert ax.get_xlabel() == "sigma" and ax.get_ylabel() == "a"


def test_ctrl_c_ends_a_run_and_keeps_what_was_computed():
    model = bifurcar.problem("duffing")
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(bifurcar.Interrupted) as e:
        # Millions of tiny steps: far longer than the half second before Ctrl-C.
        bifurcar.continuation(model, "sigma", min=-1, max=3, ds=1e-7, ds_max=1e-7, ds_min=1e-9, max_steps=10**9)
    timer.join()
    partial = e.value.branch
    assert isinstance(partial, bifurcar.Branch) and len(partial) > 10
    assert partial.termination.startswith("interrupted by Ctrl-C")
    assert np.all(np.isfinite(partial["p"])) and np.all(np.diff(partial["sigma"]) > 0)
    # The interpreter goes on: a normal run still works.
    assert len(bifurcar.continuation(model, "sigma", min=-1, max=3)) > 10


def test_ctrl_c_ends_a_family_and_keeps_the_members_computed_so_far():
    model = bifurcar.problem("duffing")
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(bifurcar.Interrupted) as e:
        bifurcar.family(model, "sigma", "k", [0.2, 0.3], min=-1, max=3, ds=1e-7, ds_max=1e-7, ds_min=1e-9, max_steps=10**9)
    timer.join()
    members = e.value.branch
    assert len(members) == 2 and all(len(m) > 10 for m in members)
    assert all(m.termination.startswith("interrupted by Ctrl-C") for m in members)
