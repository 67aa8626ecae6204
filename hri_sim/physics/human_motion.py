"""The human motion layer in the physics: each control step, the reference trajectory
the PD tracks over its physics steps.

``HumanMotionDriver`` feeds controllers.motion.HumanMotion the gaze controller's
targets once a control step, samples the wanted neck and eye trajectory at the
times the PD runs (the start of each physics step), turns it into PD targets with
controllers.tracking (the PD's closed loop inverted, from the world's own gains,
damping and mass matrix), and adds the lid targets: the lids follow the eyes'
reference tilt as they follow a fixed target (controllers.eyelids), and a
gaze-evoked blink joins the lids' schedule when a shift brings one. The rows are
``World.step``'s joint_targets; when nothing moves any more (a held fixation) there
are none, and the targets stay fixed as with the step motion.

The vestibulo-ocular reflex in space: controllers.motion takes the eyes in the head
as the gaze minus the head in joint angles, which is exact at both ends of a shift
only (a pan and a tilt do not add across the neck and the eye, and the eyes move
with the head): while the head finishes its turn, that gaze would drift by a degree
or two at about 20 deg/s. So while the head moves, the driver corrects the eyes
towards the angles that fixate the gaze point for the head's pose of the moment
(controllers.gaze.eye_angles), at ``KNOTS`` times a control step and linearly
between them, faded in with the saccade's progress (none at its start, all of it
once it has landed).

The rows are computed by hri_sim.physics.motion_kernel (compiled, one call a control
step), or, where it cannot be loaded, by the controllers' numpy code it reproduces
(``compiled=False``; the same rows to rounding).
"""

from __future__ import annotations

import numpy as np

from controllers.eyelids import LID_RANGE, Eyelids
from controllers.gaze import GazePlan, eye_angles
from controllers.motion import GazeShift, HumanMotion
from controllers.tracking import TrackingReference
from hri_sim.physics.world import EYES, NECK, STEERED


#: Where the eyes' exact counter-rotation is computed in a control step (and linear
#: between): 200 physics steps at 600 Hz, a knot every 20 (33 ms; the correction
#: changes over the head's 150-400 ms turn).
KNOTS = 11
#: A head that turns less than this over a control step needs no correction (rad,
#: 0.05 deg): the correction is a few percent of the head's turn (1.5 deg in a 25 deg
#: turn), so it would be below 0.005 deg; the face's small moves retarget the head
#: nearly every step.
HEAD_STILL_RAD = 8.7e-4


def _kernel():
    """The compiled row filler, or None where numba cannot compile or load it here."""
    try:
        from hri_sim.physics import motion_kernel
        return motion_kernel.fill_rows
    except Exception:  # noqa: BLE001 - any failure means: the numpy path
        return None


class HumanMotionDriver:
    """The reference rows of the neck, eyes and lids, one control step at a time."""

    def __init__(self, world, rng: np.random.Generator, lids: Eyelids, control_dt: float,
                 substeps: int, compiled: bool = True):
        self.world = world
        self.lids = lids
        self.motion = HumanMotion(world.targets[NECK], world.targets[EYES], rng=rng,
                                  step_s=control_dt, blink_durations=lids.duration_range)
        self.reference = TrackingReference(*world.tracking_model(STEERED[:6]))
        self._low, self._high = world.joint_range[STEERED[:6]].T.copy()
        self._rows = np.zeros((substeps, STEERED.size))
        self._wanted = tuple(np.zeros((substeps, 6)) for _ in range(3))
        # The PD runs at the start of each physics step (its target holds over the step).
        self._lead = world.physics_dt
        self._pd_times = np.zeros(substeps)
        self._fill = _kernel() if compiled else None
        self._no_table = np.zeros(2)
        self.geometry = world.head_geometry()
        self._offset = np.zeros((substeps, 4))       # the eyes' correction (rad)
        self._offset_rate = np.zeros((substeps, 4))  # and its rate (rad/s)

    @property
    def compiled(self) -> bool:
        return self._fill is not None

    def rows(self, t0: float, times: np.ndarray, plan: GazePlan,
             target_base=None) -> tuple[np.ndarray | None, np.ndarray]:
        """This control step's joint_targets (or None: the targets are set and stay), and
        the eyes' tilt targets the lids follow. t0: the step's start; times: the
        physics steps' end times (as the lids' schedule takes them); target_base: the
        gaze point in the head's base frame (for the eyes' exact counter-rotation;
        None: none)."""
        shift = self.motion.retarget(t0, plan.neck, plan.eyes)
        if shift is not None:
            self._evoke(shift)
        w = self.world
        if self.motion.still_from(t0):
            neck, eyes = self.motion.pose(t0)
            w.targets[NECK], w.targets[EYES] = neck, eyes
            return None, eyes[:, 1]
        np.subtract(times, self._lead, out=self._pd_times)
        self._counter_rotation(target_base)
        if self._fill is not None:
            self._fill_compiled(times)
        else:
            q, qd, qdd = self.motion.sample(self._pd_times, out=self._wanted)
            q[:, 2:] += self._offset
            qd[:, 2:] += self._offset_rate
            r = self.reference.targets(q, qd, qdd, out=self._rows[:, :6])
            np.clip(r, self._low, self._high, out=r)
            self._rows[:, 6:] = self.lids.targets(times, r[:, [3, 5]])
        return self._rows, self._rows[-1, [3, 5]]

    def _counter_rotation(self, target_base) -> None:
        """The eyes' correction over this step (``_offset``, ``_offset_rate``): zero
        unless the head moves in it."""
        t = self._pd_times
        head, gaze = self.motion.head, self.motion.gaze
        if target_base is None or t[0] >= head.end:
            self._offset[:] = 0.0
            self._offset_rate[:] = 0.0
            return
        knots = np.linspace(t[0], t[-1], KNOTS)
        necks = head.evaluate(knots)[0]
        if np.max(np.abs(necks[-1] - necks[0])) < HEAD_STILL_RAD:
            self._offset[:] = 0.0
            self._offset_rate[:] = 0.0
            return
        exact = np.array([eye_angles(self.geometry, n, target_base).ravel() for n in necks])
        correction = exact - (gaze.end - necks[:, [0, 1, 0, 1]])
        # Linear between the knots, its rate constant on each interval.
        rate = np.diff(correction, axis=0) / np.diff(knots)[:, None]
        where = np.clip(np.searchsorted(knots, t, "right") - 1, 0, KNOTS - 2)
        c = correction[where] + rate[where] * (t - knots[where])[:, None]
        w, dw, _ = gaze.progress(t)
        np.multiply(w[:, None], c, out=self._offset)
        np.multiply(dw[:, None], c, out=self._offset_rate)
        self._offset_rate += w[:, None] * rate[where]

    def _fill_compiled(self, times: np.ndarray) -> None:
        head, gaze, lids = self.motion.head, self.motion.gaze, self.lids
        profile = gaze.profile
        saccade = profile is not None
        self._fill(self._pd_times, head.coefficients, head.onset, head.duration, gaze.start,
                   gaze.delta, gaze.onset, gaze.duration, saccade,
                   profile.a if saccade else 0.0, profile.b if saccade else 0.0,
                   profile.density_scale if saccade else 0.0,
                   profile.position_table() if saccade else self._no_table,
                   self.reference.velocity_gain, self.reference.acceleration_gain,
                   self._low, self._high, lids.closure(times), lids.rest, lids.tilt_gain,
                   lids.closed, LID_RANGE[0], LID_RANGE[1], lids.enabled, self._offset,
                   self._offset_rate, self._rows)

    def _evoke(self, shift: GazeShift) -> None:
        if shift.blink_duration_s is not None:
            self.lids.evoke(shift.onset, shift.blink_duration_s)
