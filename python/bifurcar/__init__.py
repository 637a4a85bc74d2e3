"""bifurcar: numerical continuation and bifurcation analysis of ODEs from Python.

The engine is Rust; models are text equations compiled once (no Python callback per
evaluation); results are branches with numpy arrays by name::

    import bifurcar
    br = bifurcar.continuation(bifurcar.problem("duffing"), "sigma", min=-1, max=3)
    br["sigma"], br["a1"], br.stable, br.special_points
    br.to_json("duffing-sigma.json")      # the same file as `bifurcar continue`

Runs release the GIL; Ctrl-C ends a run at its next point and raises `Interrupted` (a
KeyboardInterrupt), whose `branch` holds what was computed before it.
"""

from ._bifurcar import (
    BifurcarError,
    Branch,
    BranchFileError,
    InputError,
    Interrupted,
    Model,
    ModelError,
    SpecialPoint,
    StartError,
    continuation,
    explore,
    family,
    load,
    loads,
    problem,
    problems,
)

__all__ = [
    "BifurcarError",
    "Branch",
    "BranchFileError",
    "InputError",
    "Interrupted",
    "Model",
    "ModelError",
    "SpecialPoint",
    "StartError",
    "continuation",
    "explore",
    "family",
    "load",
    "loads",
    "problem",
    "problems",
]
