"""The README's Python example runs as written, so it cannot drift from the API."""

import contextlib
import importlib.util
import io
import shutil

import pytest

from conftest import ROOT


def readme_examples() -> "list[str]":
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    return [block.split("```", 1)[0] for block in section.split("```python\n")[1:]]


def readme_example() -> str:
    return readme_examples()[0]


def run_examples(tmp_path, monkeypatch, *examples: str) -> "tuple[dict, str]":
    """Runs README examples one after the other in one scope, in a folder holding a copy
    of the fixtures; returns the scope and what they printed."""
    shutil.copytree(ROOT / "fixtures", tmp_path / "fixtures")
    monkeypatch.chdir(tmp_path)
    scope = {"__name__": "__main__"}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for example in examples:
            exec(compile(example, "README.md", "exec"), scope)
    return scope, out.getvalue()


def test_readme_example_runs(tmp_path, monkeypatch):
    _, printed = run_examples(tmp_path, monkeypatch, readme_example())
    assert "first forces" in printed and "DTW" in printed
    assert (tmp_path / "gwdl.fgp").read_bytes()[:8] == b"FGPOLICY"


@pytest.mark.skipif(importlib.util.find_spec("sklearn") is None, reason="scikit-learn is not installed")
def test_readme_scikit_learn_example_runs(tmp_path, monkeypatch):
    first, second, _ = readme_examples()
    scope, printed = run_examples(tmp_path, monkeypatch, first, second)
    assert "R² per fold" in printed
    assert scope["rfwr"].n_updates_ == 300 and scope["rfwr"].score(scope["X"], scope["y"]) > 0.9


def test_readme_ray_example_runs(local_ray, tmp_path, monkeypatch):
    first, _, ray_example = readme_examples()
    scope, printed = run_examples(tmp_path, monkeypatch, first, ray_example)
    assert "chosen: {'Lwr'" in printed and "claims held:" in printed
    assert len(scope["report"]["candidates"]) == 3
    assert scope["small"]["configurations"][0]["name"] == "default"
