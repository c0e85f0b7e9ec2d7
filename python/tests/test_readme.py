"""The README's Python example runs as written, so it cannot drift from the API."""

import contextlib
import io
import shutil

from conftest import ROOT


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## From Python\n", 1)[1]
    return section.split("```python\n", 1)[1].split("```", 1)[0]


def test_readme_example_runs(tmp_path, monkeypatch):
    shutil.copytree(ROOT / "fixtures", tmp_path / "fixtures")
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(readme_example(), "README.md", "exec"), {"__name__": "__main__"})
    printed = out.getvalue()
    assert "first forces" in printed and "DTW" in printed
    assert (tmp_path / "gwdl.fgp").read_bytes()[:8] == b"FGPOLICY"
