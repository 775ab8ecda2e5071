"""Shared fixtures: a small simulated data set, the CLI binary and a model fitted by it."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

import aerofdi


def _cli() -> str:
    path = os.environ.get("AEROFDI_CLI")
    if not path:
        raise RuntimeError(
            "AEROFDI_CLI must name the aerofdi binary (run-tests.sh sets it): the tests compare "
            "the package with the command line"
        )
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs the `aerofdi` binary in a folder; fails the test on a non-zero exit."""

    def run(cwd: Path, *args: str) -> str:
        done = subprocess.run(
            [_cli(), *args], cwd=cwd, capture_output=True, text=True, check=False
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


@pytest.fixture(scope="session")
def data(tmp_path_factory):
    """4 short simulated flights (2 training, 2 validation) and their configuration."""
    root = tmp_path_factory.mktemp("sim")
    dataset = aerofdi.simulate(root / "data", seed=3, flights=4, train=2, duration_scale=0.12)
    return root, dataset


@pytest.fixture(scope="session")
def cli_model(data, cli):
    """The model `aerofdi fit` writes on the data set (paths relative to the data's folder)."""
    root, dataset = data
    rel = lambda p: os.path.relpath(p, root)  # noqa: E731
    cli(
        root, "fit", "--config", rel(dataset["config"]),
        "--train", *map(rel, dataset["train"]),
        "--validate", *map(rel, dataset["validate"]),
        "--out", "m.json",
    )
    return root / "m.json"


@pytest.fixture(scope="session")
def faulty(data, cli_model, cli):
    """The first validation flight with a +2 deg step on alpha from its middle, by the CLI."""
    root, dataset = data
    flight = Path(dataset["validate"][0])
    import pandas as pd

    times = pd.read_csv(flight, usecols=["time_s"])["time_s"]
    at = float(times.iloc[len(times) // 2])
    cli(
        root, "inject", "--input", str(flight), "--output", "faulty.csv", "--sensor", "alpha",
        "--amplitude", "2", "--at", str(at),
    )
    return root / "faulty.csv", at


def pytest_report_header(config):
    return f"aerofdi {aerofdi.__version__}, CLI {os.environ.get('AEROFDI_CLI')}"


