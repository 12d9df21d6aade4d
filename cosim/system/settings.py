"""The ``component.parameter=value`` form of ``--set``, ``--param`` and ``--sample``, read in one place."""

from __future__ import annotations

from collections.abc import Iterable

from ..errors import OptionsError

__all__ = ["group_settings", "split_setting"]


def split_setting(item: str, flag: str = "--set", rhs: str = "value", allow_empty: bool = True) -> tuple[str, str, str]:
    """Split ``comp.par=value`` into its three parts, stripped.

    Raises
    ------
    OptionsError
        Quoting ``flag`` and ``item`` and the expected form, when the item has no ``=``, no
        ``component.`` prefix, no parameter name, or (``allow_empty=False``) nothing after ``=``.
    """
    name, sep, value = item.partition("=")
    comp, dot, par = name.strip().partition(".")
    if not sep or not dot or not comp or not par or not (allow_empty or value.strip()):
        raise OptionsError(f"{flag} {item!r}: expected component.parameter={rhs}")
    return comp, par.strip(), value.strip()


def group_settings(items: Iterable[str], components: Iterable[str], flag: str = "--set") -> dict[str, dict[str, str]]:
    """``comp.par=value`` items by component: ``{comp: {par: value}}``, every known component a key.

    Raises
    ------
    OptionsError
        A malformed item, or one whose component is not in ``components`` (the message lists them).
    """
    known = list(components)
    out: dict[str, dict[str, str]] = {name: {} for name in known}
    for item in items:
        comp, par, value = split_setting(item, flag)
        if comp not in out:
            raise OptionsError(f"{flag} {item!r}: unknown component {comp!r}; known: {', '.join(known)}")
        out[comp][par] = value
    return out
