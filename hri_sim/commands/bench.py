"""``hri-sim bench``: benchmarks (medians, the machine named). Timed here, never in tests."""

from __future__ import annotations

from hri_sim.commands.options import int_in


def _bench_mpc(args) -> int:
    from hri_sim.bench import mpc
    mpc.run(states=args.states, seed=args.seed, goal=args.goal, solver=args.solver,
            miqp=not args.exact_only)
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help="benchmarks", description=__doc__.split("``: ")[1])
    targets = p.add_subparsers(dest="target", metavar="TARGET")
    targets.required = True

    m = targets.add_parser("mpc", help="eye-contact MPC solve times, both backends")
    m.add_argument("--states", type=int_in(10, 100_000), default=500,
                   help="random states per backend and horizon (default: %(default)s)")
    m.add_argument("--seed", type=int, default=0, help="default: %(default)s")
    m.add_argument("--goal", choices=("connection", "awkward"), default="connection",
                   help="default: %(default)s")
    m.add_argument("--solver", default=None, help="CVXPY MIP solver (default: SCIP)")
    m.add_argument("--exact-only", action="store_true", help="skip the MIQP backend")
    m.set_defaults(run=_bench_mpc)
