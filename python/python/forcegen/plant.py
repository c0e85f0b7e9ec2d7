"""The simulated plant: a 2-DOF ThrustTube-like admittance holding a tool in a plasticine
block (axes ``n``, depth into the block, and ``p``, along the groove; SI units, 1 kHz).

:func:`demonstrate` simulates one of the three standard demonstrations (the repository's
fixtures), :func:`execute` applies a force profile open loop from rest, :func:`oracle`
gives the forces that would track a desired trajectory exactly, and
:func:`medium_force` evaluates the medium. Every function returns numpy arrays or a
:class:`Recording`, releases the GIL while it simulates, and raises
``forcegen.InvalidInput`` on bad input.
"""

from __future__ import annotations

from typing import Any, Optional, Union

import numpy as np

from . import _forcegen
from ._forcegen import Recording

__all__ = ["DT", "EXECUTION_SEED_BASE", "Recording", "demonstrate", "execute", "medium_force", "oracle"]

#: The plant's sample step (s).
DT: float = _forcegen.PLANT_DT
#: The default seed of :func:`execute`'s sensor noise (noisy run r of the benchmark uses
#: ``EXECUTION_SEED_BASE + r``).
EXECUTION_SEED_BASE: int = _forcegen.EXECUTION_SEED_BASE


def demonstrate(
    demo: int = 1, *, ideal_sensors: bool = False, seed: Optional[int] = None
) -> Recording:
    """Simulates standard demonstration ``demo`` (1, 2 or 3) by the human demonstrator
    model, as ``forcegen plant demonstrate``: with the default seed and sensors in the
    loop, its CSV (:meth:`Recording.write_csv`) is the repository's
    ``fixtures/demo<demo>.csv`` byte for byte."""
    return _forcegen.plant_demonstrate(demo, ideal_sensors, seed)


def execute(
    forces: Any,
    *,
    ideal_sensors: bool = False,
    seed: int = EXECUTION_SEED_BASE,
    substeps: int = 1,
) -> Recording:
    """Applies a force profile open loop from rest at the surface, one row per 1 ms
    sample, as ``forcegen plant execute``.

    ``forces`` is an (n, 2) float64 array with columns ``f_n``, ``f_p``, or a
    ``forcegen.ForceProfile`` of a policy with axes ``n`` and ``p``. ``seed`` seeds the
    sensor noise and biases; ``ideal_sensors`` measures the true state.
    """
    if hasattr(forces, "force") and hasattr(forces, "axes"):
        axes = list(forces.axes)
        if "n" not in axes or "p" not in axes:
            raise _forcegen.InvalidInput(
                f"the force profile has axes {axes}; the plant needs axes n and p"
            )
        forces = np.ascontiguousarray(forces.force[:, [axes.index("n"), axes.index("p")]])
    return _forcegen.plant_execute(forces, ideal_sensors, seed, substeps)


def oracle(desired: Any, kind: str = "discrete") -> np.ndarray:
    """The oracle force profile (n, 2) along a desired trajectory with axes ``n`` and
    ``p`` (a ``forcegen.Trajectory``, ``forcegen.Demonstration`` or :class:`Recording`),
    as ``forcegen plant oracle``: ``"discrete"`` is the exact inverse of the sampled
    device along the positions; ``"continuous"`` is ``M·a + D·v + K·x + f_env`` along
    the trajectory's own derivatives."""
    if isinstance(desired, Recording):
        desired = desired.to_demonstration()
    return _forcegen.plant_oracle(desired, kind)


def medium_force(x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The plasticine's force (n, 2) at positions ``x`` and velocities ``v`` (each
    (n, 2), columns n and p), as ``forcegen plant force``."""
    return _forcegen.plant_medium_force(x, v)
