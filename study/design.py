"""The study design: who takes part, in which condition, with which traits.

Between subjects, balanced (the same number per condition) and randomised (a
seeded permutation assigns conditions). Each synthetic participant draws:

- a gaze switch rate, log-normal around the paper's 0.2 switches/s: median 0.2,
  log-sd 0.35 (so the middle 95 % lie within 0.10..0.40 /s), clipped to 0.05..0.8;
- a session length uniform in the requested range (the paper: 60-90 s of
  describing one's week), rounded to 0.1 s;
- its own session seed.

That is the ``paper`` population; with a fitted one (``population``, see
study/population.py) each participant draws its model's parameters from it instead
(a Markov population: the look-away and look-back rates; the symmetric paper
participant has both equal to its one rate).

Policies are paired within a participant: every participant meets every listed
policy with the same traits, session length and seed, hence the same person drawing
the same random numbers: a Markov person's gaze is the same sequence whatever the
robot does; a person who reacts to the robot meets each policy with the same numbers
(common random numbers, hri_sim.participants.responsive), so what differs between
the policies' sessions comes from the policies.

Everything comes from the one study seed, so the same seed is the same study.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import GOALS
from hri_sim.participants.markov import long_run_switch_rate
from study.population import PAPER, Population

RATE_MEDIAN = 0.2          # the paper's artificial human: 20 % per second
RATE_LOG_SD = 0.35
RATE_CLIP = (0.05, 0.8)
MIN_SECONDS, MAX_SECONDS = 1.0, 86_400.0     # a session of at least three control steps
SESSION_OPTIONS = ("scene", "wizard_delay_steps", "wizard_error", "eyelids",
                   "eye_contact_tolerance_deg", "physics_hz", "backend", "perception_camera",
                   "robot_gaze_input", "motion")

#: One of a participant's paired sessions: (policy, perception).
Arm = tuple[str, str]


@dataclass(frozen=True)
class StudyDesign:
    participants: int = 48
    conditions: tuple[str, ...] = ("connection", "awkward")
    seconds: tuple[float, float] = (60.0, 90.0)
    seed: int = 0
    kinematic: bool = False
    # Session options a researcher varies, the same for every participant
    # (hri_sim.session.loop.SessionConfig fields of the same names).
    scene: str | None = None            # an MJCF scene file; None: the installed scene
    wizard_delay_steps: int = 1
    wizard_error: float = 0.05
    eyelids: bool = True
    eye_contact_tolerance_deg: float = 5.0
    physics_hz: int = 600
    backend: str = "exact"
    perception_camera: str = "shoulder"     # the camera of the camera perception
    robot_gaze_input: str = "commanded"     # the plant's robot gaze: "commanded" or "seen"
    motion: str = "step"                    # how the head moves (controllers.motion)
    # Paired within each participant (the same seed, so the same person's gaze): every
    # participant's session runs once per policy and perception (``arms``).
    policies: tuple[str, ...] = ("mpc",)
    perceptions: tuple[str, ...] = ("truth",)   # the first is the reference
    population: Population = PAPER

    def session_options(self, policy: str, perception: str) -> dict:
        """The options a participant's session in this arm takes from the design: those
        that act on it (hri_sim.session.loop.idle_settings); the others keep their defaults
        and are recorded as null (a truth arm beside a wizard arm: no wizard settings)."""
        from hri_sim.session.config import idle_settings
        idle = idle_settings(self.kinematic, perception, policy)
        return {name: getattr(self, name) for name in SESSION_OPTIONS if name not in idle}

    def recorded_options(self) -> dict:
        """The session options as the study records them (manifest, summary.json): each
        option's value, or None where it acts on none of the study's sessions."""
        acting = {name for arm in self.arms() for name in self.session_options(*arm)}
        return {name: getattr(self, name) if name in acting else None
                for name in SESSION_OPTIONS}

    def arms(self) -> list[Arm]:
        """Every (policy, perception) a participant meets, in a fixed order."""
        return [(policy, perception) for policy in self.policies for perception in self.perceptions]

    def __post_init__(self) -> None:
        if not isinstance(self.population, Population):
            raise InvalidInput(f"population: expected a Population, got {self.population!r}")
        if not self.conditions:
            raise InvalidInput("conditions: expected at least one")
        for c in self.conditions:
            if c not in GOALS:
                raise InvalidInput(f"conditions: unknown condition {c!r} (expected {', '.join(GOALS)})")
        if len(set(self.conditions)) != len(self.conditions):
            raise InvalidInput("conditions: a condition is listed twice")
        if self.participants < 2:
            raise InvalidInput(f"participants: expected at least 2, got {self.participants}")
        if self.participants % len(self.conditions):
            raise InvalidInput(f"participants: {self.participants} cannot be balanced over "
                               f"{len(self.conditions)} conditions")
        low, high = self.seconds
        if not (np.isfinite(low) and np.isfinite(high) and MIN_SECONDS <= low <= high <= MAX_SECONDS):
            raise InvalidInput(f"seconds: expected a range {MIN_SECONDS:g} <= LOW <= HIGH <= "
                               f"{MAX_SECONDS:g}, got {low:g}-{high:g}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InvalidInput(f"seed: expected a whole number >= 0, got {self.seed!r}")
        if self.scene is not None and not Path(self.scene).is_file():
            raise InvalidInput(f"scene: {self.scene}: no such file")
        from hri_sim.perception.base import PERCEPTIONS
        if not self.perceptions or len(set(self.perceptions)) != len(self.perceptions) \
                or not set(self.perceptions) <= set(PERCEPTIONS):
            raise InvalidInput(f"perceptions: expected distinct ones of {', '.join(PERCEPTIONS)}, "
                               f"got {','.join(self.perceptions)!r}")
        from hri_sim.policies.registry import check_policy_list
        check_policy_list(",".join(self.policies))
        self.policy_names()                 # two policies of one name: refused
        from hri_sim.session.config import refuse_idle_settings
        # An option set for the study that acts on none of its sessions is refused (a
        # --backend with heuristics alone, wizard settings without the wizard, ...).
        refuse_idle_settings({name: getattr(self, name) for name in SESSION_OPTIONS},
                             [(self.kinematic, perception, policy)
                              for policy, perception in self.arms()])
        for policy, perception in self.arms():      # validates the session options
            self.arm_config(policy, perception)

    def policy_names(self) -> dict[str, str]:
        """What reports and file names call each policy (hri_sim.policies.registry
        .policy_label: a learned policy by its own name), by its spec; distinct."""
        from hri_sim.policies.registry import policy_labels
        return policy_labels(self.policies)

    def arm_config(self, policy: str, perception: str):
        """The SessionConfig of a session in this arm, in the first condition and of the
        shortest length: what every session of the arm shares (checks, resources)."""
        from hri_sim.session import SessionConfig
        return SessionConfig(goal=self.conditions[0], seconds=self.seconds[0],
                             kinematic=self.kinematic, policy=policy, perception=perception,
                             **self.session_options(policy, perception))

    def as_record(self) -> dict:
        """The design as plain values, a session option that acts on none of the
        study's sessions as None (recorded_options); a study without the perception
        dimension is described (and fingerprinted) without it, as before it existed,
        and so is a study with the step motion."""
        fields = {**asdict(self), **self.recorded_options()}
        if self.perceptions == ("truth",) and self.perception_camera == "shoulder":
            del fields["perceptions"], fields["perception_camera"]
        # Likewise the dimensions of the people who respond, where they are the default's.
        if fields["robot_gaze_input"] in (None, "commanded"):
            del fields["robot_gaze_input"]
        if self.population.model == "markov":
            del fields["population"]["model"]
        if self.motion == "step":
            del fields["motion"]
        return fields

    def fingerprint(self) -> str:
        """Identifies the study's results: a different design is a different study."""
        text = json.dumps(self.as_record(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Participant:
    id: str
    index: int
    condition: str
    gaze_switch_rate: float | None  # the long-run switches per second (the one rate if symmetric)
    seconds: float
    seed: int
    look_away_rate: float | None = 0.2      # a Markov person's (None: another model's)
    look_back_rate: float | None = 0.2
    model: str = "markov"                   # the person's participant model
    parameters: tuple[tuple[str, float], ...] = ()   # its parameters (not markov's)


def draw_rates(population, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n people's look-away and look-back rates from a population (the paper's: one
    symmetric rate each, log-normal around 0.2 /s)."""
    if population.is_paper:
        rates = np.clip(RATE_MEDIAN * np.exp(RATE_LOG_SD * rng.standard_normal(n)), *RATE_CLIP)
        return rates, rates
    return population.draw(rng, n)


def participants(design: StudyDesign) -> list[Participant]:
    """The participants in id order, with their conditions and traits."""
    root = np.random.SeedSequence(design.seed)
    assign_seq, traits_seq, seeds_seq = root.spawn(3)
    per_condition = design.participants // len(design.conditions)
    conditions = np.repeat(np.arange(len(design.conditions)), per_condition)
    conditions = np.random.default_rng(assign_seq).permutation(conditions)
    rng = np.random.default_rng(traits_seq)
    model, parameters = design.population.model, [()] * design.participants
    if design.population.is_paper:
        rates = np.clip(RATE_MEDIAN * np.exp(RATE_LOG_SD * rng.standard_normal(design.participants)),
                        *RATE_CLIP)
        away = back = rates
    elif model == "markov":
        away, back = design.population.draw(rng, design.participants)
    else:
        values = design.population.draw_parameters(rng, design.participants)
        parameters = [tuple(zip(design.population.parameters, (float(v) for v in row)))
                      for row in values]
        away = back = [None] * design.participants
    low, high = design.seconds
    # Rounded to 0.1 s for readable tables, and kept inside the requested range.
    seconds = np.clip(np.round(rng.uniform(low, high, design.participants), 1), low, high)
    session_seeds = [int(s.generate_state(1)[0]) for s in seeds_seq.spawn(design.participants)]
    width = max(3, len(str(design.participants)))
    return [Participant(id=f"P{i + 1:0{width}d}", index=i,
                        condition=design.conditions[conditions[i]],
                        gaze_switch_rate=None if away[i] is None else
                        long_run_switch_rate(float(away[i]), float(back[i])),
                        seconds=float(seconds[i]), seed=session_seeds[i],
                        look_away_rate=None if away[i] is None else float(away[i]),
                        look_back_rate=None if back[i] is None else float(back[i]),
                        model=model, parameters=parameters[i])
            for i in range(design.participants)]
