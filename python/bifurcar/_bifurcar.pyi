"""Type stubs of the native module bifurcar._bifurcar (PyO3)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

Direction = Literal["forward", "backward", "both"]

class BifurcarError(Exception):
    """Base class of every error bifurcar raises."""

class ModelError(BifurcarError):
    """A model (file, text or equations) does not read or compile; the message gives the place."""

class InputError(BifurcarError):
    """An unknown name or an unusable value in the arguments of a call."""

class StartError(BifurcarError):
    """A run could not start, e.g. Newton's method found no equilibrium from the start guess.
    From `family`, `branches` lists the members' branches (None where a member failed)."""

    branches: list[Branch | None]

class BranchFileError(BifurcarError):
    """A branch file could not be read or written."""

class Interrupted(KeyboardInterrupt):
    """Ctrl-C ended a run at its next accepted point; `branch` holds what was computed
    before it: a Branch (its termination starts with "interrupted by Ctrl-C"), a list of
    branches (family, explore) or None (Ctrl-C came before the run's first point)."""

    branch: Branch | list[Branch] | None

class Model:
    """A system of ODEs x' = f(x, p) with named variables and parameters, compiled once."""

    def __init__(
        self,
        equations: Mapping[str, str],
        parameters: Mapping[str, float] | None = None,
        *,
        derived: Mapping[str, str] | None = None,
        start: Mapping[str, float] | None = None,
        name: str = "model",
        description: str | None = None,
    ) -> None:
        """A model from text equations, one per state variable, in the variables' order."""

    @staticmethod
    def from_toml(path_or_text: str) -> Model:
        """A model from a model file (path) or model-file text."""

    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def variables(self) -> list[str]: ...
    @property
    def parameters(self) -> dict[str, float]:
        """Parameter names with their default values, in order."""
    @property
    def derived(self) -> list[str]: ...
    @property
    def start(self) -> dict[str, float]:
        """The default start guess of the state."""
    def rhs(self, x: Sequence[float], *, set: Mapping[str, float] | None = None) -> list[float]:
        """f(x, p) at the defaults with `set` applied."""

class SpecialPoint:
    """A located special point: label, kind, parameter, values, normal-form coefficients."""

    @property
    def label(self) -> str: ...
    @property
    def kind(self) -> str:
        """LP, H, BP, NSE, CP, BT, ZH, GH, HH, LPC, PD or NS."""
    @property
    def index(self) -> int: ...
    @property
    def parameter(self) -> float: ...
    @property
    def parameters(self) -> dict[str, float]: ...
    @property
    def x(self) -> dict[str, float]: ...
    @property
    def derived(self) -> dict[str, float]: ...
    @property
    def normal_form(self) -> dict[str, float]:
        """`a` at a fold, `l1` at a Hopf point, ... (Kuznetsov's normalisation)."""
    @property
    def frequency(self) -> float | None: ...
    @property
    def period(self) -> float | None: ...
    @property
    def residual(self) -> float: ...
    @property
    def eigenvalues(self) -> npt.NDArray[np.complex128]: ...
    @property
    def multipliers(self) -> npt.NDArray[np.complex128]: ...
    def __getitem__(self, name: str) -> float: ...

class Branch:
    """The points of a run in order, its special points and why it stopped."""

    def __getitem__(self, name: str) -> npt.NDArray[np.float64]:
        """A variable, derived quantity, `period` or parameter over the points."""
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def problem(self) -> str: ...
    @property
    def model(self) -> Model | None: ...
    @property
    def variables(self) -> list[str]: ...
    @property
    def derived(self) -> list[str]: ...
    @property
    def parameters(self) -> dict[str, float]: ...
    @property
    def continuation_parameter(self) -> str: ...
    @property
    def continuation_parameters(self) -> list[str] | None: ...
    @property
    def parameter(self) -> npt.NDArray[np.float64]: ...
    @property
    def stable(self) -> npt.NDArray[np.bool_]: ...
    @property
    def unstable(self) -> npt.NDArray[np.int64]: ...
    @property
    def eigenvalues(self) -> npt.NDArray[np.complex128]: ...
    @property
    def multipliers(self) -> npt.NDArray[np.complex128]: ...
    @property
    def special_points(self) -> list[SpecialPoint]: ...
    def special_point(self, label: str) -> SpecialPoint: ...
    @property
    def termination(self) -> str: ...
    @property
    def steps(self) -> int: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    def to_json(self, path: str | PathLike[str] | None = None) -> str | None:
        """The branch file text, or with `path` the file itself (the CLI's bytes)."""
    def to_pandas(self) -> Any:
        """A pandas DataFrame (needs pandas)."""
    def plot(
        self, x: str | None = None, y: str | None = None, ax: Any = None, **style: Any
    ) -> Any:
        """Draws y against x with matplotlib; returns the axes."""

def problem(name: str) -> Model:
    """The built-in problem called `name`."""

def problems() -> list[str]:
    """The names of the built-in problems."""

def load(path: str | PathLike[str], *, model: Model | None = None) -> Branch:
    """Reads a branch file."""

def loads(text: str, model: Model | None = None) -> Branch:
    """A branch from branch-file text."""

def continuation(
    source: Model | Branch,
    param: str,
    *,
    min: float | None = None,
    max: float | None = None,
    direction: Direction = "forward",
    set: Mapping[str, float] | None = None,
    start: Mapping[str, float] | None = None,
    ds: float | None = None,
    ds_max: float | None = None,
    ds_min: float | None = None,
    max_steps: int | None = None,
    tolerance: float | None = None,
    residual_tolerance: float | None = None,
    outputs: Mapping[str, float | Sequence[float]] | None = None,
    stop_at: str | Sequence[str] | None = None,
    at: str | None = None,
    model: Model | None = None,
    param2: str | None = None,
    min2: float | None = None,
    max2: float | None = None,
    cycles: bool = False,
    ntst: int | None = None,
    ncol: int | None = None,
    max_period: float | None = None,
    profile_every: int | None = None,
    period_weight: float | None = None,
    parameter_weight: float | None = None,
) -> Branch:
    """A branch of equilibria, or from a special point (`at=`) of a branch: fold or Hopf
    curve (`param2=`), branch switching (BP), cycles (`cycles=True`). `outputs=` records
    `UZ` points at values of a continuation parameter (`--at`), `stop_at=` ends each
    direction at a special point such as `"LP2"` (`--stop-at`)."""

def family(
    model: Model,
    param: str,
    member: str,
    values: Sequence[float],
    *,
    min: float | None = None,
    max: float | None = None,
    direction: Direction = "forward",
    set: Mapping[str, float] | None = None,
    start: Mapping[str, float] | None = None,
    ds: float | None = None,
    ds_max: float | None = None,
    ds_min: float | None = None,
    max_steps: int | None = None,
    tolerance: float | None = None,
    residual_tolerance: float | None = None,
) -> list[Branch]:
    """One branch per value of parameter `member`, traced in parallel."""

def explore(
    model: Model,
    param: str,
    *,
    min: float,
    max: float,
    set: Mapping[str, float] | None = None,
    start: Mapping[str, float] | None = None,
    box: Mapping[str, tuple[float, float]] | None = None,
    scale: float = 1.0,
    samples: int = 20,
    guesses: int = 40,
    seed: int = 1,
    merge_tolerance: float = 0.1,
    free_newton: bool = True,
    batch: int = 2,
    threads: int | None = None,
    ds: float | None = None,
    ds_max: float | None = None,
    ds_min: float | None = None,
    max_steps: int | None = None,
    tolerance: float | None = None,
    residual_tolerance: float | None = None,
) -> list[Branch]:
    """Every branch of equilibria in [min, max], isolas included."""
