"""One simulated participant session: the closed loop of the eye-contact scenario.

Every control step (dt = 1/3 s): the person's gaze is perceived -> every M-th step
the MPC re-plans from the carried interaction state -> the step's decision and
the perceived gaze advance the interaction (the spec's plant, exactly) -> the
decision becomes a gaze target for the body, which runs its physics (PD every
physics step, blinks, realised eye contact measured) -> the step is logged.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields, replace

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact import (EyeContactModel, goal_by_name, initial_state, make_mpc,
                                     plant_step)
from hri_sim.embodiment import Embodiment, KinematicBody, StepOutcome
from hri_sim.human import HumanTraits, SyntheticHuman
from hri_sim.perception import GazePerceiver, GroundTruth
from hri_sim.planning import Planner, SolveRecord
from hri_sim.randomness import independent_streams
from hri_sim.statistics import SessionSignals, summarize


@dataclass(frozen=True)
class SessionConfig:
    """Everything that defines a session; the same config and seed give the same session."""

    goal: str = "connection"
    seconds: float = 90.0
    seed: int = 0
    physics_hz: int = 600               # a whole multiple of the 3 Hz control rate
    kinematic: bool = False             # no physics: the decision is the gaze
    backend: str = "exact"
    solver: str | None = None
    horizon: int = 8
    control_horizon: int = 3
    human: HumanTraits = field(default_factory=HumanTraits)
    eye_contact_tolerance_deg: float = 5.0
    eyelids: bool = True                # False: the paper's robot, whose lid motors burnt out
    deadline_s: float | None = None     # default: one control step
    scene: str | None = None            # an MJCF scene file; default mjcf/scene.xml
    # Named variants of the model for sensitivity checks: constants replaced, e.g.
    # (("gamma13", 1.0),), and "gamma14_scale" multiplying the goal's own switching
    # gain, e.g. (("gamma14_scale", -1.0),) flips its sign.
    model_changes: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        model = self.model()            # validates goal and horizons
        if not (isinstance(self.seconds, (int, float)) and math.isfinite(self.seconds)
                and self.seconds > 0):
            raise InvalidInput(f"seconds: expected a positive number, got {self.seconds!r}")
        substeps = self.physics_hz * model.dt
        if self.physics_hz <= 0 or abs(substeps - round(substeps)) > 1e-9:
            raise InvalidInput(
                f"physics_hz: expected a whole multiple of the control rate "
                f"{1 / model.dt:g} Hz, got {self.physics_hz}")
        if not 0 < self.eye_contact_tolerance_deg < 90:
            raise InvalidInput(f"eye_contact_tolerance_deg: expected 0..90, got "
                               f"{self.eye_contact_tolerance_deg!r}")

    def model(self):
        changes = dict(self.model_changes)
        goal = goal_by_name(self.goal)
        if "gamma14_scale" in changes:
            goal = replace(goal, gamma14=goal.gamma14 * changes.pop("gamma14_scale"))
        unknown = sorted(set(changes) - {f.name for f in fields(EyeContactModel)})
        if unknown:
            raise InvalidInput(f"model_changes: {unknown[0]} is not a model constant")
        return EyeContactModel(goal=goal, horizon=self.horizon,
                               control_horizon=self.control_horizon, **changes)

    @property
    def control_steps(self) -> int:
        # As the original: ceil(seconds / dt) steps.
        return int(math.ceil(self.seconds / self.model().dt - 1e-9))

    @property
    def substeps(self) -> int:
        return int(round(self.physics_hz * self.model().dt))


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

    def summary(self) -> dict:
        c = self.config
        stats = summarize(self.signals)
        simulated = len(self.signals.robot_gaze) * self.signals.dt
        return {"goal": c.goal, "seed": c.seed, "seconds": c.seconds,
                "physics_hz": None if c.kinematic else c.physics_hz,
                "kinematic": c.kinematic, "backend": c.backend, "eyelids": c.eyelids,
                "human_gaze_switch_rate": c.human.gaze_switch_rate,
                **stats, "wall_s": self.wall_s,
                "realtime_factor": simulated / self.wall_s if self.wall_s > 0 else float("inf")}


def run_session(config: SessionConfig, body: Embodiment | None = None,
                perceiver: GazePerceiver | None = None, recorder=None) -> SessionResult:
    """Run one session; ``body`` defaults to the MuJoCo head (or kinematic mode).

    recorder: a hri_sim.recording.SessionRecorder; the body feeds it frames and
    samples while stepping, and it is finished (renamed into place) from the result,
    or dropped if the session fails.
    """
    t0 = time.perf_counter()
    model = config.model()
    streams = independent_streams(config.seed, ("human", "body"))
    human = SyntheticHuman(config.human, model.dt, streams["human"])
    perceiver = perceiver or GroundTruth()
    planner = Planner(make_mpc(model, config.backend, config.solver),
                      deadline_s=config.deadline_s if config.deadline_s is not None else model.dt)
    if body is None:
        body = make_body(config, streams["body"])
    try:
        if recorder is not None and hasattr(body, "attach_recorder"):
            body.attach_recorder(recorder, config.physics_hz)
        result = _loop(config, model, human, perceiver, planner, body)
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    result.wall_s = time.perf_counter() - t0
    if recorder is not None:
        recorder.finish(result)
    return result


def _loop(config, model, human, perceiver, planner, body) -> SessionResult:
    """The control loop itself (see the module docstring)."""
    K, M = config.control_steps, model.control_horizon
    state = initial_state(model)
    log = _StepLog(K)
    decisions: tuple[int, ...] = ()
    for k in range(K):
        h = human.step()
        perceived = perceiver.observe(h, k)
        if k % M == 0:
            decisions = planner.plan(k, state)
        g = decisions[k % M]
        state = plant_step(model, state, g, perceived)
        outcome = body.advance(robot_looks=g, human_looks=h)
        log.record(k, g, h, perceived, state, outcome)

    signals = SessionSignals(
        dt=model.dt, robot_gaze=log.robot_gaze, human_gaze=log.human_gaze,
        eye_contact=log.eye_contact, mutual_gaze=log.mutual, x=log.x, u=log.u,
        blinks=log.blinks, solve_ms=planner.solve_ms, solver_failures=planner.solver_failures,
        deadline_misses=planner.deadline_misses)
    return SessionResult(config=config, signals=signals, solves=planner.records, d=log.d, z=log.z,
                         perceived_gaze=log.perceived, wall_s=0.0)


def make_body(config: SessionConfig, rng: np.random.Generator) -> Embodiment:
    """The body a config asks for: kinematic, or the MuJoCo scene."""
    if config.kinematic:
        return KinematicBody()
    from hri_sim.embodiment import PhysicalBody
    return PhysicalBody.from_config(config, rng)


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

    def record(self, k, g, h, perceived, state, outcome: StepOutcome) -> None:
        self.robot_gaze[k], self.human_gaze[k], self.perceived[k] = g, h, perceived
        self.eye_contact[k], self.mutual[k] = outcome.eye_contact, outcome.mutual_gaze
        self.blinks[k] = outcome.blinks_started
        self.x[k], self.u[k], self.d[k], self.z[k] = state.x, state.u, state.d, state.z
