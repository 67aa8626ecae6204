"""One simulated participant session: the closed loop of the eye-contact scenario.

Every control step (dt = 1/3 s): when its last decisions are used up (every M-th
step for the paper's MPC) the gaze policy (controllers.policies; hri_sim.policies.registry
by name) decides from what the robot believes of the interaction (the state after
the previous step, with the person's gaze as perceived) -> the step's decision is
carried out (hri_sim.session.interaction): the person's gaze is drawn and perceived, the
interaction advances by the spec's plant with the true gaze (and the belief with
the perceived one), and the body turns the decision into gaze targets and runs
its physics (PD every physics step, blinks, eye contact measured) -> the step is
logged.

A part of the session may end it early by raising ``SessionEnded`` (a robot that
stopped answering, a video that ran out): the steps completed are kept, the step
cut short is not, and the result says why (``ended``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from controllers.eye_contact.mpc import Plan
from controllers.policies import GazePolicy, checked_decisions, decision_steps, policy_name
from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
from hri_sim.participants.base import Participant
from hri_sim.perception.base import GazePerceiver
from hri_sim.physics.embodiment import Embodiment
from hri_sim.policies.planning import Planner, SolveRecord
from hri_sim.policies.registry import BUILTINS, plans
from hri_sim.session.builder import build_session
from hri_sim.session.config import SessionConfig
from hri_sim.session.interaction import Interaction, StepRecord
from hri_sim.session.statistics import SessionSignals, perception_accuracy, session_fields, summarize


class SessionEnded(Exception):
    """Raised by a part of a session (its body, its person or its perceiver) to end it
    after the steps it completed; the message says why, in one line."""


@dataclass
class SessionResult:
    """The one in-memory result every output (summary, recording, study row) comes from."""

    config: SessionConfig
    signals: SessionSignals
    solves: list[SolveRecord]
    d: np.ndarray
    z: np.ndarray
    perceived_gaze: np.ndarray
    wall_s: float
    # The PD that ran ("compiled", "python"; None without physics), and why not the
    # compiled one if it was asked for and could not load.
    pd: str | None = None
    pd_fallback: str | None = None
    # The perceiver's own counts (hri_sim.perception.camera.perceiver.CameraPerceiver.stats) and,
    # when recorded, the frames it decided from with its detection drawn: [(step, jpeg)].
    perceiver_stats: dict = field(default_factory=dict)
    perception_frames: list = field(default_factory=list)
    perception_series: dict = field(default_factory=dict)      # per-step signals, perception/...
    # What the policy calls itself (a learned one: the name in its policy.json); the
    # summary's ``policy`` stays the spec that rebuilds it (learned:DIR, module:factory).
    policy_name: str | None = None
    # The per-step arrays above by one set of names, and dt (_StepLog.values: the same
    # arrays, not copies), as the recorder logs them.
    step_arrays: dict = field(default_factory=dict, repr=False)
    # Why the session ended before its last step (SessionEnded's message), if it did.
    ended: str | None = None
    # The body's own counts for the summary, and its own per-sample signals for the
    # recording (a robot's: hri_sim.robots.body.RobotBody.stats and .series).
    body_stats: dict = field(default_factory=dict)
    body_series: dict = field(default_factory=dict, repr=False)

    _summary: dict | None = field(default=None, init=False, repr=False)

    def summary(self) -> dict:
        """summary.json's content: the session's settings, statistics and timing. Computed
        once, on the first call (run_session makes it once ``wall_s`` is set, before the
        recording is written), and a copy returned each time."""
        if self._summary is None:
            self._summary = self._summarize()
        return dict(self._summary)

    def _summarize(self) -> dict:
        c = self.config
        stats = summarize(self.signals)
        simulated = len(self.signals.robot_gaze) * self.signals.dt
        pd = {"pd": self.pd, **({"pd_fallback": self.pd_fallback} if self.pd_fallback else {})}
        return {**session_fields(c.describe()), "policy_name": self.policy_name or c.policy,
                **pd, **stats,
                **perception_accuracy(self.signals.human_gaze, self.perceived_gaze),
                **self.perceiver_stats, **self.body_stats, "wall_s": self.wall_s,
                "realtime_factor": simulated / self.wall_s if self.wall_s > 0 else float("inf")}


def run_session(config: SessionConfig, body: Embodiment | None = None,
                perceiver: GazePerceiver | None = None, recorder=None,
                progress=None, pacer=None, human: Participant | None = None) -> SessionResult:
    """Run one session; ``body`` defaults to the MuJoCo head (or kinematic mode),
    ``perceiver`` and ``human`` (the person) to the configured ones.

    progress: called as progress(steps_done, steps) after every control step.

    pacer: a hri_sim.recording.pacing.Pacer: each control step then ends no earlier than its
    simulated time after the session's start (a live viewer shows it at human speed).

    recorder: a hri_sim.recording.recorder.SessionRecorder; the body feeds it frames and
    samples while stepping, and it is finished (renamed into place) from the result,
    or dropped if the session fails.
    """
    t0 = time.perf_counter()
    try:
        parts = build_session(config, independent_streams(config.seed, SESSION_STREAMS),
                              body=body, perceiver=perceiver, human=human,
                              keep_frames=recorder is not None)
        if recorder is not None:
            parts.body.attach_recorder(recorder, config.physics_hz)
            recorder.watch_perceiver(parts.perceiver)   # its frames streamed as they are made
        interaction = parts.interaction()
        result = _loop(config, interaction, parts.policy, progress, pacer,
                       on_step=recorder.on_step if recorder is not None else None)
        world = parts.body.world
        result.pd = getattr(world, "pd_mode", None)
        result.pd_fallback = getattr(world, "pd_fallback", None)
        if parts.owns_perceiver:
            parts.perceiver.close()
        result.perceiver_stats = parts.perceiver.stats()
        result.perception_frames = parts.perceiver.frames_kept
        result.perception_series = parts.perceiver.series()
        result.body_stats, result.body_series = parts.body.stats(), parts.body.series()
        if recorder is not None:
            recorder.drain()        # the frames still being rendered belong to the session
        # The session's time: through its last rendered frame; writing the recording's
        # file out afterwards is not counted. The summary is made once, now.
        result.wall_s = time.perf_counter() - t0
        result.summary()
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    if recorder is not None:
        recorder.finish(result)
    return result


def _loop(config: SessionConfig, interaction: Interaction, policy: GazePolicy,
          progress=None, pacer=None, on_step=None) -> SessionResult:
    """The control loop itself (see the module docstring). on_step(steps_done,
    per-step arrays, solve records) is called after each step (the recorder's live
    stream), before the pacer waits for the wall clock."""
    K, model = config.control_steps, interaction.model
    n = decision_steps(policy, model)
    log = _StepLog(K)
    steps = log.values(model.dt)
    planner = policy if isinstance(policy, Planner) else None
    records: list[SolveRecord] = planner.records if planner else []
    decisions: tuple[int, ...] = ()
    if pacer is not None:
        pacer.wait_until(0.0)
    ended, done = None, K
    for k in range(K):
        if k % n == 0:
            t0 = time.perf_counter()
            decisions = checked_decisions(policy, interaction.policy_belief(), n)
            if planner is None:     # the MPC keeps its own records, fallbacks included
                ms = (time.perf_counter() - t0) * 1e3
                records.append(SolveRecord(step=k, source="policy", mpc_ms=ms, plan=Plan(
                    robot_gaze=decisions, cost=float("nan"), solve_ms=ms,
                    backend=policy_name(policy), status="policy")))
        try:
            log.record(k, interaction.step(decisions[k % n]))
        except SessionEnded as end:
            ended, done = str(end), k
            break
        if on_step is not None:
            on_step(k + 1, steps, records)
        if pacer is not None:
            pacer.wait_until((k + 1) * model.dt)
        if progress is not None:
            progress(k + 1, K)

    if done < K:
        log.truncate(done)
        steps = log.values(model.dt)
        records[:] = [r for r in records if r.step < done]
    signals = SessionSignals(
        dt=model.dt, robot_gaze=log.robot_gaze, human_gaze=log.human_gaze,
        eye_contact=log.eye_contact, mutual_gaze=log.mutual, x=log.x, u=log.u,
        blinks=log.blinks, solve_ms=np.array([r.mpc_ms for r in records if r.mpc_ms is not None]),
        solver_failures=planner.solver_failures if planner else 0,
        deadline_misses=planner.deadline_misses if planner else 0,
        y_ref=tuple(model.goal.y_ref), q=tuple(model.goal.q), plans=plans(config.policy))
    return SessionResult(config=config, signals=signals, solves=records, d=log.d, z=log.z,
                         perceived_gaze=log.perceived, wall_s=0.0, step_arrays=steps,
                         ended=ended,
                         policy_name=config.policy if config.policy in BUILTINS else policy_name(policy))


class _StepLog:
    """Preallocated per-step arrays."""

    def __init__(self, K: int):
        self.robot_gaze = np.zeros(K, dtype=np.int8)
        self.human_gaze = np.zeros(K, dtype=np.int8)
        self.perceived = np.zeros(K, dtype=np.int8)
        self.eye_contact = np.zeros(K)
        self.mutual = np.zeros(K)
        self.blinks = np.zeros(K, dtype=np.int32)
        self.x = np.zeros((K, 2))
        self.u = np.zeros((K, 5), dtype=np.int8)
        self.d = np.zeros(K)
        self.z = np.zeros(K)

    def values(self, dt: float) -> dict:
        """The arrays by name (views: they fill in as the session runs), and dt."""
        return {"dt": dt, "x": self.x, "u": self.u, "d": self.d, "z": self.z,
                "human_gaze": self.human_gaze, "perceived_gaze": self.perceived,
                "robot_gaze": self.robot_gaze, "eye_contact": self.eye_contact,
                "mutual_gaze": self.mutual, "blinks": self.blinks}

    def truncate(self, steps: int) -> None:
        """Keep the first ``steps`` rows (a session that ended early)."""
        for name in ("robot_gaze", "human_gaze", "perceived", "eye_contact", "mutual", "blinks",
                     "x", "u", "d", "z"):
            setattr(self, name, getattr(self, name)[:steps])

    def record(self, k: int, r: StepRecord) -> None:
        self.robot_gaze[k], self.human_gaze[k], self.perceived[k] = (
            r.robot_gaze, r.human_gaze, r.perceived_gaze)
        self.eye_contact[k], self.mutual[k] = r.outcome.eye_contact, r.outcome.mutual_gaze
        self.blinks[k] = r.outcome.blinks_started
        s = r.truth
        self.x[k], self.u[k], self.d[k], self.z[k] = s.x, s.u, s.d, s.z
