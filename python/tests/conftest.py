"""Shared fixtures: the repository, the command-line binary, and the comparison of a
branch from Python with the CLI's branch file for the same run."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import bifurcar

REPO = Path(__file__).resolve().parents[2]
MODELS = REPO / "problems" / "models"
TOLERANCE = 1e-12


def cli_path() -> Path:
    """The `bifurcar` binary: $BIFURCAR_CLI, else the workspace's debug build."""
    path = Path(os.environ.get("BIFURCAR_CLI", REPO / "target" / "debug" / "bifurcar"))
    if not path.is_file():
        raise RuntimeError(
            f"the CLI binary {path} does not exist: run `cargo build` in {REPO} or set BIFURCAR_CLI"
        )
    return path


@pytest.fixture
def cli(tmp_path):
    """Runs the CLI with arguments; returns the completed process (fails on error)."""

    def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        done = subprocess.run(
            [str(cli_path()), *map(str, args)],
            capture_output=True,
            text=True,
            cwd=tmp_path,
        )
        if check and done.returncode != 0:
            raise AssertionError(f"bifurcar {' '.join(map(str, args))} failed:\n{done.stderr}")
        return done

    return run


def cli_error(done: subprocess.CompletedProcess) -> str:
    """The CLI's error message without the `error: ` prefix."""
    assert done.returncode != 0, done.stderr
    line = done.stderr.strip().splitlines()[-1]
    assert line.startswith("error: "), done.stderr
    return line[len("error: ") :]


def close(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(
        np.all(np.abs(a - b) <= TOLERANCE * np.maximum(1.0, np.abs(b)))
    )


def assert_same_branch(branch: bifurcar.Branch, cli_file: Path, tmp_path: Path) -> None:
    """Every point and special point of `branch` equals the CLI file's to 1e-12, and the
    file `branch.to_json` writes is byte-identical to the CLI's."""
    expected = json.loads(Path(cli_file).read_text())
    got = json.loads(branch.to_json())
    assert len(got["points"]) == len(expected["points"])
    for p, q in zip(got["points"], expected["points"]):
        for field in ("parameter", "x", "eigenvalues", "multipliers", "period"):
            if field in q:
                assert close(p[field], q[field]), (field, p["index"])
        assert p["stable"] == q["stable"] and p["unstable"] == q["unstable"]
        for field in ("derived", "parameters"):
            a, b = p.get(field) or {}, q.get(field) or {}
            assert list(a) == list(b) and close(list(a.values()), list(b.values())), field
    assert [s["label"] for s in got["special_points"]] == [
        s["label"] for s in expected["special_points"]
    ]
    for s, t in zip(got["special_points"], expected["special_points"]):
        for field in ("parameter", "x", "eigenvalues", "frequency", "period"):
            if field in t:
                assert close(s[field], t[field]), (field, s["label"])
        for field in ("normal_form", "parameters", "derived"):
            a, b = s.get(field) or {}, t.get(field) or {}
            assert list(a) == list(b) and close(list(a.values()), list(b.values())), field
    assert got["termination"] == expected["termination"]
    # The numpy view agrees with the file too.
    for name in branch.variables:
        i = expected["variables"].index(name)
        assert close(branch[name], [p["x"][i] for p in expected["points"]])
    assert list(branch.stable) == [p["stable"] for p in expected["points"]]
    written = tmp_path / "from-python.json"
    branch.to_json(written)
    assert written.read_bytes() == Path(cli_file).read_bytes()
