"""The ``component.parameter=value`` form of ``--set``, ``--param`` and ``--sample``, read in one place."""

from __future__ import annotations

__all__ = ["split_setting"]


def split_setting(item: str, flag: str = "--set", rhs: str = "value", allow_empty: bool = True) -> tuple[str, str, str]:
    """Split ``comp.par=value`` into its three parts, stripped.

    Raises
    ------
    ValueError
        Quoting ``flag`` and ``item`` and the expected form, when the item has no ``=``, no
        ``component.`` prefix, no parameter name, or (``allow_empty=False``) nothing after ``=``.
    """
    name, sep, value = item.partition("=")
    comp, dot, par = name.strip().partition(".")
    if not sep or not dot or not comp or not par or not (allow_empty or value.strip()):
        raise ValueError(f"{flag} {item!r}: expected component.parameter={rhs}")
    return comp, par.strip(), value.strip()
