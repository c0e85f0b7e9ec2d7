"""forcegen: learn force-control policies from a few demonstrations of a constrained
motion task and generalize them to new motions (Koropouli, Hirche & Lee 2015: GWDL and
DLWR, with LR, LWR, LWPR and RFWR), with multidimensional DTW and a simulated admittance device
in plasticine.

Inputs are numpy ``float64`` arrays in C order whose rows are samples; they are read in
place. Errors are :class:`ForcegenError` (a ``ValueError``) subclasses carrying the Rust
library's message; failed file I/O raises ``OSError``.
"""

from __future__ import annotations

import os
import json
import tempfile
import warnings
from typing import Any, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _forcegen
from ._forcegen import (
    Demonstration,
    ForcegenError,
    InvalidInput,
    ModelFileError,
    NotFittedError,
    OutsideData,
    Policy,
    Trajectory,
    TooLarge,
    read_demonstration,
    read_trajectory,
)
from ._regressors import LWPR, LWR, RFWR, LinearRegression
from ._options import _demonstrations, _option_text
from ._sweeps import claims_map, tune
from . import plant

__version__: str = _forcegen.__version__

__all__ = [
    "DataWarning",
    "Demonstration",
    "ForceProfile",
    "ForcegenError",
    "InvalidInput",
    "LWPR",
    "LWR",
    "LinearRegression",
    "ModelFileError",
    "NotFittedError",
    "OutsideData",
    "Policy",
    "RFWR",
    "STATUS_CLAMPED",
    "STATUS_FAR",
    "STATUS_NO_SUPPORT",
    "STATUS_OUT_OF_RANGE",
    "StepOutput",
    "TooLarge",
    "Trajectory",
    "claims_map",
    "dtw",
    "fit_policy",
    "load_policy",
    "plant",
    "read_demonstration",
    "read_trajectory",
    "reproduce_table1",
    "tune",
]

#: Status bit: the query is farther than the distance threshold from the data (Eq. 9).
STATUS_FAR = 1
#: Status bit: the force was clamped to the policy's force limit.
STATUS_CLAMPED = 2
#: Status bit: no receptive field is active at the query (LWR, LWPR, DLWR's Δπ).
STATUS_NO_SUPPORT = 4
#: Status bit: an input lies outside its demonstrated range.
STATUS_OUT_OF_RANGE = 8


class DataWarning(UserWarning):
    """Valid but suspicious demonstrations (copies, no motion, constant forces, mixed
    sample rates), raised as a warning by :func:`fit_policy`."""


def dtw(
    a: np.ndarray,
    b: np.ndarray,
    *,
    band: Optional[int] = None,
    weights: Optional[np.ndarray] = None,
    path: bool = False,
    normalize: str = "none",
    max_cells: Optional[int] = None,
    max_path_bytes: Optional[int] = None,
) -> Union[float, "tuple[float, np.ndarray]"]:
    """Dependent multidimensional DTW distance between two series, as ``forcegen dtw``.

    ``a`` (n samples) and ``b`` (m samples) are 1-D arrays or 2-D arrays with one row per
    sample and one column per channel (the same number of columns). The local cost is
    ``sum_k w_k (a[i,k] - b[j,k])**2``, the step pattern symmetric1 (diagonal steps count
    once), and the distance is the square root of the accumulated cost: dtaidistance's
    ``dtw_ndim.distance`` and tslearn's ``dtw``.

    Parameters
    ----------
    band:
        Sakoe–Chiba half-width w in samples, widened by ``|n - m|`` on the longer side
        (``None``: full DTW).
    weights:
        Per-channel weights ``w_k >= 0`` (default all 1).
    path:
        Also return the warping path, an ``(k, 2)`` int64 array of index pairs ``(i, j)``
        from ``(0, 0)`` to ``(n-1, m-1)``.
    normalize:
        ``"none"`` (raw values), ``"series"`` (z-score each series per channel) or
        ``"pooled"`` (z-score both with their pooled statistics).
    max_cells, max_path_bytes:
        Resource limits checked before any work (defaults 2e10 cells, 2 GiB of path);
        above them :class:`TooLarge` is raised.

    Returns
    -------
    The distance, or ``(distance, path)`` with ``path=True``.

    The GIL is released during the computation.
    """
    return _forcegen.dtw(
        a,
        b,
        band=band,
        weights=weights,
        path=path,
        normalize=normalize,
        max_cells=max_cells,
        max_path_bytes=max_path_bytes,
    )


class ForceProfile(NamedTuple):
    """A force profile along a desired trajectory (:meth:`Policy.force_profile`)."""

    #: Sample times (s), shape (n,).
    t: np.ndarray
    #: Forces to command (N), clamped to the policy's limits, shape (n, A).
    force: np.ndarray
    #: Distance of every query to the demonstrated data (z-units), shape (n, A).
    distance: np.ndarray
    #: Per-query status bits (``STATUS_*``; 0 inside the data), uint8, shape (n, A).
    status: np.ndarray
    #: Axis names of the columns (the policy's order).
    axes: "list[str]"


class StepOutput(NamedTuple):
    """One control-loop step of a policy (:meth:`Policy.step`), one entry per axis."""

    #: Forces to command (N), within the limits and always finite.
    force: np.ndarray
    #: The model's forces before the clamp (N).
    model_force: np.ndarray
    #: Distance of the query to the demonstrated data (z-units).
    distance: np.ndarray
    #: Index of the nearest point of the average demonstration.
    nearest: np.ndarray
    #: Status bits (``STATUS_*``), uint8.
    status: np.ndarray


def fit_policy(
    demos: Sequence[Demonstration],
    method: str = "gwdl",
    *,
    reference: Union[int, str] = "medoid",
    aligned: bool = False,
    derivatives: str = "recompute",
    band: Optional[int] = None,
    **options: Any,
) -> Policy:
    """Fits a task policy from two or more demonstrations, as ``forcegen fit``.

    Velocities and accelerations are recomputed from the positions (Savitzky–Golay,
    51 ms, order 3) unless ``derivatives="logged"``; the demonstrations are aligned with
    multidimensional DTW onto the reference's timeline unless ``aligned=True`` (then they
    must share one timeline), and one policy per axis is fitted on the Eq. 14 inputs.

    Parameters
    ----------
    demos:
        The demonstrations (same axes, same sample step); a ``plant.Recording`` is
        taken as its measured demonstration.
    method:
        ``"gwdl"``, ``"dlwr"``, ``"lwr"``, ``"lwpr"`` or ``"lr"``.
    reference:
        The alignment reference: an index into ``demos`` (0-based; the CLI's
        ``--reference`` counts from 1) or ``"medoid"``.
    band:
        Sakoe–Chiba half-width of the alignment, in samples (default full DTW).
    options:
        The CLI's ``--set key=value``: ``coupling`` (``"full"``, ``"none"`` or a list such
        as ``["x", "v"]``), ``nearest`` (``"raw"``, ``"standardized"``); for ``lwr`` and
        ``dlwr`` ``fields`` (30), ``bandwidth`` (1.0), ``ridge`` (1e-6); for ``lwpr``
        ``epochs`` (10), ``cutoff`` (0) and ``init_d`` (25). A key the method does not
        use raises :class:`InvalidInput`.

    Suspicious demonstrations (copies, no motion, constant forces) give a
    :class:`DataWarning`. The GIL is released while fitting.
    """
    demos = _demonstrations(demos)
    pairs = [(k, _option_text(k, v)) for k, v in options.items()]
    policy, notes = _forcegen.fit_policy(
        demos, method, reference, aligned, derivatives, band, pairs
    )
    for note in notes:
        warnings.warn(note, DataWarning, stacklevel=2)
    return policy


def load_policy(path: Union[str, "os.PathLike[str]"]) -> Policy:
    """Loads a model file written by :meth:`Policy.save` or ``forcegen fit``.

    A file that is not a valid policy file raises :class:`ModelFileError`.
    """
    return _forcegen.load_policy(path)


def reproduce_table1(
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    fixtures: Optional[Union[str, "os.PathLike[str]"]] = None,
    seeds: int = 5,
    demo_sets: int = 0,
) -> "dict[str, Any]":
    """Reproduces the paper's Table 1 and movements M1–M4 on the simulated plant, as
    ``cargo xtask reproduce-table1``, and returns the report (``table1.json``) as a dict.

    Parameters
    ----------
    out:
        A folder to write ``table1.md``, ``table1.csv``, ``table1.json`` and the SVG
        figures into (nothing is written without it).
    fixtures:
        A folder with ``demo1.csv``, ``demo2.csv``, ``demo3.csv`` (default: the
        repository's fixtures, regenerated from the plant byte for byte).
    seeds:
        Noisy execution runs per case and row (run r uses seed 30000 + r).
    demo_sets:
        Generated demonstration sets to sweep besides the fixtures.

    Takes about a minute on one core with the defaults; the GIL is released.
    """
    if fixtures is None:
        with tempfile.TemporaryDirectory(prefix="forcegen-fixtures-") as tmp:
            _forcegen.write_fixtures(tmp)
            text = _forcegen.reproduce_table1(tmp, out, seeds, demo_sets)
    else:
        text = _forcegen.reproduce_table1(fixtures, out, seeds, demo_sets)
    return json.loads(text)
