"""Sweeps on this machine's threads or on a Ray cluster: the claims map (every plant
configuration × demonstration set) and, in :func:`forcegen.tune`, a candidate grid.

Every task is a pure function of its plan and its index, computed by the Rust library, and
its result comes back as versioned bytes; the merge is the Rust library's too. So a sweep
run on Ray gives exactly the bytes the local run gives, whatever order its tasks finish in.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, List, Optional, Sequence, Union

# The native module, which has no stub of its own (mypy sees it as Any).
import forcegen._forcegen as _forcegen

BACKENDS = ("local", "ray")


def _check_backend(backend: str) -> None:
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")


def _ray() -> Any:
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "backend='ray' needs Ray: pip install 'forcegen[ray]' (or pip install ray)"
        ) from e
    if not ray.is_initialized():
        # A local Ray instance, as ray.init() gives; call ray.init(address=...) first to
        # use a cluster.
        ray.init()
    return ray


def ray_map(function: Callable[..., bytes], shared: Any, args: Sequence[tuple]) -> List[bytes]:
    """``[function(shared, *a) for a in args]`` as Ray tasks, results in ``args``' order.

    ``shared`` goes into Ray's object store once and every task reads it from there."""
    ray = _ray()
    task = ray.remote(function)
    ref = ray.put(shared)
    return list(ray.get([task.remote(ref, *a) for a in args]))


def _score_point(tasks: Any, i: int) -> bytes:
    return tasks.score_point(i)


def _run_cell(tasks: Any, configuration: str, set_index: int) -> bytes:
    return tasks.run_cell(configuration, set_index)


def _align_fold(tasks: Any, i: int) -> bytes:
    return tasks.align_fold(i)


def _score_candidate(shared: Any, c: int) -> bytes:
    tasks, folds = shared
    return tasks.score_candidate(folds, c)


def _grid_text(key: str, values: Any) -> str:
    if isinstance(values, str) or not hasattr(values, "__iter__"):
        raise _forcegen.InvalidInput(f"grid[{key!r}] must be a list of values, got {values!r}")
    return ",".join(str(v) for v in values)


def tune(
    demos: Sequence[Any],
    method: str = "lwr",
    *,
    grid: Optional["dict[str, Sequence[Any]]"] = None,
    reference: Union[int, str] = "medoid",
    aligned: bool = False,
    derivatives: str = "recompute",
    band: Optional[int] = None,
    backend: str = "local",
    **options: Any,
) -> "dict[str, Any]":
    """A method's hyperparameters by leave-one-demonstration-out validation, as
    ``forcegen tune --json``; returns its report as a dict.

    Each demonstration is held out in turn; for every candidate of the grid the method is
    fitted on the others (prepared and aligned as :func:`forcegen.fit_policy` prepares
    them; a held-out reference becomes the medoid of the rest) and the force it predicts
    along the held-out demonstration's motion is scored against the force recorded there
    (RMSE per axis, N). The candidate with the lowest mean RMSE is chosen.

    Parameters
    ----------
    demos:
        Three or more demonstrations (each fit needs two); a ``plant.Recording`` is taken
        as its measured demonstration.
    method:
        ``"lwr"``, ``"dlwr"`` or ``"lwpr"`` (``"lr"`` and ``"gwdl"`` have nothing to tune).
    grid:
        Lists in place of the documented ones, e.g. ``{"bandwidth": [0.5, 1, 2]}``. The
        documented grids: ``fields`` {15, 30, 60} × ``bandwidth`` {0.25, 0.5, 1, 2, 4} ×
        ``ridge`` {1e-6, 1e-3} (LWR, DLWR); ``epochs`` {5, 10, 20} × ``cutoff`` {0, 0.001}
        × ``init_d`` {1.5625, 6.25, 25, 100} (LWPR).
    reference, aligned, derivatives, band:
        As in :func:`forcegen.fit_policy`.
    backend:
        ``"local"``: the candidates run on this process's threads (the GIL is released).
        ``"ray"``: each fold's alignment, then each candidate, is a Ray task; with no Ray
        instance running, ``ray.init()`` starts a local one, so call
        ``ray.init(address=...)`` first to use a cluster. Both give the same report.
    options:
        Options held fixed for every candidate (``fit_policy``'s), taken off the grid; a
        key that is also in ``grid`` raises :class:`InvalidInput`.

    Returns
    -------
    dict
        ``axes``, ``demonstrations``, ``candidates`` (each with ``method``, ``rmse`` per
        fold and axis, ``mean_rmse``, ``score`` and ``failure``; a candidate that cannot be
        fitted has a ``failure`` and no score) and ``best``, the chosen candidate's index.
    """
    text = _tune_text(demos, method, grid, reference, aligned, derivatives, band, backend, options)
    return json.loads(text)


def _tune_text(
    demos: Sequence[Any],
    method: str,
    grid: Optional["dict[str, Sequence[Any]]"],
    reference: Union[int, str],
    aligned: bool,
    derivatives: str,
    band: Optional[int],
    backend: str,
    options: "dict[str, Any]",
) -> str:
    """The report of :func:`tune` as the JSON text ``forcegen tune --json`` prints."""
    from ._options import _demonstrations, _option_text

    _check_backend(backend)
    demos = _demonstrations(demos)
    pairs = [(k, _option_text(k, v)) for k, v in options.items()]
    varied = [(k, _grid_text(k, v)) for k, v in (grid or {}).items()]
    tasks = _forcegen.TuneTasks(
        demos, method, reference, aligned, derivatives, band, pairs, varied
    )
    if backend == "local":
        return str(tasks.run_local())
    folds = ray_map(_align_fold, tasks, [(i,) for i in range(tasks.fold_tasks())])
    scores = ray_map(
        _score_candidate, (tasks, folds), [(c,) for c in range(tasks.candidate_tasks())]
    )
    return str(tasks.assemble(folds, scores))


def claims_map(
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    sets: int = 5,
    presets: Optional[Sequence[str]] = None,
    configurations: Optional[Sequence["dict[str, Any]"]] = None,
    search: bool = True,
    backend: str = "local",
    git_commit: Optional[str] = None,
    rustc: Optional[str] = None,
) -> "dict[str, Any]":
    """The paper's Table 1 and every claim over a family of plants, and the plant nearest
    the paper's table, as ``cargo xtask claims-map``; returns ``map.json`` as a dict.

    Parameters
    ----------
    out:
        A folder to write ``map.json``, ``map.md``, ``map.svg`` and ``methods.svg`` into
        (nothing is written without it).
    sets:
        Demonstration sets per configuration, K (set j uses seeds 20150 + 100·j + index).
    presets:
        Preset names (default: every preset), mapped in this order.
    configurations:
        More plant configurations, mapped after the presets: dicts in ``map.json``'s
        ``params`` form, unnamed fields the defaults (``--configs`` of the xtask).
    search:
        Run the paper-nearest search (its winner is mapped as ``paper-nearest``).
    backend:
        ``"local"``: the tasks run on this process's threads (the GIL is released).
        ``"ray"``: each search point and each configuration × set is a Ray task; with no
        Ray instance running, ``ray.init()`` starts a local one, so call
        ``ray.init(address=...)`` first to use a cluster. Both give the same bytes.
    git_commit, rustc:
        The provenance ``map.json`` records (default: the commit and compiler this module
        was built from, which is what the xtask records when run from the same checkout).
    """
    _check_backend(backend)
    if sets < 1:
        raise ValueError(f"sets must be at least 1, got {sets}")
    extra = None if configurations is None else json.dumps(list(configurations))
    tasks = _forcegen.MapTasks(None if presets is None else list(presets), extra, sets, search)
    commit = _forcegen.BUILD_COMMIT if git_commit is None else git_commit
    compiler = _forcegen.BUILD_RUSTC if rustc is None else rustc
    if backend == "local":
        files = tasks.run_local(commit, compiler)
    else:
        scores = ray_map(_score_point, tasks, [(i,) for i in range(tasks.point_tasks())])
        configs = tasks.configurations(scores)
        cells = ray_map(
            _run_cell, tasks, [(configs[c], s) for c, s in tasks.cell_tasks(len(configs))]
        )
        files = tasks.assemble(scores, cells, commit, compiler)
    if out is not None:
        _forcegen.write_files(os.fspath(out), sorted(files.items()))
    return json.loads(files["map.json"])
