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


def test_star_import_of_the_stub_is_the_modules_all(tmp_path, monkeypatch):
    # The package's stub has no `__all__` (stubtest's check of it is allowlisted): what a type
    # checker takes from `from forcegen import *` is every public name the stub defines or
    # re-exports, and those must be the module's `__all__`, as stubtest checks for a stub
    # that has one. mypy's own analysis of the stub says which names those are.
    from mypy import build
    from mypy.modulefinder import BuildSource
    from mypy.options import Options

    import forcegen

    monkeypatch.chdir(tmp_path)
    options = Options()
    options.cache_dir = str(tmp_path / "mypy-cache")
    options.ignore_missing_imports = True
    result = build.build([BuildSource(None, "forcegen")], options)
    names = result.files["forcegen"].names
    exported = {n for n, node in names.items() if node.module_public and not n.startswith("_")}
    assert "__all__" not in names
    assert exported == set(forcegen.__all__), (
        sorted(exported - set(forcegen.__all__)),
        sorted(set(forcegen.__all__) - exported),
    )


# The estimators' keyword arguments in the stubs are generated from the library's parameter
# tables (`cls._native.params()`, as the estimators' own signatures): each block between
# these markers is what `render` gives. They are keyword-only at run time, so the stubs
# declare each once, as a field with a default (`name: type = ...`) of a class that
# `typing.dataclass_transform(kw_only_default=True)` makes type checkers give an `__init__`
# of keyword-only arguments, its own fields and its bases' (decision 0091). The keys that
# LWPR and RFWR share (same name and kind) are fields of `_Incremental`.
# `FORCEGEN_WRITE_STUBS=1 pytest python/tests/test_stubs.py` rewrites stale blocks (then
# review and commit the diff).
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


def rows(cls):
    """The (name, annotation) of each keyword argument of the estimator class `cls`."""
    return [(s["name"], STUB_TYPES[s["kind"]]) for s in cls._native.params()]


def render(forcegen):
    """The generated block of every class of the stub that has one, by class name."""
    lwpr, rfwr = rows(forcegen.LWPR), rows(forcegen.RFWR)
    shared = [r for r in lwpr if r in rfwr]

    def fields(rows):
        return "".join(f"    {name}: {kind} = ...\n" for name, kind in rows)

    return {
        "LWR": fields(rows(forcegen.LWR)),
        "_Incremental": fields(shared),
        "LWPR": fields(r for r in lwpr if r not in shared),
        "RFWR": fields(r for r in rfwr if r not in shared),
    }


def blocks(text, names):
    """The generated block of each class in `names`: {name: (start, end)} offsets."""
    out = {}
    for name in names:
        at = text.index(f"\nclass {name}(")
        start = text.index(BEGIN, at) + len(BEGIN)
        out[name] = (start, text.index(END, start))
    return out


def test_stub_keyword_arguments_are_the_parameter_tables():
    import os

    import forcegen

    text = STUB.read_text(encoding="utf-8")
    want = render(forcegen)
    stale = []
    for name, (start, end) in sorted(blocks(text, want).items(), key=lambda b: -b[1][0]):
        if text[start:end] != want[name]:
            stale.append(name)
            text = text[:start] + want[name] + text[end:]
    if stale and os.environ.get("FORCEGEN_WRITE_STUBS") == "1":
        STUB.write_text(text, encoding="utf-8")
    assert not stale, (
        f"the keyword arguments of {', '.join(sorted(stale))} in {STUB.name} are not the "
        "parameter tables'; FORCEGEN_WRITE_STUBS=1 pytest python/tests/test_stubs.py rewrites them"
    )


def test_render_fails_on_a_stale_block():
    # The check above can fail: a block with a renamed argument is not the table's.
    import forcegen

    text = STUB.read_text(encoding="utf-8")
    want = render(forcegen)["RFWR"]
    start, end = blocks(text, ["RFWR"])["RFWR"]
    assert text[start:end] == want
    assert "init_p" in want
    assert text[start:end].replace("init_p", "init_q") != want


def test_the_shared_fields_are_both_incremental_learners():
    # `_Incremental` holds what LWPR and RFWR both take, each learner the rest of its table.
    import forcegen

    want = render(forcegen)
    shared = set(want["_Incremental"].splitlines())
    assert "    epochs: int = ..." in shared and "    cutoff: float = ..." in shared
    for cls in ("LWPR", "RFWR"):
        own = set(want[cls].splitlines())
        table = {f"    {name}: {kind} = ..." for name, kind in rows(getattr(forcegen, cls))}
        assert shared | own == table and not shared & own
