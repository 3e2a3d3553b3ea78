"""FMI's structured naming of vector and matrix elements: ``k_t[1]``, ``W[3,2]`` (indices from 1).

The FMUs declare vectors and matrices by base name (``model.yaml``) and name their scalar elements
this way; the master connects, sets and records them by base name.
"""

from __future__ import annotations

import itertools
import re

_ELEMENT = re.compile(r"^(?P<base>[^\[\]]+)\[(?P<index>\d+(?:,\d+)*)\]$")


def element_names(base: str, shape: tuple[int, ...]) -> list[str]:
    """The names of a variable's scalar elements, row-major (just ``base`` for a scalar)."""
    if not shape:
        return [base]
    ranges = [range(1, n + 1) for n in shape]
    return [f"{base}[{','.join(map(str, index))}]" for index in itertools.product(*ranges)]


def split(name: str) -> tuple[str, tuple[int, ...]]:
    """A scalar's base name and its indices (from 1): ``W[3,2]`` -> ("W", (3, 2))."""
    match = _ELEMENT.match(name)
    if not match:
        return name, ()
    return match["base"], tuple(int(i) for i in match["index"].split(","))
