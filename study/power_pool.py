"""The pool of simulated sessions a power analysis's replicate studies draw from.

A session depends only on its participant (traits, length, seed) and its arm, so the
sessions are simulated once, in a pool, and the replicate studies of every N draw
from it (study/power_estimate.py). The pool holds ``plan.pool`` participants per arm:

- ``between``: each arm's participants are its own, drawn from the population by
  study.design.participants (the study's own drawing: traits, session length and
  seed) from a seed of the arm's;
- ``within``: one set of participants, each with a session in every arm; a
  participant's session in arm k has a seed of its own, spawned from theirs with k
  (the same person, a new session).

The sessions run in chunks, the jobs of study.runner.run_jobs (the one place jobs meet
an engine), each chunk's measure written atomically to ``DIR/pool/`` as it finishes:
an analysis that is stopped resumes from the chunks there. A chunk file counts only
if it holds this plan's chunk (its participants' fingerprint) and a finite number for
each of its sessions; any other is run again, with a warning naming it.

Kinematic sessions of the paper's MPC run in lockstep (hri_sim.session.kinematic_batch,
bit-identical to run_session; tests/test_power.py checks the pool's values against
study.runner.run_participant's rows); every other session runs as the study runs it
(run_participant).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from study.power_plan import PowerArm, PowerPlan

FORMAT = "hri-sim power pool/1"
#: Sessions per job: kinematic MPC sessions run in lockstep, so a chunk is a batch
#: (a few seconds of CPU); a physics session takes seconds on its own.
CHUNK = {"batch": 240, "kinematic": 24, "physics": 2}


def pool_participants(plan: PowerPlan) -> list[list[dict]]:
    """Per arm, the pool's participants in pool order (study.design.Participant fields,
    the condition the arm's and the seed its session's)."""
    from study.design import participants
    arms_seq = np.random.SeedSequence(plan.seed).spawn(2)[0]      # [pool, replicate draws]
    if plan.design == "between":
        out = []
        for arm, seq in zip(plan.arms, arms_seq.spawn(len(plan.arms))):
            design = replace(plan.study_design(arm), participants=plan.pool,
                             seed=_whole_seed(seq))
            out.append([asdict(p) for p in participants(design)])
        return out
    people = participants(replace(plan.study_design(plan.arms[0]), participants=plan.pool,
                                  seed=_whole_seed(arms_seq)))
    return [[{**asdict(p), "condition": arm.condition, "seed": session_seed(p.seed, k)}
             for p in people] for k, arm in enumerate(plan.arms)]


def _whole_seed(seq: np.random.SeedSequence) -> int:
    return int(seq.generate_state(1, np.uint64)[0])


def session_seed(participant_seed: int, arm: int) -> int:
    """A within-subjects participant's session seed in arm ``arm``: spawned from their
    own seed, so each arm's session is a new one of the same person."""
    return int(np.random.SeedSequence(participant_seed, spawn_key=(arm,)).generate_state(1)[0])


def path(plan: PowerPlan) -> str:
    """How the plan's sessions run: "batch" (kinematic MPC in lockstep), "kinematic"
    or "physics" (one session at a time, as a study runs them)."""
    if not plan.kinematic:
        return "physics"
    return "batch" if all(_batched(plan, arm) for arm in plan.arms) else "kinematic"


def _batched(plan: PowerPlan, arm: PowerArm) -> bool:
    """kinematic_batch runs the paper's MPC (exact) with a Markov person and the truth
    (a population fitted with another model: its people run as a study runs them)."""
    return (plan.kinematic and arm.policy == "mpc" and plan.participant == "markov"
            and plan.population.model == "markov")


def chunk_jobs(plan: PowerPlan, people: list[list[dict]]) -> list[tuple]:
    """Every chunk of every arm: (arm index, arm, start, its participants, kinematic,
    session options, measure, batched)."""
    jobs = []
    for k, arm in enumerate(plan.arms):
        batched = _batched(plan, arm)
        size = CHUNK["batch" if batched else ("kinematic" if plan.kinematic else "physics")]
        options = plan.study_design(arm).session_options(arm.policy, "truth")
        for start in range(0, plan.pool, size):
            jobs.append((k, asdict(arm), start, people[k][start:start + size], plan.kinematic,
                         options, plan.measure, batched))
    return jobs


def chunk_fingerprint(job: tuple) -> str:
    """Identifies a chunk's sessions: its arm, participants, kind and measure."""
    text = json.dumps(list(job), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def chunk_name(job: tuple) -> str:
    return f"{job[0]:02d}-{job[2]:07d}.json"


def run_chunk(k: int, arm: dict, start: int, people: list[dict], kinematic: bool,
              options: dict, measure: str, batched: bool) -> dict:
    """One chunk's sessions; returns its measure per session (runs in a worker)."""
    if batched:
        values = _batch_values(people, options, measure)
    else:
        from study.runner import run_participant
        values = [float(run_participant(p, kinematic, (), None, options, arm["policy"],
                                        "truth")[measure]) for p in people]
    job = (k, arm, start, people, kinematic, options, measure, batched)
    return {"format": FORMAT, "arm": arm, "start": start, "stop": start + len(people),
            "fingerprint": chunk_fingerprint(job), "measure": measure, "values": values}


def _batch_values(people: list[dict], options: dict, measure: str) -> list[float]:
    """Kinematic MPC sessions in lockstep (kinematic_batch), each summarised by the
    session statistics' one function over its own length: a session of K steps is the
    first K steps of a longer one (the MPC does not see the session's end, and the
    person's gaze is one draw a step)."""
    from hri_sim.session.kinematic_batch import human_gaze, run_batch
    from hri_sim.session.statistics import SessionSignals, perception_accuracy, summarize
    from study.runner import session_config
    configs = [session_config(p, True, (), options, "mpc", "truth") for p in people]
    model = configs[0].model()
    steps = [c.control_steps for c in configs]
    gaze = human_gaze([c.human for c in configs], [c.seed for c in configs], max(steps), model.dt)
    batch = run_batch(model, gaze)
    values = []
    for s, K in enumerate(steps):
        u, h = batch.u[s, :K], gaze[s, :K]
        robot = u[:, 0].copy()
        contact = robot.astype(float)
        signals = SessionSignals(dt=model.dt, robot_gaze=robot, human_gaze=h.copy(),
                                 eye_contact=contact, mutual_gaze=contact * h,
                                 x=batch.x[s, :K], u=u, blinks=np.zeros(K, dtype=np.int32),
                                 solve_ms=np.zeros(0), y_ref=tuple(model.goal.y_ref),
                                 q=tuple(model.goal.q))
        # The truth perception: the robot is told the true gaze.
        stats = {**summarize(signals), **perception_accuracy(h, h)}
        values.append(float(stats[measure]))
    return values


def read_chunk(file: Path, job: tuple) -> tuple[list[float] | None, str | None]:
    """A finished chunk's values: (values, None) if the file is this job's, else (None,
    what is wrong, in words)."""
    try:
        doc = json.loads(file.read_text(encoding="utf-8"), parse_constant=_refuse)
    except OSError as exc:
        return None, f"cannot be read ({exc.strerror})"
    except ValueError:
        return None, "is not a chunk hri-sim wrote"
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        return None, "is not a chunk hri-sim wrote"
    if doc.get("fingerprint") != chunk_fingerprint(job):
        return None, "holds other sessions than this analysis's"
    values = doc.get("values")
    if not isinstance(values, list) or len(values) != len(job[3]) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in values):
        return None, "does not hold a number for each of its sessions"
    return [float(v) for v in values], None


def _refuse(name: str):
    raise ValueError(name)


def gather(plan: PowerPlan, chunks: dict[tuple[int, int], list[float]]) -> np.ndarray:
    """The pool's measure, (arms, pool), from the chunks by (arm, start)."""
    values = np.empty((len(plan.arms), plan.pool))
    for (k, start), chunk in chunks.items():
        values[k, start:start + len(chunk)] = chunk
    return values
