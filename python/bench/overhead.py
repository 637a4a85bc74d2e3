"""Call overhead of the Python package per branch: `bifurcar.continuation` on the Duffing
branch (sigma from -1 to 3) against the engine's `Equilibria` builder run from Rust in the
same extension on the calling thread (`_bench_engine`), both on the same compiled engine.
Both times include freeing the branch (the Python loop drops each result at once). The
Python call adds the argument conversion, the SIGINT handler it installs for the run's
duration (the run stays on the calling thread, Python's main one) and the Branch object
it returns.

    python python/bench/overhead.py [ROUNDS] [CALLS]

Prints the medians over ROUNDS rounds of CALLS calls each, and the ratio. Build the
extension with `maturin develop --release` (or install the release wheel) first.
"""

from __future__ import annotations

import statistics
import sys
import time

import bifurcar
from bifurcar import _bifurcar


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    calls = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    model = bifurcar.problem("duffing")
    points = len(bifurcar.continuation(model, "sigma", min=-1, max=3))
    rust, python = [], []
    for _ in range(rounds):
        # Alternate the two so that a change of the machine's load hits both alike.
        rust.append(statistics.median(_bifurcar._bench_engine(model, "sigma", -1.0, 3.0, calls)))
        times = []
        for _ in range(calls):
            started = time.perf_counter()
            bifurcar.continuation(model, "sigma", min=-1, max=3)
            times.append(time.perf_counter() - started)
        python.append(statistics.median(times))
    r, p = statistics.median(rust), statistics.median(python)
    print(f"Duffing branch, {points} points; {rounds} rounds x {calls} calls, medians:")
    print(f"  Rust API  Equilibria::run       {r * 1e6:9.1f} us per branch")
    print(f"  Python    bifurcar.continuation  {p * 1e6:9.1f} us per branch")
    print(f"  ratio {p / r:.3f} (overhead {100 * (p / r - 1):+.1f} %)")
    print(f"  per round, Python/Rust: {', '.join(f'{b / a:.3f}' for a, b in zip(rust, python))}")


if __name__ == "__main__":
    main()
