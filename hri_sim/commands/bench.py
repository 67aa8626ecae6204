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
                perception_camera=args.perception_camera, connect=args.connect,
                motion=args.motion, video=args.video)
    return 0


def _bench_motion(args) -> int:
    from hri_sim.bench import motion
    motion.run(seconds=args.seconds, runs=args.runs, motion=args.motion, as_json=args.json,
               out_dir=args.out if args.out is not None else ".")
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
        flags.check_engine(args)
        study.run(participants=args.participants, kinematic=args.kinematic, workers=args.workers,
                  policies=check_policy_list(args.policies), out=print_result,
                  engine=args.engine, ray_address=args.ray_address)
    return 0


def _bench_power(args) -> int:
    from hri_sim.bench import power
    from study.power_plan import parse_sizes
    power.run(physics=args.physics, engine=args.engine, workers=args.workers,
              replicates=args.replicates, sizes=parse_sizes(args.n), pool=args.pool,
              seconds=args.seconds)
    return 0


def _bench_assist(args) -> int:
    from hri_sim.bench import assist
    assist.run(seconds=args.seconds, time_limit_s=args.time_limit, objective=args.objective)
    return 0


def _bench_validate(args) -> int:
    from hri_sim.bench import validate
    from hri_sim.participants.hazard import MODELS
    models = tuple(MODELS) if args.model == "all" else (args.model,)
    validate.run(sessions=args.sessions, runs=args.runs, workers=args.workers, models=models)
    return 0


def _bench_robot(args) -> int:
    from hri_sim.bench import robot
    robot.run(url=args.url, robot=args.robot, changes=args.changes, step_deg=args.step_deg)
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
    flags.add(s, "perception", "perception-camera", "video")
    s.add_argument("--motion", choices=("step", "human", "both"), default="step",
                   help="how the head moves (hri-sim session --motion), or both side by side "
                        "with one PD, to measure what the human motion costs (default: "
                        "%(default)s)")
    s.add_argument("--connect", action="store_true",
                   help="with --render: each seed also streamed live to a Rerun receiver the "
                        "benchmark starts, against the recorded-only session")
    s.set_defaults(run=_bench_session)

    mo = targets.add_parser("motion", help="the head's gaze shifts against the human main "
                                           "sequence: table, motion.png, --json")
    flags.add(mo, "seconds", "out", seconds={"default": 60.0, "help": "simulated seconds per "
                                             "session (default: %(default)s)"},
              out={"help": "folder of motion.png and motion.svg (default: the current one)"})
    mo.add_argument("--runs", type=flags.int_in(1, 1000), default=3,
                    help="sessions per motion, seeds 0..runs-1 (default: %(default)s)")
    mo.add_argument("--motion", choices=("step", "human", "both"), default="both",
                    help="the motions measured (default: %(default)s)")
    mo.add_argument("--json", action="store_true",
                    help="every detected shift as JSON on stdout, instead of the table")
    mo.set_defaults(run=_bench_motion)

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
    flags.add(st, "kinematic", "workers", "engine", "ray-address",
              kinematic={"help": "sessions without physics"},
              engine={"help": "local: the study on local workers; ray: on the local engine "
                              "and on a Ray cluster of the same cores (two local nodes "
                              "unless --ray-address), compared (default: %(default)s)"})
    st.add_argument("--policies", default="mpc", metavar="P1,P2,...",
                    help="gaze policies, paired within every participant (default: %(default)s)")
    st.set_defaults(run=_bench_study)

    pw = targets.add_parser("power", help="wall and CPU time of a power analysis of the paper's "
                                          "design")
    pw.add_argument("--physics", action="store_true",
                    help="physics sessions (give a small --pool) instead of kinematic")
    pw.add_argument("--n", default="8,12,16,24,32,48,64,96", metavar="N1,N2,...",
                    help="study sizes per arm (default: %(default)s)")
    pw.add_argument("--replicates", type=flags.int_in(10, 1_000_000), default=1000,
                    help="replicate studies per N (default: %(default)s)")
    pw.add_argument("--pool", type=int, default=None, metavar="SESSIONS",
                    help="sessions per arm (default: the analysis's, 100 x the largest N)")
    flags.add(pw, "seconds-range", "workers", "engine")
    pw.set_defaults(run=_bench_power)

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
                   help="per log, model and variant (default: %(default)s)")
    v.add_argument("--model", choices=("markov", "semi-markov", "reactive", "reactive-semi-markov",
                                       "all"), default="markov",
                   help="the participant model(s) validated (default: %(default)s)")
    v.add_argument("--runs", type=flags.int_in(1, 100), default=3, help="default: %(default)s")
    flags.add(v, "workers")
    v.set_defaults(run=_bench_validate)

    r = targets.add_parser("robot", help="a robot's command round trip and its head's settling")
    flags.add(r, "robot", "robot-url")
    r.add_argument("--changes", type=flags.int_in(2, 1000), default=10,
                   help="gaze changes per way of commanding them (default: %(default)s)")
    r.add_argument("--step-deg", type=flags.positive_float, default=20.0, metavar="DEG",
                   help="each change's size, in yaw (default: %(default)s)")
    r.set_defaults(run=_bench_robot)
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
