"""FMI unit definitions from the project's unit strings (``kg.m2``, ``N.m/rpm2``, ``rad/s/rpm``...).

A unit string is a product of factors separated by ``.``, optionally divided by further products
after ``/``; each factor is a base name with an optional integer exponent. The base names and
their SI decomposition are in :data:`BASE`; ``1`` is dimensionless.

The FMUs' ``UnitDefinitions`` and the SSD's ``ssd:Units`` are written by :func:`unit_elements`,
so the two always agree. The unit strings are the ones the parameter fields declare
(:mod:`fmus.core.fields`); this vocabulary sits with them in the core, below both the builders and
the co-simulation engine, which both write it out. The FMUs do not use it at run time.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from xml.etree.ElementTree import Element, SubElement

__all__ = ["BASE", "si_of", "unit_elements"]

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


def unit_elements(units: set[str] | Mapping[str, tuple[Mapping[str, int], float, float]],
                  container: str = "UnitDefinitions", unit_tag: str = "Unit", base_tag: str = "BaseUnit") -> Element:
    """The element ``container`` with one ``unit_tag`` per unit, each holding its ``base_tag``.

    ``units`` are the project's unit strings (decomposed by :func:`si_of`) or a mapping from unit
    names to their definitions ``(base-unit exponents, factor, offset)``. The defaults give FMI's
    ``UnitDefinitions``; the SSD passes its namespaced tag names.
    """
    definitions = units if isinstance(units, Mapping) else {u: (*si_of(u), 0.0) for u in units}
    root = Element(container)
    for name in sorted(definitions):
        exps, factor, offset = definitions[name]
        unit = SubElement(root, unit_tag, name=name)
        attrib = {n: str(exps[n]) for n in _ORDER if exps.get(n)}
        if factor != 1.0:
            attrib["factor"] = repr(factor)
        if offset != 0.0:
            attrib["offset"] = repr(offset)
        SubElement(unit, base_tag, attrib)
    return root
