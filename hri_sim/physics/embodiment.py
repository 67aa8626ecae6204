"""What turns the robot's gaze decision into (measured) behaviour.

``advance(robot_looks, human_looks)`` runs one control step of the body and says
what really happened: the fraction of the step in eye contact (the robot's eyes
on the person's eyes), in mutual gaze, the blinks that started, and what the person
saw: the fraction of the step in eye contact with both pupils in view (no lid
covering them, as in a blink).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class StepOutcome:
    eye_contact: float          # fraction of the step's physics steps
    mutual_gaze: float          # ... in eye contact while the person's face points at the robot's eyes
    blinks_started: int
    # ... in eye contact with both pupils uncovered: the robot seen looking (None: as
    # eye_contact, a body without lids)
    seen_looking: float | None = None

    def robot_seen(self) -> int:
        """Whether the person saw the robot looking at them: for most of the step."""
        seen = self.eye_contact if self.seen_looking is None else self.seen_looking
        return int(seen > 0.5)


class Embodiment(Protocol):
    """A robot body. world: its MuJoCo world (None without physics); attach_recorder:
    have it feed a recording (poses, joints, frames) while stepping; advance: one
    control step; stats and series: what the body itself measured over the session
    (a networked robot's link figures), merged into the summary and the recording;
    a simulated body measures nothing beyond the session's own signals."""

    world: object | None

    def attach_recorder(self, recorder, physics_hz: float) -> None: ...

    def advance(self, robot_looks: int, human_looks: int) -> StepOutcome: ...

    def stats(self) -> dict: ...

    def series(self) -> dict: ...


class _NothingOfItsOwn:
    """The simulated bodies' stats and series: none beyond the session's signals."""

    def stats(self) -> dict:
        return {}

    def series(self) -> dict:
        return {}


class KinematicBody(_NothingOfItsOwn):
    """No physics: the decision is the gaze (for statistics tests and comparison)."""

    world = None

    def attach_recorder(self, recorder, physics_hz: float) -> None:
        """Nothing to sample: a kinematic session's recording holds its signals alone."""

    def advance(self, robot_looks: int, human_looks: int) -> StepOutcome:
        contact = float(robot_looks)
        return StepOutcome(eye_contact=contact, mutual_gaze=contact * human_looks, blinks_started=0,
                           seen_looking=contact)


class PhysicalBody(_NothingOfItsOwn):
    """The MuJoCo head and mannequin: gaze targets -> PD torques -> measured eye contact.

    Once per control step (name look-ups allowed): the robot's gaze target (the
    person's eyes, or the look-away point) becomes neck and eye targets, the
    person's head turns to the robot's eyes or away, and the step's lid targets
    are scheduled. Then every physics step runs the PD and samples the eye
    cameras' axes, from which realised eye contact is measured per physics step.

    motion (controllers.motion.MOTIONS): ``step``, the targets jump and the PD moves
    as fast as it can; ``human``, a motion layer between the targets and the PD
    (hri_sim.physics.human_motion): saccades on the human main sequence, the head's
    share on a smooth turn, gaze-evoked blinks, and a listener's look-aways
    (controllers.aversion) held with drift instead of the original robot's re-draws.
    """

    # The person looks away at 25-45 deg from the robot's eyes (an assumption: far
    # enough off that the face clearly points elsewhere, as when recalling one's week).
    HUMAN_AWAY_DEG = (25.0, 45.0)
    # An upper lid's edge is 24 deg above its eye's axis with the lid at 0 and the eye
    # level (mjcf/head/README.md); lid angles close it, eye tilt raises the axis, so the
    # lid covers the pupil's centre once lid + tilt reaches 24 deg.
    PUPIL_COVERED_RAD = float(np.radians(24.0))

    def __init__(self, world, *, rng: np.random.Generator, control_dt: float, substeps: int,
                 eyelids: bool = True, tolerance_deg: float = 5.0, motion: str = "step"):
        from controllers.eyelids import Eyelids
        from controllers.gaze import GazeController, LookAway
        from controllers.motion import check_motion
        from hri_sim.physics import world as world_module

        self.world = world
        self.control_dt = control_dt
        self.substeps = substeps
        self.motion = check_motion(motion)
        look_rng, lid_rng, human_rng = rng.spawn(3)
        self.lids = Eyelids(lid_rng, enabled=eyelids)
        self.driver = None
        if motion == "human":
            from controllers.aversion import ListenerAversion
            from controllers.main_sequence import EYE_ONLY_RANGE_DEG
            from hri_sim.physics.human_motion import HumanMotionDriver
            self.gaze = GazeController(world.head_geometry(),
                                       eye_only_range=np.radians(EYE_ONLY_RANGE_DEG),
                                       neck=world.targets[world_module.NECK])
            self.look_away = ListenerAversion(look_rng, step_s=control_dt)
            # Its own stream, spawned after the three above (which draw as without it).
            self.driver = HumanMotionDriver(world, rng.spawn(1)[0], self.lids, control_dt,
                                            substeps)
        else:
            self.gaze = GazeController(world.head_geometry())
            self.look_away = LookAway(look_rng)
        self.human_gaze = GazeController(world.human_head_geometry(), eye_only_range=0.0)
        low, high = np.radians(self.HUMAN_AWAY_DEG)
        self.human_away = LookAway(human_rng, min_angle=low, max_angle=high)
        self._blinks_seen = 0
        self._cos_tolerance = float(np.cos(np.radians(tolerance_deg)))
        # The gaze sensors (hri_sim.physics.world.GAZE_SENSORS), one row per physics step.
        self._sensors = np.zeros((substeps, world.model.nsensordata))
        self._offsets = world.physics_dt * np.arange(1, substeps + 1)   # physics step times in a step
        self._aims = np.zeros((substeps, 3, 3))     # what each gaze camera should point at
        self._neck, self._eyes = world_module.NECK, world_module.EYES
        slices = world.sensor_slices()
        lids = [slices[name].start for name in world_module.LID_SENSORS]
        self._lid_rows, self._tilt_rows = np.array(lids[:2]), np.array(lids[2:])
        self._human_neck = world_module.HUMAN_NECK
        self._step_index = 0
        self._physics_steps = 0
        self.recorder = None
        self.trace = None

    def attach_recorder(self, recorder, physics_hz: float) -> None:
        """Sample poses, joints and camera frames for a recording while stepping."""
        recorder.attach(self.world, physics_hz)
        self.recorder = recorder

    def attach_trace(self, trace) -> None:
        """Hand every control step's sensor rows to a hri_sim.physics.gaze_trace.GazeTrace."""
        self.trace = trace

    @classmethod
    def from_config(cls, config, rng: np.random.Generator) -> "PhysicalBody":
        from hri_sim.physics.world import World
        world = World(config.scene, physics_dt=1.0 / config.physics_hz,
                      lid_follow_gain=1.0 if config.eyelids else 0.0, pd=config.pd)
        return cls(world, rng=rng, control_dt=config.model().dt, substeps=config.substeps,
                   eyelids=config.eyelids, tolerance_deg=config.eye_contact_tolerance_deg,
                   motion=config.motion)

    def _aim(self, robot_looks: int, human_looks: int):
        """Plan this control step's gaze and set the person's neck target; with the step
        motion, set the robot's joint targets too. Returns the robot's plan."""
        w = self.world
        face, robot_eyes = w.human_eye_position(), w.eyes_midpoint()
        away = self.look_away.step(not robot_looks, robot_eyes, face)
        self._gaze_point = face if away is None else away
        plan = self.gaze.plan(self._gaze_point)
        if self.driver is None:
            w.targets[self._neck] = plan.neck
            w.targets[self._eyes] = plan.eyes
        human_away = self.human_away.step(not human_looks, face, robot_eyes)
        human_plan = self.human_gaze.plan(robot_eyes if human_away is None else human_away)
        w.targets[self._human_neck] = human_plan.neck
        return plan

    def advance(self, robot_looks: int, human_looks: int) -> StepOutcome:
        w = self.world
        plan = self._aim(robot_looks, human_looks)
        t0 = self._step_index * self.control_dt
        times = t0 + self._offsets
        joint_rows, eye_tilt = None, plan.eyes[:, 1]
        if self.driver is not None:
            joint_rows, eye_tilt = self.driver.rows(
                t0, times, plan, self.gaze.geometry.fixed.to_base(self._gaze_point))
        lid_targets = self.lids.targets(times, eye_tilt) if joint_rows is None else None
        rows = self._sensors
        recorder = self.recorder
        # Step in chunks that end where the recorder samples (one chunk without one).
        every = recorder.sample_every if recorder is not None else self.substeps
        k = 0
        while k < self.substeps:
            n = min(every - self._physics_steps % every, self.substeps - k)
            if joint_rows is None:
                w.step(n, lid_targets[k:k + n], record=rows[k:k + n])
            else:
                w.step(n, record=rows[k:k + n], joint_targets=joint_rows[k:k + n])
            k += n
            self._physics_steps += n
            if recorder is not None and self._physics_steps % every == 0:
                # Stamped with the control step its time falls in.
                t = w.data.time
                recorder.on_sample(self._physics_steps, t, int(t / self.control_dt + 1e-9))
        if self.trace is not None:
            self.trace.add(times, rows)
        # A camera looks along its -z axis; cameras: left eye, right eye, person's view.
        # The robot's eye cameras aim at the person's eyes, the person's view at the
        # midpoint of the robot's eye centres: all three tested in one pass.
        gaze = rows[:, 0:9].reshape(-1, 3, 3)
        origin = rows[:, 9:18].reshape(-1, 3, 3)
        sites = rows[:, 18:27].reshape(-1, 3, 3)     # person's eyes, robot's eye centres
        aims = self._aims
        aims[:, :2] = sites[:, :1]
        np.add(sites[:, 1], sites[:, 2], out=aims[:, 2])
        aims[:, 2] *= 0.5                                   # the robot's eyes' midpoint
        within = self._within_tolerance(gaze, origin, aims)
        robot_contact = within[:, 0] & within[:, 1]
        person_looks = within[:, 2]
        covered = rows[:, self._lid_rows] + rows[:, self._tilt_rows] >= self.PUPIL_COVERED_RAD
        pupils_seen = ~(covered[:, 0] | covered[:, 1])
        self._step_index += 1
        blinks = self.lids.count(times[-1])
        started, self._blinks_seen = blinks - self._blinks_seen, blinks
        steps = len(robot_contact)
        return StepOutcome(eye_contact=np.count_nonzero(robot_contact) / steps,
                           mutual_gaze=np.count_nonzero(robot_contact & person_looks) / steps,
                           blinks_started=started,
                           seen_looking=np.count_nonzero(robot_contact & pupils_seen) / steps)

    def _within_tolerance(self, zaxis: np.ndarray, origin: np.ndarray, target: np.ndarray) -> np.ndarray:
        """(steps, cams) whether each camera, looking along -zaxis from origin, points at
        its target within the eye-contact tolerance. All (steps, cams, 3)."""
        to_target = target - origin
        distance = np.sqrt((to_target * to_target).sum(axis=2))
        # cos(angle) >= cos(tolerance), with the cosine's division multiplied out
        return -(zaxis * to_target).sum(axis=2) >= self._cos_tolerance * distance
