"""The type stubs (`forcegen/__init__.pyi`, `forcegen/plant.pyi`) are true to the module:
mypy's stubtest compares every name, signature and default with the installed package.
Skipped where mypy is not installed (`pip install mypy`)."""

import importlib.util
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("mypy.stubtest", reason="mypy is not installed")

PYTHON = pathlib.Path(__file__).resolve().parents[1]


def test_stubs_match_the_module(tmp_path):
    command = [
        sys.executable, "-m", "mypy.stubtest", "forcegen",
        "--mypy-config-file", str(PYTHON / "mypy-stubtest.ini"),
        "--allowlist", str(PYTHON / "stubtest-allowlist.txt"),
    ]
    if importlib.util.find_spec("sklearn") is None:
        # The allowlisted scikit-learn methods exist only with scikit-learn; elsewhere
        # stubtest would fail on the unused entries, which it otherwise reports.
        command.append("--ignore-unused-allowlist")
    out = subprocess.run(command, capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
