"""What the fitting functions share: demonstrations checked, and keyword options as the
text of the command line's ``--set key=value``."""

from __future__ import annotations

from typing import Any, List, Sequence

import numpy as np

from ._forcegen import InvalidInput


def _option_text(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return ",".join(str(v) for v in value)
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return str(value)
    raise InvalidInput(f"invalid parameter `{key}` = {value!r}: a number, a string or a list")


def _demonstrations(demos: Sequence[Any]) -> List[Any]:
    """``demos`` as ``forcegen.Demonstration`` objects (a ``plant.Recording`` is taken as
    its measured demonstration); anything else raises :class:`InvalidInput`."""
    from . import Demonstration, plant

    out = [d.to_demonstration() if isinstance(d, plant.Recording) else d for d in demos]
    for k, d in enumerate(out):
        if not isinstance(d, Demonstration):
            raise InvalidInput(
                f"demonstration {k + 1} is a {type(d).__name__}, not a forcegen.Demonstration"
            )
    return out
