"""``hri-sim mpc``: solve the eye-contact MPC for JSON-lines states on stdin.

Each input line is the carried state at a solve, e.g.
{"connection": 40.0, "awkwardness": 5.0, "duration": 1.0, "threshold": 6.3,
 "human_gaze": 1, "switched": 0}; each output line is
{"robot_gaze": [g0, ..., g(P-2)], "cost": J, "solve_ms": t}. A bad line is
reported on stderr (line number and field) and gets no output line; the exit
code is then 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from controllers.errors import InvalidInput, SolverError
from controllers.eye_contact import SolveInput, make_mpc, model_for
from hri_sim.commands.options import add_backend_options, int_in


def add_parser(sub) -> None:
    p = sub.add_parser("mpc", help="solve the eye-contact MPC for JSON lines on stdin",
                       description=__doc__.split("``: ")[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--goal", choices=("connection", "awkward"), default="connection",
                   help="default: %(default)s")
    p.add_argument("--horizon", type=int_in(2, 64), default=8, metavar="P",
                   help="prediction horizon in steps (exact: up to 16; default: %(default)s)")
    add_backend_options(p)
    p.set_defaults(run=run)


def _reject_constant(token: str):
    raise ValueError(f"{token} is not a number JSON allows")


def run(args) -> int:
    model = model_for(args.goal, horizon=args.horizon,
                      control_horizon=min(3, args.horizon - 1))
    mpc = make_mpc(model, args.backend, args.solver)
    status = 0
    for lineno, line in enumerate(sys.stdin, start=1):
        if not line.strip():
            continue
        try:
            data = json.loads(line, parse_constant=_reject_constant)
            plan = mpc.solve(SolveInput.from_mapping(data))
        except (ValueError, InvalidInput) as exc:
            what = f"invalid JSON: {exc.msg}" if isinstance(exc, json.JSONDecodeError) else str(exc)
            print(f"hri-sim mpc: error: line {lineno}: {what}", file=sys.stderr)
            status = max(status, 2)
            continue
        except SolverError as exc:
            print(f"hri-sim mpc: solver error: line {lineno}: {exc}", file=sys.stderr)
            status = 3
            continue
        out = plan.to_json()
        if not math.isfinite(out["cost"]):
            out["cost"] = None
        print(json.dumps(out), flush=True)
    return status
