"""Argument types shared by the subcommands: each rejects bad values in one line."""

from __future__ import annotations

import argparse
import math


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def int_in(low: int, high: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {low}..{high}, got {value}")
        return value
    parse.__name__ = f"integer {low}..{high}"
    return parse


def add_backend_options(parser: argparse.ArgumentParser, default_backend: str = "exact") -> None:
    parser.add_argument("--backend", choices=("exact", "miqp"), default=default_backend,
                        help="exact: enumeration, no MIP solver; miqp: the paper's MIQP in CVXPY "
                             "(default: %(default)s)")
    parser.add_argument("--solver", default=None,
                        help="CVXPY solver for --backend miqp (default: SCIP; GUROBI if licensed)")
