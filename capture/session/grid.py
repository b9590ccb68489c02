"""The variations of a gesture still to record: a grid of parameter values, plus extra points.

``--grid speed=0,1 --grid size=0,1`` names the parameters and their values;
the variations are every combination (with two values per parameter, the
corners of the blend grid), in the order the parameters were given, plus any
extra points (``--point speed=0.5,size=0.5``). Any number of parameters.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

#: Words for the two ends of the usual parameters (the sample library's names).
_WORDS: dict[str, tuple[str, str]] = {
    "speed": ("slow", "fast"),
    "size": ("small", "big"),
    "height": ("low", "high"),
    "distance": ("near", "far"),
    "effort": ("light", "strong"),
}


def _number(v: float) -> str:
    return f"{v:g}"


@dataclass(frozen=True)
class Variation:
    """One point of a gesture's parameter space.

    Attributes:
        parameters: (name, value) pairs in the grid's parameter order.
        ends: (lowest, highest) value of each parameter in the grid, in the same
            order: where a value sits in its range names it ("slow", "fast").
    """

    parameters: tuple[tuple[str, float], ...]
    ends: tuple[tuple[float, float], ...] = ()

    @property
    def values(self) -> dict[str, float]:
        """Parameter name -> value."""
        return dict(self.parameters)

    @property
    def label(self) -> str:
        """``speed=1 size=0``."""
        return " ".join(f"{k}={_number(v)}" for k, v in self.parameters)

    @property
    def nickname(self) -> str:
        """``fast-small``: a word per parameter at an end of its range, else ``speed0.5``."""
        words = []
        ends = self.ends or tuple((v, v) for _, v in self.parameters)
        for (k, v), (lo, hi) in zip(self.parameters, ends, strict=True):
            pair = _WORDS.get(k)
            if pair is not None and lo < hi and v in (lo, hi):
                words.append(pair[v == hi])
            else:
                words.append(f"{k}{_number(v)}")
        return "-".join(words)

    @property
    def stem(self) -> str:
        """A file-name stem: ``fast_small``."""
        return self.nickname.replace("-", "_").replace(".", "p")

    def matches(self, parameters: Mapping[str, float], tolerance: float = 1e-6) -> bool:
        """True when a take's parameters are this point (same names, same values)."""
        if set(parameters) != {k for k, _ in self.parameters}:
            return False
        return all(abs(float(parameters[k]) - v) <= tolerance for k, v in self.parameters)


def parse_grid_flag(text: str) -> tuple[str, tuple[float, ...]]:
    """``speed=0,1`` -> ("speed", (0.0, 1.0)).

    Raises:
        ValueError: not NAME=V1,V2,... with numbers, or fewer than one value.
    """
    name, sep, values = text.partition("=")
    name = name.strip()
    if not sep or not name or any(c.isspace() for c in name):
        raise ValueError(f"expected NAME=V1,V2 (e.g. speed=0,1), got {text!r}")
    try:
        vals = tuple(float(v) for v in values.split(","))
    except ValueError:
        raise ValueError(f"values of {name!r} must be numbers separated by commas, "
                         f"got {values!r}") from None
    if len(set(vals)) != len(vals):
        raise ValueError(f"values of {name!r} repeat: {values!r}")
    return name, vals


def parse_point_flag(text: str) -> dict[str, float]:
    """``speed=0.5,size=0.5`` -> {"speed": 0.5, "size": 0.5}.

    Raises:
        ValueError: not NAME=VALUE pairs separated by commas.
    """
    out: dict[str, float] = {}
    for part in text.split(","):
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"expected NAME=VALUE,NAME=VALUE (e.g. speed=0.5,size=0.5), "
                             f"got {text!r}")
        try:
            out[name] = float(value)
        except ValueError:
            raise ValueError(f"value of {name!r} must be a number, got {value!r}") from None
    return out


def plan_variations(grid: Sequence[tuple[str, Sequence[float]]],
                    points: Sequence[Mapping[str, float]] = ()) -> tuple[Variation, ...]:
    """Every variation of the session, in recording order.

    Args:
        grid: (parameter, values) in the order given; values in the order given.
        points: extra points; each names every grid parameter.

    Raises:
        ValueError: no parameter, a parameter given twice, or a point that does not
            name exactly the grid's parameters.
    """
    if not grid:
        raise ValueError("a session needs at least one --grid NAME=V1,V2")
    names = [n for n, _ in grid]
    if len(set(names)) != len(names):
        raise ValueError(f"a parameter is given twice in --grid: {', '.join(names)}")
    ends = tuple((min(v), max(v)) for _, v in grid)
    out = [Variation(tuple(zip(names, combo, strict=True)), ends)
           for combo in itertools.product(*(tuple(float(x) for x in v) for _, v in grid))]
    for p in points:
        if set(p) != set(names):
            raise ValueError(f"--point must give {', '.join(names)}, got {', '.join(p) or 'none'}")
        v = Variation(tuple((n, float(p[n])) for n in names), ends)
        if v not in out:
            out.append(v)
    return tuple(out)
