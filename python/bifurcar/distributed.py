"""Parameter studies on a Dask cluster: one run per point of a grid of parameter values,
mapped over the workers of a `dask.distributed.Client`. Dask is not a dependency of
bifurcar: pass a client of your own (a `LocalCluster`, or a scheduler of a real cluster).

Models and branches travel between processes by pickling (a model is compiled again on
the worker from its source; a branch travels as its branch-file text), so every run gives
on a worker exactly the branch it gives in-process.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from . import _bifurcar
from ._bifurcar import Branch, Model


def _run(model: Model, param: str, values: dict[str, float], use_explore: bool, options: dict[str, Any]):
    """One run of the study on a worker: `values` set on top of `options['set']`."""
    options = dict(options)
    options["set"] = {**options.get("set", {}), **values}
    run = _bifurcar.explore if use_explore else _bifurcar.continuation
    return run(model, param, **options)


def grid_points(grid: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """Every combination of the grid's values, the last name varying fastest."""
    names = list(grid)
    return [dict(zip(names, values)) for values in itertools.product(*(grid[n] for n in names))]


def sweep(
    client: Any,
    model: Model,
    param: str,
    grid: Mapping[str, Sequence[float]],
    *,
    explore: bool = False,
    **options: Any,
) -> dict[tuple[float, ...], Branch | list[Branch]]:
    """Continues `model` in `param` once per point of `grid` (`{"k": [...], "mu": [...]}`:
    every combination), each run a Dask task on `client`'s cluster; with `explore=True`
    each task is `bifurcar.explore` (then `min` and `max` are needed). `options` are the
    keyword arguments of `bifurcar.continuation` (or `bifurcar.explore`).

    Returns the results keyed by the tuple of grid values, in grid order. A run that
    cannot start raises its exception here, as the same call would in-process.
    """
    for name in grid:
        if name == param:
            raise ValueError(f"the grid parameter {name} is the continuation parameter")
        if name in options.get("set", {}):
            raise ValueError(f"{name} is both in the grid and in set=; use one of them")
    points = grid_points(grid)
    model_future = client.scatter(model, broadcast=True)
    futures = [
        client.submit(_run, model_future, param, values, explore, options, pure=False)
        for values in points
    ]
    results = client.gather(futures)
    return {tuple(values.values()): result for values, result in zip(points, results)}
