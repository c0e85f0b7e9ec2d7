"""Shared fixtures: the repository root, the fixture demonstrations and the `forcegen`
command-line binary the results are compared with (built with cargo unless
FORCEGEN_CLI names one)."""

import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def fixtures() -> pathlib.Path:
    return FIXTURES


@pytest.fixture(scope="session")
def cli() -> str:
    """The path of the `forcegen` binary."""
    given = os.environ.get("FORCEGEN_CLI")
    if given:
        assert os.access(given, os.X_OK), f"FORCEGEN_CLI={given} is not an executable"
        return given
    cargo = shutil.which("cargo")
    assert cargo, "cargo is needed to build the forcegen CLI (or set FORCEGEN_CLI)"
    subprocess.run([cargo, "build", "-q", "-p", "forcegen-cli"], cwd=ROOT, check=True)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return str(target / "debug" / "forcegen")


def run_cli(cli: str, *args, cwd=None) -> str:
    """Runs the CLI; fails the test with its stderr when it fails."""
    out = subprocess.run([cli, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert out.returncode == 0, f"forcegen {' '.join(map(str, args))}: {out.stderr}"
    return out.stdout


def write_csv(path, header, columns) -> None:
    """A CSV whose numbers read back bit for bit (17 significant digits)."""
    data = np.column_stack(columns)
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")


def read_csv(path):
    """A CSV with a header as (header, float64 array of rows)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


@pytest.fixture(scope="session")
def local_ray():
    """A local Ray head bound to 127.0.0.1 with two CPUs, shut down after the session;
    the test is skipped where Ray is not installed."""
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install './python[ray]')")
    ray.init(
        num_cpus=2,
        _node_ip_address="127.0.0.1",
        include_dashboard=False,
        object_store_memory=100 * 1024 * 1024,
        log_to_driver=False,
    )
    yield ray
    ray.shutdown()
