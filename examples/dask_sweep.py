"""A parameter study of the half-car (thesis Chapter 4) on a Dask cluster.

For every combination of road forcing F and front damping C1f, `bifurcar.explore` finds
every branch of the primary resonance in the detuning sigma, isolas included; each
combination is one Dask task. The script checks that the cluster gives exactly the
branches of the same runs in this process, and prints both wall times.

    python examples/dask_sweep.py                  # a LocalCluster of 2 worker processes
    python examples/dask_sweep.py tcp://host:8786  # an existing scheduler
"""

from __future__ import annotations

import sys
import time

from dask.distributed import Client, LocalCluster

import bifurcar
from bifurcar.distributed import grid_points, sweep

GRID = {"F": [0.006, 0.008, 0.010], "C1f": [10000.0, 12000.0]}
# One thread per run, so that the in-process loop and each Dask worker use one core.
OPTIONS = dict(min=-70.0, max=-45.0, ds=0.002, ds_max=0.01, threads=1)


def main() -> None:
    model = bifurcar.problem("halfcar-1to1")
    if len(sys.argv) > 1:
        client = Client(sys.argv[1])
    else:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    with client:
        client.run(lambda: bifurcar.problems())  # workers have imported bifurcar
        started = time.perf_counter()
        on_cluster = sweep(client, model, "sigma", GRID, explore=True, **OPTIONS)
        cluster_seconds = time.perf_counter() - started

    started = time.perf_counter()
    here = {
        tuple(values.values()): bifurcar.explore(model, "sigma", set=values, **OPTIONS)
        for values in grid_points(GRID)
    }
    local_seconds = time.perf_counter() - started

    for key, curves in here.items():
        remote = on_cluster[key]
        if [c.to_json() for c in curves] != [c.to_json() for c in remote]:
            raise SystemExit(f"F, C1f = {key}: the cluster's branches differ from the in-process ones")
        closed = sum("closed curve" in c.termination for c in curves)
        print(f"F={key[0]:<6} C1f={key[1]:<8}: {len(curves)} curves ({closed} closed), "
              f"{sum(len(c) for c in curves)} points")
    print(f"in-process: {local_seconds:.2f} s; on the cluster: "
          f"{cluster_seconds:.2f} s; speed-up {local_seconds / cluster_seconds:.2f}")


if __name__ == "__main__":
    main()
