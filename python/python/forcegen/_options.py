"""Keyword options as the text of the command line's ``--set key=value``."""

from __future__ import annotations

from typing import Any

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
