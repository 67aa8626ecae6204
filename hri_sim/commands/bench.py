"""``hri-sim bench``: benchmarks (medians, the machine named). Timed here, never in tests.

Each target's module (hri_sim.bench.*) is imported when that target runs, so that a
benchmark of the MPC does not pay for loading MuJoCo, Rerun or the study."""

from __future__ import annotations

from hri_sim.commands import command_parser, flags


def _bench_mpc(args) -> int:
    from hri_sim.bench import mpc
    mpc.run(states=args.states, seed=args.seed, goal=args.goal, solver=args.solver,
            miqp=not args.exact_only)
    return 0


def _bench_session(args) -> int:
    from hri_sim.bench import session
    session.run(seconds=args.seconds, runs=args.runs, kinematic=args.kinematic, goal=args.goal,
                render=args.render, pd=args.pd, perception=args.perception,
                perception_camera=args.perception_camera, connect=args.connect)
    return 0


def _bench_perception(args) -> int:
    from hri_sim.bench import perception
    if args.real_images:
        perception.run_real_images()
    else:
        perception.run(poses=args.poses, min_score=args.min_score)
    return 0


def _bench_study(args) -> int:
    from hri_sim.bench import study
    from hri_sim.infra.progress import stdout_kept_for_the_result
    from hri_sim.policies.registry import check_policy_list
    with stdout_kept_for_the_result() as print_result:   # the policies are user code
        study.run(participants=args.participants, kinematic=args.kinematic, workers=args.workers,
                  policies=check_policy_list(args.policies), out=print_result)
    return 0


def _bench_assist(args) -> int:
    from hri_sim.bench import assist
    assist.run(seconds=args.seconds, time_limit_s=args.time_limit, objective=args.objective)
    return 0


def _bench_validate(args) -> int:
    from hri_sim.bench import validate
    validate.run(sessions=args.sessions, runs=args.runs, workers=args.workers)
    return 0


def _bench_train(args) -> int:
    from hri_sim.bench import train
    train.run(steps=args.steps, seed=args.seed, goal=args.goal)
    return 0


def _bench_optimal(args) -> int:
    from hri_sim.bench import optimal
    optimal.run(runs=args.runs, participants=args.participants)
    return 0


def add_parser(sub) -> None:
    p = command_parser(sub, "bench", __doc__)
    targets = p.add_subparsers(dest="target", metavar="TARGET")
    targets.required = True

    m = targets.add_parser("mpc", help="eye-contact MPC solve times, both backends")
    m.add_argument("--states", type=flags.int_in(10, 100_000), default=500,
                   help="random states per backend and horizon (default: %(default)s)")
    flags.add(m, "seed", seed={"help": "of the random states (default: %(default)s)"})
    flags.add(m, "goal")
    m.add_argument("--solver", default=None, help="CVXPY MIP solver (default: SCIP)")
    m.add_argument("--exact-only", action="store_true", help="skip the MIQP backend")
    m.set_defaults(run=_bench_mpc)

    s = targets.add_parser("session", help="whole-session wall time and real-time factor")
    flags.add(s, "seconds", "goal", "kinematic",
              seconds={"help": "simulated seconds per session (default: %(default)s)"})
    s.add_argument("--runs", type=flags.int_in(1, 1000), default=5, help="default: %(default)s")
    s.add_argument("--render", action="store_true",
                   help="record as `hri-sim session` does: cameras, 3D scene, signals")
    s.add_argument("--pd", choices=("both", "compiled", "python"), default=None,
                   help="the PD of the physics: both side by side (default without --render), "
                        "compiled (default with it), or python (the reference)")
    flags.add(s, "perception", "perception-camera")
    s.add_argument("--connect", action="store_true",
                   help="with --render: each seed also streamed live to a Rerun receiver the "
                        "benchmark starts, against the recorded-only session")
    s.set_defaults(run=_bench_session)

    pc = targets.add_parser("perception", help="single-frame camera perception: accuracy, time a frame")
    pc.add_argument("--poses", type=flags.int_in(2, 100_000), default=100,
                    help="still poses per camera and condition (default: %(default)s)")
    pc.add_argument("--min-score", type=float, default=None, metavar="S",
                    help="the face detector's threshold, 0 < S < 1 (default: the perceiver's)")
    pc.add_argument("--real-images", action="store_true",
                    help="instead: real photographs, faces and non-faces (scikit-image's data), "
                         "at several thresholds")
    pc.set_defaults(run=_bench_perception)

    st = targets.add_parser("study", help="wall time of a whole study without recordings")
    st.add_argument("--participants", type=flags.int_in(2, 100_000), default=48,
                    help="default: %(default)s")
    flags.add(st, "kinematic", "workers", kinematic={"help": "sessions without physics"})
    st.add_argument("--policies", default="mpc", metavar="P1,P2,...",
                    help="gaze policies, paired within every participant (default: %(default)s)")
    st.set_defaults(run=_bench_study)

    a = targets.add_parser("assist", help="assistive-robot MPC solve times, both cases and presets")
    a.add_argument("--seconds", type=flags.positive_float, default=30.0,
                   help="closed-loop run per case and preset (default: %(default)s)")
    a.add_argument("--time-limit", type=flags.positive_float, default=0.15, metavar="S",
                   help="SCIP's limit per solve (default: %(default)s)")
    a.add_argument("--objective", choices=("norm", "quadratic"), default="norm",
                   help="norm: sqrt(J), the controller's form; quadratic: J as written "
                        "(slow; default: %(default)s)")
    a.set_defaults(run=_bench_assist)

    v = targets.add_parser("validate", help="wall time of validate over the 12 regular logs")
    v.add_argument("--sessions", type=flags.int_in(20, 100_000), default=200,
                   help="per log and variant (default: %(default)s)")
    v.add_argument("--runs", type=flags.int_in(1, 100), default=3, help="default: %(default)s")
    flags.add(v, "workers")
    v.set_defaults(run=_bench_validate)

    t = targets.add_parser("train", help="a PPO run on the kinematic environment, and the "
                                         "environment's steps per second")
    t.add_argument("--steps", type=flags.int_in(1000, 10**8), default=300_000,
                   help="PPO steps (default: %(default)s)")
    flags.add(t, "seed", "goal")
    t.set_defaults(run=_bench_train)

    o = targets.add_parser("optimal", help="the optimum's computation, per session and "
                                           "population")
    o.add_argument("--runs", type=flags.int_in(1, 100), default=3, help="default: %(default)s")
    o.add_argument("--participants", type=flags.int_in(1, 10_000), default=24,
                   help="the population's participants per goal (default: %(default)s)")
    o.set_defaults(run=_bench_optimal)
