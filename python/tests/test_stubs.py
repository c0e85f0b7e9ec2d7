"""The type stubs (`forcegen/__init__.pyi`, `forcegen/_regressors.pyi`,
`forcegen/plant.pyi`) are true to the module: mypy's stubtest compares every name,
signature and default with the installed package; the estimators' keyword arguments in
the stubs are the parameter tables'.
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


# The estimators' keyword arguments in the stubs are generated from the library's parameter
# tables (`cls._native.params()`, as the estimators' own signatures): each block between
# these markers is what `render` gives. `FORCEGEN_WRITE_STUBS=1 pytest
# python/tests/test_stubs.py` rewrites stale blocks (then review and commit the diff).
STUB = PYTHON / "python" / "forcegen" / "_regressors.pyi"
BEGIN = "    # Keyword arguments: generated from the parameter table by python/tests/test_stubs.py.\n"
END = "    # End of the generated keyword arguments.\n"
STUB_TYPES = {
    "real": "float",
    "count": "int",
    "flag": "bool",
    "reals": "Optional[Union[float, Sequence[float]]]",
    "array": "Optional[_F64]",
}


def render(cls):
    specs = cls._native.params()
    rows = [(s["name"], STUB_TYPES[s["kind"]]) for s in specs]
    attributes = "".join(f"    {name}: {kind}\n" for name, kind in rows)
    arguments = "".join(f"        {name}: {kind} = ...,\n" for name, kind in rows)
    return attributes + "    def __init__(\n        self,\n" + arguments + "    ) -> None: ...\n"


def blocks(text):
    """The generated block of each estimator class: {name: (start, end)} offsets."""
    out = {}
    for cls in ("LWR", "LWPR", "RFWR"):
        at = text.index(f"\nclass {cls}(")
        start = text.index(BEGIN, at) + len(BEGIN)
        out[cls] = (start, text.index(END, start))
    return out


def test_stub_keyword_arguments_are_the_parameter_tables():
    import os

    import forcegen

    text = STUB.read_text(encoding="utf-8")
    stale = []
    for name, (start, end) in sorted(blocks(text).items(), key=lambda b: -b[1][0]):
        want = render(getattr(forcegen, name))
        if text[start:end] != want:
            stale.append(name)
            text = text[:start] + want + text[end:]
    if stale and os.environ.get("FORCEGEN_WRITE_STUBS") == "1":
        STUB.write_text(text, encoding="utf-8")
    assert not stale, (
        f"the keyword arguments of {', '.join(stale)} in {STUB.name} are not the parameter "
        "tables'; FORCEGEN_WRITE_STUBS=1 pytest python/tests/test_stubs.py rewrites them"
    )


def test_render_fails_on_a_stale_block():
    # The check above can fail: a block with a renamed argument is not the table's.
    import forcegen

    text = STUB.read_text(encoding="utf-8")
    start, end = blocks(text)["RFWR"]
    assert text[start:end] == render(forcegen.RFWR)
    assert text[start:end].replace("init_p", "init_q") != render(forcegen.RFWR)
