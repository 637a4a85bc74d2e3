"""A parameter study on a Dask LocalCluster gives the same branches as the in-process
family."""

from __future__ import annotations

import pytest

import bifurcar
from bifurcar.distributed import grid_points, sweep

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        yield client


def test_grid_points_vary_the_last_name_fastest():
    assert grid_points({"a": [1, 2], "b": [3, 4]}) == [
        {"a": 1, "b": 3}, {"a": 1, "b": 4}, {"a": 2, "b": 3}, {"a": 2, "b": 4},
    ]


def test_a_two_parameter_grid_on_dask_equals_in_process_families(client):
    model = bifurcar.problem("duffing")
    ks, mus = [0.2, 0.3, 0.4], [0.1, 0.15]
    on_dask = sweep(client, model, "sigma", {"mu": mus, "k": ks}, min=-1, max=3)
    assert list(on_dask) == [(mu, k) for mu in mus for k in ks]
    for mu in mus:
        family = bifurcar.family(model, "sigma", "k", ks, min=-1, max=3, set={"mu": mu})
        for k, branch in zip(ks, family):
            assert on_dask[(mu, k)].to_json() == branch.to_json()
            assert on_dask[(mu, k)].model is not None


def test_models_from_equations_and_explore_runs_travel_to_workers(client):
    model = bifurcar.Model(equations={"x": "mu*x - x^3 + d"}, parameters={"mu": 0.0, "d": 0.0})
    results = sweep(client, model, "mu", {"d": [0.0, 0.05]}, explore=True, min=-1, max=1)
    for (d,), curves in results.items():
        here = bifurcar.explore(model, "mu", min=-1, max=1, set={"d": d})
        assert [c.to_json() for c in curves] == [c.to_json() for c in here]


def test_errors_on_workers_are_raised_here(client):
    with pytest.raises(bifurcar.InputError, match="has no parameter 'nope'"):
        sweep(client, bifurcar.problem("duffing"), "nope", {"k": [0.2]})
    with pytest.raises(ValueError, match="is the continuation parameter"):
        sweep(client, bifurcar.problem("duffing"), "sigma", {"sigma": [0.2]})
