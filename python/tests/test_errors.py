"""Bad input from Python raises a clear exception (the CLI's message where the CLI has
one), never a crash of the interpreter."""

from __future__ import annotations

import json
import math

import pytest

import bifurcar
from conftest import MODELS, cli_error


def test_unknown_names_give_the_cli_messages(cli):
    with pytest.raises(bifurcar.InputError) as e:
        bifurcar.problem("nope")
    assert str(e.value) == cli_error(cli("continue", "nope", "--param", "x", check=False))
    duffing = bifurcar.problem("duffing")
    with pytest.raises(bifurcar.InputError) as e:
        bifurcar.continuation(duffing, "nope")
    assert str(e.value) == cli_error(cli("continue", "duffing", "--param", "nope", check=False))
    with pytest.raises(bifurcar.InputError) as e:
        bifurcar.continuation(duffing, "sigma", set={"nope": 1.0})
    assert str(e.value) == cli_error(
        cli("continue", "duffing", "--param", "sigma", "--set", "nope=1", check=False)
    )
    with pytest.raises(bifurcar.InputError, match="no state variable 'z'"):
        bifurcar.continuation(duffing, "sigma", start={"z": 1.0})


def test_a_start_that_does_not_converge_is_a_start_error_with_the_cli_message(cli):
    args = ["--param", "sigma", "--start", "p=1e9", "--max-steps", "3"]
    with pytest.raises(bifurcar.StartError) as e:
        bifurcar.continuation(bifurcar.problem("duffing"), "sigma", start={"p": 1e9}, max_steps=3)
    message = cli_error(cli("continue", "duffing", *args, check=False))
    assert str(e.value) == message
    assert message.startswith("cannot start the continuation of 'duffing' in sigma: ")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"min": math.nan}, "min = NaN is not a finite number"),
        ({"max": math.inf}, "max = inf is not a finite number"),
        ({"set": {"k": math.nan}}, "k = NaN is not a finite number"),
        ({"start": {"p": -math.inf}}, "p = -inf is not a finite number"),
        ({"ds_max": math.nan}, "ds_max = NaN must be positive"),
        ({"direction": "sideways"}, "direction must be 'forward', 'backward' or 'both'"),
        ({"min": 2.0, "max": 1.0}, "parameter bounds [2, 1]: the lower end is not below the upper end"),
    ],
)
def test_unusable_values_are_input_errors(kwargs, message):
    with pytest.raises(bifurcar.InputError) as e:
        bifurcar.continuation(bifurcar.problem("duffing"), "sigma", **kwargs)
    assert message in str(e.value)


@pytest.mark.parametrize(
    "call",
    [
        lambda: bifurcar.continuation("duffing", "sigma"),
        lambda: bifurcar.continuation(bifurcar.problem("duffing"), 3),
        lambda: bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min="low"),
        lambda: bifurcar.continuation(bifurcar.problem("duffing"), "sigma", set=[("k", 1)]),
        lambda: bifurcar.continuation(bifurcar.problem("duffing"), "sigma", set={"k": "big"}),
        lambda: bifurcar.continuation(bifurcar.problem("duffing"), "sigma", max_steps=-1),
        lambda: bifurcar.Model(equations={"x": 1}),
        lambda: bifurcar.family(bifurcar.problem("duffing"), "sigma", "k", "0.1"),
    ],
)
def test_wrong_types_are_type_errors(call):
    with pytest.raises((TypeError, OverflowError)):
        call()


def test_model_errors_name_the_place():
    with pytest.raises(bifurcar.ModelError, match=r"<text>: line 3, column \d+: "):
        bifurcar.Model.from_toml('variables = ["x"]\n[equations]\nx = "x +* 2"\n')
    with pytest.raises(bifurcar.ModelError, match="no/such.toml"):
        bifurcar.Model.from_toml("no/such.toml")
    with pytest.raises(bifurcar.ModelError, match="equation 'x', column 5: .*'q'"):
        bifurcar.Model(equations={"x": "a - q"}, parameters={"a": 1.0})
    with pytest.raises(bifurcar.ModelError, match="'sin' is a function or constant"):
        bifurcar.Model(equations={"sin": "1"})
    with pytest.raises(bifurcar.ModelError, match="name 'a' is used twice"):
        bifurcar.Model(equations={"a": "1"}, parameters={"a": 1.0})
    with pytest.raises(bifurcar.InputError, match="parameter 'a' = NaN"):
        bifurcar.Model(equations={"x": "a"}, parameters={"a": math.nan})
    with pytest.raises(bifurcar.ModelError, match="at least one variable"):
        bifurcar.Model(equations={})


def test_special_point_starts_explain_what_is_missing(tmp_path):
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    with pytest.raises(bifurcar.InputError, match="no special point 'H7'; the branch has: LP1, LP2"):
        bifurcar.continuation(br, "sigma", at="H7")
    with pytest.raises(bifurcar.InputError, match="LP1 is a LP: give param2=NAME"):
        bifurcar.continuation(br, "sigma", at="LP1")
    with pytest.raises(bifurcar.InputError, match="cycles start at a Hopf point"):
        bifurcar.continuation(br, "sigma", at="LP1", cycles=True)
    with pytest.raises(bifurcar.InputError, match="param2 needs at=LABEL"):
        bifurcar.continuation(bifurcar.problem("duffing"), "sigma", param2="k")
    with pytest.raises(bifurcar.InputError, match="pass a Branch"):
        bifurcar.continuation(bifurcar.problem("duffing"), "sigma", at="LP1")
    # A branch of a model that is not built in needs its model to continue.
    model = bifurcar.Model.from_toml(str(MODELS / "brusselator.toml"))
    bifurcar.continuation(model, "B", max=3).to_json(tmp_path / "b.json")
    loaded = bifurcar.load(tmp_path / "b.json")
    assert loaded.model is None
    with pytest.raises(bifurcar.InputError, match="is not built in; pass its model"):
        bifurcar.continuation(loaded, "B", at="H1", cycles=True)
    with pytest.raises(bifurcar.InputError, match="but the model is 'duffing'"):
        bifurcar.load(tmp_path / "b.json", model=bifurcar.problem("duffing"))


def test_branch_files_that_do_not_read_are_branch_file_errors(tmp_path):
    with pytest.raises(bifurcar.BranchFileError, match="missing.json"):
        bifurcar.load(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"schema": "other/1"}')
    with pytest.raises(bifurcar.BranchFileError, match="bad.json"):
        bifurcar.load(tmp_path / "bad.json")
    with pytest.raises(bifurcar.BranchFileError):
        bifurcar.loads("not json")
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    with pytest.raises(bifurcar.BranchFileError):
        br.to_json(tmp_path / "no-such-dir" / "x" / "\0bad")


def test_every_error_is_a_bifurcar_error_and_lookups_are_key_errors():
    for e in (bifurcar.ModelError, bifurcar.InputError, bifurcar.StartError, bifurcar.BranchFileError):
        assert issubclass(e, bifurcar.BifurcarError)
    assert issubclass(bifurcar.Interrupted, KeyboardInterrupt)
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    with pytest.raises(KeyError, match="no quantity 'a1'; it has: p, q, a, sigma"):
        br["a1"]
    with pytest.raises(KeyError):
        br.special_points[0]["nope"]


def test_family_values_are_checked_and_failed_members_are_named():
    duffing = bifurcar.problem("duffing")
    with pytest.raises(bifurcar.InputError, match="listed twice"):
        bifurcar.family(duffing, "sigma", "k", [0.1, 0.1])
    with pytest.raises(bifurcar.InputError, match="must differ from the continuation parameter"):
        bifurcar.family(duffing, "sigma", "sigma", [0.1, 0.2])
    with pytest.raises(bifurcar.InputError, match="k = NaN is not a finite number"):
        bifurcar.family(duffing, "sigma", "k", [0.1, math.nan])
    # x' = p - x^2 + q has no equilibrium for p + q < 0: the member p = -1 cannot start.
    with pytest.raises(bifurcar.StartError, match="1 of 2 family members failed: p=-1: ") as e:
        bifurcar.family(
            bifurcar.Model(equations={"x": "p - x^2 + q"}, parameters={"p": 1.0, "q": 0.0}),
            "q", "p", [1.0, -1.0], start={"x": 1.0}, max_steps=2,
        )
    assert e.value.branches[1] is None and len(e.value.branches[0]) > 0


def test_cycle_options_are_checked_by_the_engine(tmp_path):
    model = bifurcar.Model.from_toml(str(MODELS / "brusselator.toml"))
    br = bifurcar.continuation(model, "B", max=3)
    with pytest.raises(bifurcar.InputError, match="ntst = 1 must be at least 2"):
        bifurcar.continuation(br, "B", at="H1", cycles=True, ntst=1)
    with pytest.raises(bifurcar.InputError, match="ncol = 9 must be between 1 and 7"):
        bifurcar.continuation(br, "B", at="H1", cycles=True, ncol=9)
    with pytest.raises(bifurcar.InputError, match="period_weight = -1 must be finite and not negative"):
        bifurcar.continuation(br, "B", at="H1", cycles=True, period_weight=-1)
    with pytest.raises(bifurcar.InputError, match="leave direction at its default"):
        bifurcar.continuation(br, "B", at="H1", cycles=True, direction="both")
    with pytest.raises(bifurcar.InputError, match=r"continued in that parameter \(param=B\), not A"):
        bifurcar.continuation(br, "A", at="H1", cycles=True)
    with pytest.raises(bifurcar.InputError, match="cycles and param2 exclude each other"):
        bifurcar.continuation(br, "B", at="H1", cycles=True, param2="A")


def test_engine_errors_of_runs_from_special_points_are_input_errors(tmp_path):
    # x' = mu x - x^2: the branch x = 0 has the branch point BP1 at mu = 0.
    model = bifurcar.Model(equations={"x": "mu*x - x^2"}, parameters={"mu": -1.0, "k": 0.0}, start={"x": 0.0})
    br = bifurcar.continuation(model, "mu", max=1)
    with pytest.raises(bifurcar.InputError) as e:
        bifurcar.continuation(br, "k", at="BP1", max=1)
    assert str(e.value) == (
        "cannot switch branches at BP1: BP1 was located in the branch's own parameter, mu; "
        "a run from it continues in that parameter, not in k"
    )
    short = json.loads(br.to_json())
    short["points"] = short["points"][:1]
    with pytest.raises(bifurcar.InputError, match="BP1: the branch has 1 point"):
        bifurcar.continuation(bifurcar.loads(json.dumps(short), model=model), "mu", at="BP1", max=1)
    other = bifurcar.Model(equations={"x": "mu*x - x^2"}, parameters={"mu": -1.0, "k": 0.0}, name="other")
    with pytest.raises(bifurcar.InputError, match="the branch comes from problem 'model', not from 'other'"):
        bifurcar.continuation(br, "mu", at="BP1", model=other, max=1)
    brusselator = bifurcar.Model.from_toml(str(MODELS / "brusselator.toml"))
    no_frequency = json.loads(bifurcar.continuation(brusselator, "B", max=3).to_json())
    for point in no_frequency["special_points"]:
        del point["frequency"]
    with pytest.raises(bifurcar.InputError, match="^cannot start the cycles of .* at H1: H1 has no frequency"):
        bifurcar.continuation(bifurcar.loads(json.dumps(no_frequency), model=brusselator), "B", at="H1", cycles=True)


def test_engine_errors_of_families_and_explorations_are_input_errors():
    duffing = bifurcar.problem("duffing")
    with pytest.raises(bifurcar.InputError, match="k is both set to a value and varied by the family"):
        bifurcar.family(duffing, "sigma", "k", [0.1, 0.2], set={"k": 0.3})
    with pytest.raises(bifurcar.InputError) as e:
        bifurcar.explore(duffing, "sigma", min=1, max=-1)
    assert str(e.value) == (
        "cannot explore 'duffing' in sigma: explored range [1, -1]: the lower end is not below the upper end"
    )
    with pytest.raises(bifurcar.InputError, match="guess box of p \\[1, 0\\]"):
        bifurcar.explore(duffing, "sigma", min=-1, max=1, box={"p": (1.0, 0.0)})
    with pytest.raises(bifurcar.InputError, match="box p high = inf is not a finite number"):
        bifurcar.explore(duffing, "sigma", min=-1, max=1, box={"p": (0.0, math.inf)})
    with pytest.raises(bifurcar.InputError, match="setting scale = 0 must be positive and finite"):
        bifurcar.explore(duffing, "sigma", min=-1, max=1, scale=0.0)
    with pytest.raises(bifurcar.InputError, match="^problem 'duffing' has no state variable 'z'"):
        bifurcar.explore(duffing, "sigma", min=-1, max=1, box={"z": (0.0, 1.0)})


def test_a_start_the_numerics_cannot_make_is_a_start_error():
    # x' = x^2 + 1 has no equilibrium: Newton cannot start. From x = 0, where f_x = 0, it has
    # no step at all; from x = 3 it wanders.
    model = bifurcar.Model(equations={"x": "x^2 + 1 + 0*a"}, parameters={"a": 1.0})
    with pytest.raises(
        bifurcar.StartError,
        match="^cannot start the continuation of 'model' in a: the Jacobian f_x is singular at Newton iteration 0",
    ):
        bifurcar.continuation(model, "a")
    with pytest.raises(bifurcar.StartError, match="^cannot start the continuation of 'model' in a: Newton"):
        bifurcar.continuation(model, "a", start={"x": 3.0})


def test_bad_outputs_and_stops_are_named():
    duffing = bifurcar.problem("duffing")
    with pytest.raises(bifurcar.InputError, match="stop_at: 'XY' is no kind of special point"):
        bifurcar.continuation(duffing, "sigma", stop_at="XY")
    with pytest.raises(TypeError, match="stop_at must be"):
        bifurcar.continuation(duffing, "sigma", stop_at=3)
    with pytest.raises(bifurcar.InputError, match="'k' is fixed in this run, which continues sigma"):
        bifurcar.continuation(duffing, "sigma", outputs={"k": 0.1})
    with pytest.raises(bifurcar.InputError, match="tolerance"):
        bifurcar.continuation(duffing, "sigma", tolerance=-1.0)
