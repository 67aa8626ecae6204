"""``hri-sim bench power``: the wall and CPU time of a power analysis of the paper's
design (its two conditions, between subjects, robot eye contact, Welch's t).

The default is the issue's target: 8 values of N up to 96, 1,000 replicate studies
each, kinematic (the paper's MPC in lockstep), the default pool. ``--physics`` runs a
small physics analysis instead (a pool of ``--pool`` sessions per arm) and says what
a physics session costs and what the default pool would take; ``--engine ray`` runs
the same on Ray. CPU time counts this process and the local workers it waited for
(Ray's workers are not its children: with Ray only the wall is measured).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from hri_sim.bench.machine import cpu_seconds, describe_machine

PAPER_SIZES = (8, 12, 16, 24, 32, 48, 64, 96)


def run(physics: bool = False, engine: str = "local", workers: int | None = None,
        replicates: int = 1000, sizes: tuple[int, ...] = PAPER_SIZES, pool: int | None = None,
        seconds: tuple[float, float] = (60.0, 90.0), out=print) -> dict:
    from study.power_outputs import write_outputs
    from study.power_plan import POOL_PER_LARGEST_N, PowerPlan, parse_arms
    from study.power_runner import prepare_output, run_power
    from study.runner import default_workers
    workers = workers or default_workers()
    plan = PowerPlan(arms=parse_arms("mpc", "connection,awkward"), sizes=sizes,
                     replicates=replicates, pool=pool, kinematic=not physics, seconds=seconds)
    out(f"machine: {describe_machine()}")
    out(f"power of the paper's design: {plan.measure}, {plan.test}, N = "
        f"{','.join(map(str, plan.sizes))} per arm, {plan.replicates} replicate studies each, "
        f"{plan.pool} sessions per arm ({plan.sessions()} in all, {plan.seconds[0]:g}-"
        f"{plan.seconds[1]:g} s), {'physics' if physics else 'kinematic'}, "
        f"{workers} {'Ray' if engine == 'ray' else 'local'} workers")
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), cpu_seconds()
        folder = prepare_output(Path(tmp) / "power", plan, overwrite=False)
        t_pool = time.perf_counter()
        values, results = run_power(plan, folder, workers=workers, engine=engine, progress=False)
        document = write_outputs(plan, values, results, folder)
        wall, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    out(f"wall: {wall:.1f} s ({plan.sessions() / (wall - (t_pool - t0)):.0f} sessions/s "
        f"with the replicate studies)")
    if engine == "local":
        out(f"CPU: {cpu:.1f} s (this process and its workers; {1000 * cpu / plan.sessions():.1f} "
            f"ms a session with everything)")
    if physics:
        default = POOL_PER_LARGEST_N * max(PAPER_SIZES) * len(plan.arms)
        # From the CPU a session took (the wall moves with whatever else the machine
        # runs); an upper bound, as this small run's start-up is shared by few sessions.
        per_session = cpu / plan.sessions() if engine == "local" else wall * workers / plan.sessions()
        out(f"the default pool of the paper's design ({default} physics sessions) would take "
            f"about {default * per_session / 3600:.1f} CPU hours at this run's "
            f"{per_session:.2f} s a session: {default * per_session / workers / 3600:.1f} h on "
            f"{workers} workers; sessions are independent, so the time falls with the number "
            f"of workers (--engine ray: the cores of the cluster)")
    powers = ", ".join(f"N={s['n']}: {s['power']:.3f}" for s in document["sizes"])
    out(f"power: {powers}")
    return {"wall_s": wall, "cpu_s": cpu, "sessions": plan.sessions()}

