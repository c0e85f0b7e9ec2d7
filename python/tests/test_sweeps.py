"""Sweeps: the claims map on this process's threads and as Ray tasks give the same bytes.

The Ray tests start a local Ray head bound to 127.0.0.1 with two CPUs and shut it down
after; they are skipped where Ray is not installed (``pip install './python[ray]'``)."""

import pickle

import pytest

import forcegen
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


@pytest.fixture(scope="module")
def local_ray():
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


def test_the_map_on_ray_is_the_local_map_byte_for_byte(local_ray, tmp_path):
    forcegen.claims_map(tmp_path / "local", **SMALL, git_commit="c", rustc="r")
    forcegen.claims_map(tmp_path / "ray", **SMALL, backend="ray", git_commit="c", rustc="r")
    assert read_all(tmp_path / "ray") == read_all(tmp_path / "local")
