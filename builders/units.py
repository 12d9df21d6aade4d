"""FMI unit definitions from the project's unit strings (``kg.m2``, ``N.m/rpm2``, ``rad/s/rpm``...).

A unit string is a product of factors separated by ``.``, optionally divided by further products
after ``/``; each factor is a base name with an optional integer exponent. The base names and
their SI decomposition are in :data:`BASE`; ``1`` is dimensionless.
"""

from __future__ import annotations

import math
import re
from xml.etree.ElementTree import Element, SubElement

__all__ = ["BASE", "si_of", "unit_definitions"]

# name -> (exponents of the FMI base units, factor to SI)
BASE: dict[str, tuple[dict[str, int], float]] = {
    "kg": ({"kg": 1}, 1.0),
    "m": ({"m": 1}, 1.0),
    "s": ({"s": 1}, 1.0),
    "rad": ({"rad": 1}, 1.0),
    "N": ({"kg": 1, "m": 1, "s": -2}, 1.0),
    "rpm": ({"rad": 1, "s": -1}, math.pi / 30.0),
}
_FACTOR = re.compile(r"^([A-Za-z]+)(\d*)$")
_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def si_of(unit: str) -> tuple[dict[str, int], float]:
    """Exponents of the FMI base units and the factor to SI of a unit string.

    Raises
    ------
    ValueError
        For a factor that is not a known base unit.
    """
    exps: dict[str, int] = {}
    factor = 1.0
    if unit == "1":
        return exps, factor
    for k, part in enumerate(unit.split("/")):
        sign = 1 if k == 0 else -1
        for token in part.split("."):
            if token == "1":
                continue
            m = _FACTOR.match(token)
            if not m or m.group(1) not in BASE:
                raise ValueError(f"unit {unit!r}: unknown factor {token!r}; known: {', '.join(BASE)}")
            power = sign * (int(m.group(2)) if m.group(2) else 1)
            base, f = BASE[m.group(1)]
            for name, e in base.items():
                exps[name] = exps.get(name, 0) + e * power
            factor *= f**power
    return {n: e for n, e in exps.items() if e != 0}, factor


def unit_definitions(units: set[str]) -> Element:
    """The ``UnitDefinitions`` element for a set of unit strings."""
    root = Element("UnitDefinitions")
    for name in sorted(units):
        exps, factor = si_of(name)
        unit = SubElement(root, "Unit", name=name)
        attrib = {n: str(exps[n]) for n in _ORDER if n in exps}
        if factor != 1.0:
            attrib["factor"] = repr(factor)
        SubElement(unit, "BaseUnit", attrib)
    return root
