"""``quadfmu params``: the parameters of one of the project's components, with units and defaults."""

from __future__ import annotations

import argparse
import json

from fmus.core.fields import describe
from fmus.core.params import COMPONENT_PARAMETERS

from .common import EXIT_OK

__all__ = ["add", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    params = sub.add_parser("params", help="list the parameters of a component with units and defaults")
    params.add_argument("component", choices=tuple(COMPONENT_PARAMETERS))
    params.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    for name, meta in describe(COMPONENT_PARAMETERS[args.component]).items():
        print(f"{args.component}.{name:<22} {json.dumps(meta['default']):<24} {meta['unit']:<10} "
              f"{meta['description']}")
    return EXIT_OK
