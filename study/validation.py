"""A posterior predictive check of the simulation against the 2016 logs, for each
participant model asked.

For each log: its goal is inferred as ``replay`` infers it; for each model,
``sessions`` kinematic sessions of the log's length are run with the paper's MPC
(exact) and a person drawn two ways: (a) the log's own fit of the model, and (b) the
model's population fitted to the other logs only (leave-one-out). Each simulated
person starts as the logged one did (u1 of the first row) and, where the model
reacts, reacts to the simulated robot. The log's statistics are then placed in each
simulated distribution: percentile (mid-rank), z-score, and whether it lies inside
the central 95 % (between the 2.5th and 97.5th percentiles). The statistics are the
robot's (its gaze fraction, its staring fraction, its switches per minute) and the
person's own (their look fraction, their switches per minute, their mean dwell
looking and looking away, complete runs only; a session without a complete run of a
state has no mean dwell there and is left out of that distribution).

A model explains a log when every one of its statistics lies inside both of the
model's ranges. Where a model misses, the data are asked why: whether the logged
person's switching depended on the robot's gaze (the likelihood-ratio test of
``reactive`` against ``markov``, hri_sim.participants.comparison), and, for the
population, how far the person's own parameters lie from the other logs'
(Mahalanobis distance in log-parameters, chi-square with as many degrees of freedom
as the model has parameters). The models are compared on the same logs by
hri_sim.participants.comparison (AIC, BIC, held-out log-likelihood).

Seeds: each log's sessions come from the one seed and the log's file name, the same
for every model (common random numbers: the models' sessions differ by the model,
not by the draws), so a log's own sessions do not depend on which other logs or
models are validated.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.participants.fitting import DT, HUMAN_GAZE, mean_complete_run

ROBOT_STATISTICS = (("robot_gaze", "robot gaze fraction"), ("staring", "staring fraction"),
                    ("switches_per_min", "robot switches/min"))
PERSON_STATISTICS = (("human_gaze", "person look fraction"),
                     ("human_switches_per_min", "person switches/min"),
                     ("mean_look_s", "person mean look (s)"),
                     ("mean_away_s", "person mean away (s)"))
STATISTICS = ROBOT_STATISTICS + PERSON_STATISTICS
VARIANTS = (("own", "own fit"), ("population", "leave-one-out population"))
#: Statistics printed as they are (the others are fractions, printed in percent).
PLAIN = frozenset({"switches_per_min", "human_switches_per_min", "mean_look_s", "mean_away_s"})
CENTRAL = (2.5, 97.5)
SIGNIFICANCE = 0.05
MIN_LOGS = 3        # each log's population needs two others


@dataclass(frozen=True)
class Job:
    """One log's sessions of one model and variant: who they are and how long."""

    log: str
    model: str
    variant: str
    goal: str
    steps: int
    parameters: tuple[tuple[float, ...], ...]   # per session, in the model's order
    initially_looking: float
    seeds: tuple[int, ...]


def simulate(job: Job) -> dict[str, list[float]]:
    """The statistics of each of the job's sessions (runs in a worker process)."""
    from controllers.eye_contact import model_for
    from hri_sim.participants.hazard import MODELS, SwitchHazard
    from hri_sim.session.kinematic_batch import PeopleBatch, run_batch
    model = MODELS[job.model]
    hazards = [SwitchHazard(model, dict(zip(model.parameters, values)), DT)
               for values in job.parameters]
    people = PeopleBatch(hazards, [job.initially_looking] * len(hazards), list(job.seeds), job.steps)
    result = run_batch(model_for(job.goal), people=people)
    return {k: [float(v) for v in values] for k, values in session_statistics(result.u, DT).items()}


def simulate_numbered(index: int, job: Job) -> tuple[int, dict[str, list[float]]]:
    """simulate, with the job's place in the check's list (results arrive in the order
    they finish)."""
    return index, simulate(job)


def session_statistics(u: np.ndarray, dt: float) -> dict[str, np.ndarray]:
    """The statistics of sessions' inputs u (S, K, 5) (or one log's, (K, 5)): the robot's,
    as hri_sim.session.statistics.summarize has them, and the person's (NaN: no complete
    run of that state)."""
    from hri_sim.session.kinematic_batch import gaze_statistics
    u = np.asarray(u)
    single = u.ndim == 2
    u = u[None] if single else u
    out = dict(gaze_statistics(u, dt))
    human = u[..., HUMAN_GAZE]
    minutes = u.shape[-2] * dt / 60.0
    out["human_gaze"] = human.mean(axis=-1)
    out["human_switches_per_min"] = (human[:, 1:] != human[:, :-1]).sum(axis=-1) / minutes
    for key, state in (("mean_look_s", 1), ("mean_away_s", 0)):
        means = [mean_complete_run(h, state, dt) for h in human]
        out[key] = np.array([math.nan if m is None else m for m in means])
    return {k: (v[0] if single else v) for k, v in out.items()}


def _session_seeds(seq: np.random.SeedSequence, n: int) -> tuple[int, ...]:
    return tuple(int(child.generate_state(1)[0]) for child in seq.spawn(n))


def make_jobs(name: str, goal: str, steps: int, model: str, own, others, sessions: int,
              seed: int, initially_looking: float) -> list[Job]:
    """The log's jobs of one model: its own fit (none if it has none), and draws from the
    population of the others."""
    own_seq, draw_seq, pop_seq = np.random.SeedSequence([seed, zlib.crc32(name.encode())]).spawn(3)
    drawn = others.draw_parameters(np.random.default_rng(draw_seq), sessions)
    jobs = [Job(name, model, "population", goal, steps,
                tuple(tuple(float(v) for v in row) for row in drawn), initially_looking,
                _session_seeds(pop_seq, sessions))]
    if own is not None:
        values = tuple(float(v) for v in own.values.values())
        jobs.insert(0, Job(name, model, "own", goal, steps, (values,) * sessions,
                           initially_looking, _session_seeds(own_seq, sessions)))
    return jobs


def place(observed: float, simulated) -> dict:
    """Where a logged value lies in a simulated distribution (its NaNs left out)."""
    sim = np.asarray(simulated, dtype=float)
    sim = sim[~np.isnan(sim)]
    low, high = np.percentile(sim, CENTRAL)
    mean, sd = float(sim.mean()), float(sim.std(ddof=1))
    percentile = 100.0 * (np.sum(sim < observed) + 0.5 * np.sum(sim == observed)) / sim.size
    z = (observed - mean) / sd if sd > 0 else (0.0 if observed == mean else None)
    return {"observed": float(observed), "mean": mean, "sd": sd, "p2.5": float(low),
            "p97.5": float(high), "percentile": float(percentile),
            "z": None if z is None else float(z), "inside": bool(low <= observed <= high),
            "sessions": int(sim.size)}


def reaction_test(u: np.ndarray, dt: float = DT) -> dict:
    """Does the person's switching depend on the robot's gaze in the step before?

    The likelihood-ratio test of the ``reactive`` model (four rates, split by the
    robot's gaze) against ``markov`` (two), on the exact per-step Bernoulli likelihood,
    chi-square with 2 degrees of freedom; also the four rates (None, and no test, where
    a rate has no step at risk)."""
    from hri_sim.participants.comparison import lr_test
    from hri_sim.participants.hazard import MARKOV, REACTIVE
    from hri_sim.participants.likelihood import transitions
    from hri_sim.participants.model_fit import NotFittable, fit_model
    data = transitions(u[:, HUMAN_GAZE], u[:, 0], dt, source="log")
    try:
        reactive = fit_model(REACTIVE, data)
        test = lr_test(fit_model(MARKOV, data), reactive)
    except NotFittable:
        return {"lr": None, "p": None, "rates": dict.fromkeys(REACTIVE.parameters)}
    return {"lr": test["lr"], "p": test["p"], "rates": reactive.values}


def mahalanobis_p(own, population) -> float:
    """How unusual a log's parameters are for a fitted population: P(chi2_k >= d^2)."""
    from scipy.stats import chi2
    from study.population import population_values
    delta = np.log(population_values(own)) - np.log(population.median_rates)
    d2 = float(delta @ np.linalg.pinv(np.array(population.log_cov)) @ delta)
    return float(chi2.sf(d2, len(delta)))


#: The most decimals distinct_decimals gives: a cap (numbers that differ by less than
#: 1e-15 print alike), far beyond the differences of these statistics.
MAX_DECIMALS = 15


def distinct_decimals(values) -> int:
    """The fewest decimals (one at least) at which values that differ also print
    differently, so that "0.37 is below 0.42" is not printed as "0.4 is below 0.4".
    Rounding keeps order, so values printed apart keep their order too."""
    values = [float(v) for v in values]
    for decimals in range(1, MAX_DECIMALS):
        printed: dict[str, float] = {}
        if all(printed.setdefault(f"{v:.{decimals}f}", v) == v for v in values):
            return decimals
    return MAX_DECIMALS


def outside_decimals(key: str, placed: list[dict]) -> int:
    """Decimals for a log's value and the ranges it is placed in (``place``'s dicts, one
    value): where the value lies outside a range, it prints apart from the end it
    passes. (Inside, rounding can at most print it equal to an end, which is true.)"""
    observed = placed[0]["observed"]
    passed = [s["p2.5"] if observed < s["p2.5"] else s["p97.5"] for s in placed if not s["inside"]]
    return distinct_decimals(in_printed_units(key, [observed, *passed]))


def _fmt(key: str, value: float, decimals: int = 1) -> str:
    return f"{value:.{decimals}f}" if key in PLAIN else f"{100 * value:.{decimals}f} %"


def in_printed_units(key: str, values) -> list[float]:
    """Values as printed: switches per minute and dwells as they are, fractions in percent."""
    return [float(v) if key in PLAIN else 100.0 * float(v) for v in values]


def variant_label(model: str, variant: str) -> str:
    return f"{model} {dict(VARIANTS)[variant]}"


def _placed(entry: dict, model: str) -> list[tuple[str, str, str, dict]]:
    """(statistic, its name, variant, placement) of a log under a model, variants it has."""
    stats = entry["models"][model]["statistics"]
    return [(k, name, v, stats[k][v]) for k, name in STATISTICS for v, _ in VARIANTS
            if v in stats[k]]


def _inside(entries: list[dict], model: str, variant: str, keys) -> tuple[int, int]:
    """How many of these statistics of the logs lie inside the variant's ranges, of how many."""
    placed = [e["models"][model]["statistics"][k][variant] for e in entries for k in keys
              if variant in e["models"][model]["statistics"][k]]
    return sum(p["inside"] for p in placed), len(placed)


def explains(entry: dict, model: str) -> bool:
    """Whether every statistic of the log lies inside every range of the model's."""
    placed = _placed(entry, model)
    return bool(placed) and all(s["inside"] for *_, s in placed) \
        and len({v for _, _, v, _ in placed}) == len(VARIANTS)


def verdict(entries: list[dict], sessions: int, models: list[str], comparison: dict | None = None
            ) -> list[str]:
    """The result in plain words, one paragraph a line."""
    lines = []
    for model in models:
        for variant, label in VARIANTS:
            robot = _inside(entries, model, variant, [k for k, _ in ROBOT_STATISTICS])
            person = _inside(entries, model, variant, [k for k, _ in PERSON_STATISTICS])
            per = ", ".join("{} {}/{}".format(name, *_inside(entries, model, variant, [k]))
                            for k, name in STATISTICS)
            lines.append(f"{model}, the person drawn from the {label}: {robot[0]} of {robot[1]} "
                         f"robot statistics and {person[0]} of {person[1]} of the person's lie "
                         f"inside the central 95 % of {sessions} simulated sessions ({per}).")
    for model in models:
        explained = [short_name(e["log"]) for e in entries if explains(e, model)]
        lines.append(f"{model} explains {len(explained)} of {len(entries)} logs (every statistic "
                     f"inside both its ranges)" + (f": {', '.join(explained)}." if explained else "."))
    for e in entries:
        misses = [(model, k, name, v, s) for model in models for k, name, v, s in _placed(e, model)
                  if not s["inside"]]
        if not misses:
            continue
        parts = []
        for model, k, name, v, s in misses:
            where = "above" if s["observed"] > s["p97.5"] else "below"
            d = outside_decimals(k, [s])
            parts.append(f"{name} {_fmt(k, s['observed'], d)} is {where} the "
                         f"{variant_label(model, v)}'s 95 % range {_fmt(k, s['p2.5'], d)}-"
                         f"{_fmt(k, s['p97.5'], d)}")
        lines.append(f"{e['log']} ({e['goal']}): " + "; ".join(parts) + _why(e, misses) + ".")
    if all(explains(e, m) for e in entries for m in models):
        lines.append("Every log statistic lies inside every simulated central 95 % range.")
    if len(models) > 1 and comparison and comparison.get("preferred"):
        preferred = comparison["preferred"]
        lines.append("On the likelihood of the logged gaze itself the comparison prefers "
                     + ", ".join(f"{preferred[c]} by {label}" for c, label in
                                 (("aic", "AIC"), ("bic", "BIC"),
                                  ("held_out", "held-out log-likelihood")) if c in preferred)
                     + f" (over the {len(comparison['logs'])} logs).")
    return lines


def _why(e: dict, misses) -> str:
    """What the logged gaze says of a log's misses."""
    reasons = []
    r = e["reaction"]
    if r["p"] is not None and r["p"] < SIGNIFICANCE:
        rr = r["rates"]
        reasons.append(
            "the logged person's switching depended on the robot's gaze (looked back "
            f"{_rate(rr['back_rate_robot_looking'])} while the robot looked at them against "
            f"{_rate(rr['back_rate_robot_away'])} while it looked away; looked away "
            f"{_rate(rr['away_rate_robot_looking'])} against {_rate(rr['away_rate_robot_away'])}; "
            f"likelihood ratio p = {r['p']:.3g})")
    unusual = sorted({m for m, _, _, v, _ in misses if v == "population"
                      and (e["models"][m].get("population_p") or 1.0) < SIGNIFICANCE})
    for m in unusual:
        reasons.append(f"this person's own {m} parameters are unusual for the other logs' "
                       f"population (Mahalanobis p = {e['models'][m]['population_p']:.3g})")
    if reasons:
        return "; likely because " + "; and ".join(reasons)
    if r["p"] is None:
        return ""
    return (f"; the logged gaze gives no reason (its switching does not depend on the robot's "
            f"gaze, p = {r['p']:.2f})")


def _rate(value) -> str:
    return "n/a" if value is None else f"{value:.2f} /s"


def log_entry(name: str, goal: str, steps: int, u: np.ndarray, models: dict,
              simulated: dict[str, dict]) -> dict:
    """One log's part of validate.json. models: by model, (its own fit or None, the
    population of the others); simulated: by model and variant, the sessions' statistics."""
    observed = {k: float(v) for k, v in session_statistics(u, DT).items()}
    entry = {"log": name, "goal": goal, "steps": steps, "observed": observed,
             "reaction": reaction_test(u), "models": {}}
    for model, (own, others) in models.items():
        stats = {k: {v: place(observed[k], simulated[model][v][k]) for v, _ in VARIANTS
                     if v in simulated[model] and not math.isnan(observed[k])}
                 for k, _ in STATISTICS}
        entry["models"][model] = {
            "fit": None if own is None else own.values,
            "population_fitted_from": list(others.fitted_from),
            "population_p": None if own is None else mahalanobis_p(own, others),
            "statistics": stats}
    return entry


def short_name(log: str) -> str:
    """2016-10-2_18-6-33.txt -> 18-6-33."""
    return Path(log).stem.split("_")[-1]


def read_logs(paths, warn=print, models=("markov",)) -> tuple[list[tuple], int]:
    """The logs that can be read and fitted by every model asked, as (name, log, {model:
    fit}), and how many could not.

    warn: called with each per-file error and warning line. Raises InvalidInput when
    a log is given twice (hri_sim.original_logs.log_format.refuse_repeated_logs), two logs share a
    file name (a log's seeds and entry are keyed by it), or fewer than MIN_LOGS remain.
    """
    from hri_sim.participants.fitting import log_transitions, read_log
    from hri_sim.participants.hazard import gaze_model
    from hri_sim.participants.model_fit import fit_model
    from hri_sim.original_logs.log_format import refuse_repeated_logs
    refuse_repeated_logs(paths)
    named: dict[str, str] = {}
    for path in paths:
        first = named.setdefault(Path(path).name, str(path))
        if first != str(path):
            raise InvalidInput(f"{path}: the same file name as {first}; validate keys each log by "
                            "its file name (its seeds, its entry), so give logs of distinct names")
    logs, failed = [], 0
    for path in paths:
        name = Path(path).name
        try:
            log, warned = read_log(path)
            data = log_transitions(log, str(path))
            fits = {m: fit_model(gaze_model(m), data) for m in models}
        except InvalidInput as exc:
            warn(f"error: {exc}")
            failed += 1
            continue
        for message in warned:
            warn(f"warning: {message}")
        logs.append((name, log, fits))
    if len(logs) < MIN_LOGS:
        raise InvalidInput(f"validate needs at least {MIN_LOGS} readable logs (each log's population "
                        f"is fitted to the others), got {len(logs)}")
    return logs, failed


def validate_logs(logs, sessions: int, seed: int, workers: int | None = None,
                  progress=None, models=("markov",), engine: str = "local",
                  ray_address: str | None = None) -> dict:
    """The whole check: validate.json's content, plus ``simulated`` (every session's
    statistics); ``progress(total, done)`` after every batch of sessions simulated. The
    batches are jobs of study.runner.run_jobs (local workers or a Ray cluster at
    ray_address), the result the same on any."""

    from hri_sim.original_logs.replay import infer_goal
    from hri_sim.participants.comparison import LogFits, compare
    from hri_sim.participants.fitting import log_transitions
    from hri_sim.participants.hazard import gaze_model
    from study.population import fit_population
    from study.runner import default_workers, run_jobs
    jobs, meta = [], []
    for name, log, fits in logs:
        goal = infer_goal(log)
        start = float(log.u[0, HUMAN_GAZE])
        per_model = {}
        for model in models:
            others = fit_population([f[model] for n, _, f in logs if n != name],
                                    name=f"all but {name}")
            per_model[model] = (fits[model], others)
            jobs += make_jobs(name, goal, len(log), model, fits[model], others, sessions, seed, start)
        meta.append((name, log, goal, per_model))
    workers = min(workers or default_workers(), len(jobs))
    results: list = [None] * len(jobs)
    done = 0

    def finished(numbered) -> None:
        nonlocal done
        index, result = numbered
        results[index] = result
        done += 1
        if progress is not None:
            progress(len(jobs), done)
    run_jobs(simulate_numbered, list(enumerate(jobs)), finished, engine=engine, workers=workers,
             ray_address=ray_address)
    simulated: dict[str, dict] = {}
    for job, result in zip(jobs, results):
        simulated.setdefault(job.log, {}).setdefault(job.model, {})[job.variant] = result
    entries = [log_entry(name, goal, len(log), log.u, per_model, simulated[name])
               for name, log, goal, per_model in meta]
    chosen = [gaze_model(m) for m in models]
    comparison = compare([LogFits(log_transitions(log, name), fits) for name, log, fits in logs],
                         chosen)["all_logs"]
    return {"sessions": sessions, "seed": seed, "models": list(models),
            "statistics": [k for k, _ in STATISTICS], "variants": [v for v, _ in VARIANTS],
            "logs": entries, "comparison": comparison,
            "verdict": verdict(entries, sessions, list(models), comparison),
            "simulated": simulated}
