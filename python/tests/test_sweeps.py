"""Sweeps: the claims map on this process's threads and as Ray tasks give the same bytes.

The Ray tests start a local Ray head bound to 127.0.0.1 with two CPUs and shut it down
after; they are skipped where Ray is not installed (``pip install './python[ray]'``)."""

import pickle

import pytest

import forcegen
from conftest import run_cli
from forcegen import _forcegen

# Two configurations, one set each, no search: a few seconds of work per backend.
SMALL = dict(sets=1, presets=["default", "near-newtonian"], search=False)


def read_all(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_local_map_writes_its_four_files_and_is_deterministic(tmp_path):
    first = forcegen.claims_map(tmp_path / "a", **SMALL, git_commit="c", rustc="r")
    forcegen.claims_map(tmp_path / "b", **SMALL, git_commit="c", rustc="r")
    a, b = read_all(tmp_path / "a"), read_all(tmp_path / "b")
    assert sorted(a) == ["map.json", "map.md", "map.svg", "methods.svg"]
    assert a == b
    assert first["schema"] == "forcegen-claims-map/1"
    assert [c["name"] for c in first["configurations"]] == ["default", "near-newtonian"]
    assert first["paper_nearest"] is None
    assert first["provenance"]["git_commit"] == "c"
    # The ORACLE row stays at rounding level.
    oracle = [c for c in first["cells"] if c["row"] == "ORACLE"]
    assert oracle and all(c["e_n"] < 1e-10 and c["e_p"] < 1e-10 for c in oracle)


def test_extra_configurations_follow_the_presets():
    extra = [{"name": "stiff", "device": {"stiffness": 20.0}}]
    tasks = _forcegen.MapTasks(["default"], __import__("json").dumps(extra), 1, False)
    assert tasks.point_tasks() == 0
    assert tasks.cell_tasks(2) == [(0, 0), (1, 0)]
    assert len(tasks.configurations([])) == 2


def test_bad_arguments_are_refused_with_their_reason():
    with pytest.raises(ValueError, match="backend"):
        forcegen.claims_map(backend="spark")
    with pytest.raises(ValueError, match="sets"):
        forcegen.claims_map(sets=0)
    with pytest.raises(forcegen.InvalidInput, match="no-such-medium"):
        forcegen.claims_map(presets=["no-such-medium"])
    with pytest.raises(forcegen.InvalidInput, match="two configurations"):
        forcegen.claims_map(presets=["default", "default"])
    tasks = _forcegen.MapTasks(["default"], None, 1, False)
    with pytest.raises(forcegen.InvalidInput, match="not a forcegen map task result"):
        tasks.assemble([], [b"junk"], "c", "r")
    with pytest.raises(forcegen.InvalidInput, match="the map has 1 tasks, 0 results were given"):
        tasks.assemble([], [], "c", "r")


def test_a_plan_pickles_as_its_arguments():
    tasks = _forcegen.MapTasks(["near-newtonian"], None, 2, True)
    back = pickle.loads(pickle.dumps(tasks))
    assert back.point_tasks() == tasks.point_tasks() > 0
    assert back.cell_tasks(1) == tasks.cell_tasks(1) == [(0, 0), (0, 1)]


def test_the_map_on_ray_is_the_local_map_byte_for_byte(local_ray, tmp_path):
    forcegen.claims_map(tmp_path / "local", **SMALL, git_commit="c", rustc="r")
    forcegen.claims_map(tmp_path / "ray", **SMALL, backend="ray", git_commit="c", rustc="r")
    assert read_all(tmp_path / "ray") == read_all(tmp_path / "local")


DEMOS = ["demo1.csv", "demo2.csv", "demo3.csv"]
# Two LWR candidates (σ = 0.5 and 2): every fold's alignment and four fits per fold.
GRID = {"bandwidth": [0.5, 2.0], "fields": [15], "ridge": [1e-6]}


@pytest.fixture(scope="module")
def demos(fixtures):
    return [forcegen.read_demonstration(fixtures / d) for d in DEMOS]


def test_local_tune_is_the_command_lines_report(demos, fixtures, cli):
    from forcegen._sweeps import _tune_text

    text = _tune_text(demos, "lwr", GRID, "medoid", False, "recompute", None, "local", {})
    grid_flags = [f"--grid={k}={','.join(map(str, v))}" for k, v in GRID.items()]
    printed = run_cli(
        cli, "tune", "--method", "lwr", *grid_flags, "--json", *[fixtures / d for d in DEMOS]
    )
    assert text == printed
    report = forcegen.tune(demos, "lwr", grid=GRID)
    assert report["demonstrations"] == 3 and len(report["candidates"]) == 2
    assert report["candidates"][report["best"]]["score"] == min(
        c["score"] for c in report["candidates"]
    )


def test_bad_tune_arguments_are_refused_with_their_reason(demos):
    with pytest.raises(ValueError, match="backend"):
        forcegen.tune(demos, "lwr", backend="spark")
    with pytest.raises(forcegen.InvalidInput, match="gwdl has no hyperparameters"):
        forcegen.tune(demos, "gwdl")
    with pytest.raises(forcegen.InvalidInput, match="lwr does not tune `epochs`"):
        forcegen.tune(demos, "lwr", grid={"epochs": [5, 10]})
    with pytest.raises(forcegen.InvalidInput, match="both an option and on the grid"):
        forcegen.tune(demos, "lwr", grid={"bandwidth": [1, 2]}, bandwidth=1)
    with pytest.raises(forcegen.InvalidInput, match="must be a list"):
        forcegen.tune(demos, "lwr", grid={"bandwidth": 1.0})
    with pytest.raises(forcegen.InvalidInput, match="at least 3|3 demonstrations"):
        forcegen.tune(demos[:2], "lwr", grid=GRID)
    grid = [(k, ",".join(map(str, v))) for k, v in GRID.items()]
    tasks = _forcegen.TuneTasks(demos, "lwr", "medoid", False, "recompute", None, [], grid)
    with pytest.raises(forcegen.InvalidInput, match="not the pickled bytes|tune fold"):
        tasks.assemble([b"junk"] * 3, [b"junk"] * 2)
    with pytest.raises(forcegen.InvalidInput, match="the grid has 2 candidates, 1 results"):
        tasks.assemble([], [b"x"])


def test_a_tune_plan_pickles_as_its_arguments(demos):
    tasks = _forcegen.TuneTasks(demos, "lwpr", 1, False, "recompute", None, [("epochs", "5")], [])
    back = pickle.loads(pickle.dumps(tasks))
    # epochs is held at 5: the documented grid's cutoff × init_d remain.
    assert back.candidate_tasks() == tasks.candidate_tasks() == 8
    assert back.fold_tasks() == 3


def test_the_tune_on_ray_is_the_local_tune_byte_for_byte(local_ray, demos):
    from forcegen._sweeps import _tune_text

    args = (demos, "lwr", GRID, "medoid", False, "recompute", None)
    assert _tune_text(*args, "ray", {}) == _tune_text(*args, "local", {})
