"""Gaze targeting: a 3D point -> neck and eye joint targets; look-away sampling.

Pure geometry in numpy. The head is described by ``HeadGeometry`` (where its axes
and eyes are, in the frame of the body it stands on); the world builds it from the
model once. Kinematic chain and signs (as in mjcf/head/head.xml):

    base --neck_pan (z)--> pan frame --tilt offset, neck_tilt (about -y)--> head
    head --eye offset, eye_pan (z)--> eye_tilt (about -y) --> gaze along +x

so pan angles are positive to the left and tilt angles positive upwards.

Eyes lead and the head follows, as in people: a target within the eyes'
comfortable range of the current head direction (``eye_only_range``, ~15-20 deg
in adults: Stahl 1999, "Amplitude of human head movements associated with
horizontal saccades") is reached with the eyes alone; beyond it the head turns by
the excess, so small shifts are mostly eyes and large shifts mostly neck. The rule
is idempotent: planning the same target again does not move the head further.

The eye targets are exact (with vergence) for the planned neck pose. While the
neck is still on its way, the PD controller's vestibulo-ocular coupling
(``controllers.pd.Coupling``) corrects them every physics step with the current
head pose: eye target = planned gaze - current head angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from controllers.errors import InvalidInput


@dataclass(frozen=True)
class HeadGeometry:
    """Where the head's joint axes and eyes are (metres, in the base frame).

    base_pos, base_rot: the base frame (the body the neck stands on) in the world,
        as a position and a 3x3 rotation matrix;
    pan_origin: the neck_pan axis origin in the base frame;
    tilt_offset: the neck_tilt axis origin in the neck_pan frame;
    eye_offsets: (n_eyes, 3) eye centres (eye pan/tilt axes cross there) in the
        head (neck_tilt) frame;
    neck_range, eye_range: (2, 2) rows (pan, tilt) of [low, high] in radians.
    """

    base_pos: np.ndarray
    base_rot: np.ndarray
    pan_origin: np.ndarray
    tilt_offset: np.ndarray
    eye_offsets: np.ndarray
    neck_range: np.ndarray = field(default_factory=lambda: np.array([[-np.pi, np.pi]] * 2))
    eye_range: np.ndarray = field(default_factory=lambda: np.array([[-np.pi, np.pi]] * 2))

    @cached_property
    def fixed(self) -> "_FixedGeometry":
        """The geometry as plain floats, for the scalar maths run twice a control step."""
        return _FixedGeometry(self)

    def head_pose(self, neck: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Head (neck_tilt frame) origin and rotation in the base frame for neck (pan, tilt)."""
        origin, r_head = self.fixed.head_pose(float(neck[0]), float(neck[1]))
        return np.array(origin), np.array(r_head)

    def eye_centres(self, neck: np.ndarray) -> np.ndarray:
        """(n_eyes, 3) eye centres in the base frame for neck (pan, tilt)."""
        origin, r_head = self.head_pose(neck)
        return origin + self.eye_offsets @ r_head.T


class _FixedGeometry:
    """A HeadGeometry's vectors as tuples of floats, and its kinematics on them.

    A control step plans two gazes; in Python floats a plan takes a few
    microseconds, where the same maths on 3-vectors in numpy took tens (the cost
    of each small array operation, not of the arithmetic).
    """

    def __init__(self, g: HeadGeometry):
        self.base_pos = tuple(float(v) for v in g.base_pos)
        self.base_rot = tuple(tuple(float(v) for v in row) for row in g.base_rot)
        self.pan_origin = tuple(float(v) for v in g.pan_origin)
        self.tilt_offset = tuple(float(v) for v in g.tilt_offset)
        self.eye_offsets = tuple(tuple(float(v) for v in e) for e in g.eye_offsets)
        # The eyes' midpoint height in the head frame (facing_angles).
        self.eye_height = float(np.mean(g.eye_offsets[:, 2]))
        self.neck_range = tuple(tuple(float(v) for v in row) for row in g.neck_range)
        self.eye_range = tuple(tuple(float(v) for v in row) for row in g.eye_range)

    def to_base(self, p) -> tuple[float, float, float]:
        """base_rot^T (p - base_pos)."""
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = self.base_rot
        x, y, z = (float(p[0]) - self.base_pos[0], float(p[1]) - self.base_pos[1],
                   float(p[2]) - self.base_pos[2])
        return (r00 * x + r10 * y + r20 * z, r01 * x + r11 * y + r21 * z,
                r02 * x + r12 * y + r22 * z)

    def head_pose(self, pan: float, tilt: float):
        """Head origin and rotation (nested tuples) in the base frame."""
        cp, sp = math.cos(pan), math.sin(pan)
        ox, oy, oz = self.tilt_offset
        px, py, pz = self.pan_origin
        origin = (px + cp * ox - sp * oy, py + sp * ox + cp * oy, pz + oz)
        return origin, pan_tilt_rotation(pan, tilt)

    def facing(self, t) -> tuple[float, float]:
        """facing_angles on a base-frame point."""
        px, py, pz = self.pan_origin
        x0, x1, x2 = t[0] - px, t[1] - py, t[2] - pz
        pan = math.atan2(x1, x0)
        c, s = math.cos(pan), math.sin(pan)
        ox, oy, oz = self.tilt_offset
        # rot_z(-pan) @ x - tilt_offset
        l0, l1, h = c * x0 + s * x1 - ox, c * x1 - s * x0 - oy, x2 - oz
        r = math.hypot(l0, l1)
        rho = math.hypot(r, h)
        c_z = self.eye_height
        if rho <= abs(c_z) + 1e-9:
            raise InvalidInput(f"gaze target {list(t)}: too close to the head's tilt axis")
        tilt = math.acos(min(max(c_z / rho, -1.0), 1.0)) - math.atan2(r, h)
        return pan, tilt

    def eyes(self, pan: float, tilt: float, t) -> list[tuple[float, float]]:
        """eye_angles on a base-frame point: [(pan, tilt)] per eye."""
        (ox, oy, oz), ((r00, r01, r02), (r10, r11, r12), (r20, r21, r22)) = self.head_pose(pan, tilt)
        x, y, z = t[0] - ox, t[1] - oy, t[2] - oz
        l0, l1, l2 = (r00 * x + r10 * y + r20 * z, r01 * x + r11 * y + r21 * z,
                      r02 * x + r12 * y + r22 * z)        # r_head^T (x - o)
        out = []
        for ex, ey, ez in self.eye_offsets:
            d0, d1, d2 = l0 - ex, l1 - ey, l2 - ez
            out.append((math.atan2(d1, d0), math.atan2(d2, math.hypot(d0, d1))))
        return out


def pan_tilt_rotation(pan: float, tilt: float):
    """rot_z(pan) @ rot_y(-tilt) as nested tuples: a frame whose +x points at (pan, tilt)."""
    cp, sp, ct, st = math.cos(pan), math.sin(pan), math.cos(tilt), math.sin(tilt)
    return ((cp * ct, -sp, -cp * st), (sp * ct, cp, -sp * st), (st, 0.0, ct))


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def pan_tilt_of(direction: np.ndarray) -> np.ndarray:
    """(pan, tilt) of a direction vector: azimuth about z from +x, elevation."""
    d = np.asarray(direction, dtype=float)
    return np.array([np.arctan2(d[1], d[0]), np.arctan2(d[2], np.hypot(d[0], d[1]))])


def direction_of(pan: float, tilt: float) -> np.ndarray:
    """Unit vector for (pan, tilt): the inverse of ``pan_tilt_of``."""
    return np.array([np.cos(tilt) * np.cos(pan), np.cos(tilt) * np.sin(pan), np.sin(tilt)])


def facing_angles(geom: HeadGeometry, target_base: np.ndarray) -> np.ndarray:
    """Neck (pan, tilt) that points the head's forward axis, from between the eyes, at target.

    Pan is exact because the eyes' midpoint lies in the head's x-z plane; tilt
    solves  h cos(t) - r sin(t) = c_z  for the midpoint's height c_z above the
    tilt axis (r, h: the target's distance and height from the tilt axis).
    """
    return np.array(geom.fixed.facing([float(v) for v in target_base]))


def eye_angles(geom: HeadGeometry, neck: np.ndarray, target_base: np.ndarray) -> np.ndarray:
    """(n_eyes, 2) eye (pan, tilt) that fixate target with the neck at (pan, tilt)."""
    return np.array(geom.fixed.eyes(float(neck[0]), float(neck[1]),
                                    [float(v) for v in target_base]))


def _head_share(e0: float, e1: float, eye_only_range: float) -> tuple[float, float]:
    """The head's part of a gaze shift: the excess of |eccentricity| over the eye-only range."""
    size = math.hypot(e0, e1)
    if size <= eye_only_range:
        return 0.0, 0.0
    scale = (size - eye_only_range) / size
    return e0 * scale, e1 * scale


def _clip(v: float, low_high: tuple[float, float]) -> float:
    return min(max(v, low_high[0]), low_high[1])


@dataclass(frozen=True)
class GazePlan:
    """Joint targets for one gaze target: neck (pan, tilt) and eyes (n_eyes, (pan, tilt))."""

    neck: np.ndarray
    eyes: np.ndarray
    reachable: bool  # False if an eye target had to be clipped to its range


class GazeController:
    """Plans neck and eye targets for gaze points, eyes first and the head following.

    Stateful only in the neck target it last planned (the head's "current
    direction" for the eyes-lead rule); ``reset`` sets it.
    """

    def __init__(self, geometry: HeadGeometry, eye_only_range: float = np.radians(15.0),
                 neck: np.ndarray | None = None):
        if not 0.0 <= eye_only_range < np.pi / 2:
            raise InvalidInput(f"eye_only_range: expected 0 <= x < pi/2 rad, found {eye_only_range}")
        self.geometry = geometry
        self.eye_only_range = float(eye_only_range)
        self.neck = np.zeros(2) if neck is None else np.array(neck, dtype=float)

    def reset(self, neck: np.ndarray) -> None:
        """Take ``neck`` (pan, tilt) as the head's current target direction."""
        self.neck = np.array(neck, dtype=float)

    def plan(self, target_world: np.ndarray) -> GazePlan:
        """Neck and eye targets to look at a world point, and remember the neck target."""
        g = self.geometry.fixed
        target = g.to_base(target_world)
        facing_pan, facing_tilt = g.facing(target)
        pan0, tilt0 = float(self.neck[0]), float(self.neck[1])
        share_pan, share_tilt = _head_share(facing_pan - pan0, facing_tilt - tilt0,
                                            self.eye_only_range)
        pan = _clip(pan0 + share_pan, g.neck_range[0])
        tilt = _clip(tilt0 + share_tilt, g.neck_range[1])
        eyes = g.eyes(pan, tilt, target)
        clipped = [(_clip(p, g.eye_range[0]), _clip(t, g.eye_range[1])) for p, t in eyes]
        # np.allclose's test, elementwise: clipping moved no eye target.
        reachable = all(abs(c - e) <= 1e-8 + 1e-5 * abs(e)
                        for ce, ee in zip(clipped, eyes) for c, e in zip(ce, ee))
        self.neck = np.array((pan, tilt))
        return GazePlan(neck=self.neck, eyes=np.array(clipped), reachable=reachable)


class LookAway:
    """Look-away targets as the original robot chose them.

    The original (the 2016 eye-contact robot) commanded a gaze offset from the
    face in a uniformly random direction (integer degrees) with a radius uniform
    on 64-96 of its +-128 gaze command, re-drawn on every switch to "away" and, while
    away, with probability 1/int(3 / dt) = 1/9 per 1/3-s control step. Here the
    radius is an angle between ``min_angle`` and ``max_angle`` from the direction
    to the face (defaults 22.5-33.75 deg: 64/128 and 96/128 of a +-45 deg range,
    which is an assumption about the original's command scale), so targets are
    always outside the cone of half-angle ``min_angle`` around the face.
    """

    def __init__(self, rng: np.random.Generator, min_angle: float = np.radians(22.5),
                 max_angle: float = np.radians(33.75), redraw_probability: float = 1.0 / 9.0):
        if not 0.0 < min_angle <= max_angle < np.pi / 2:
            raise InvalidInput(f"look-away angles: expected 0 < min <= max < pi/2 rad, "
                               f"found min {min_angle}, max {max_angle}")
        if not 0.0 <= redraw_probability <= 1.0:
            raise InvalidInput(f"redraw_probability: expected 0..1, found {redraw_probability}")
        self.rng = rng
        self.min_angle = float(min_angle)
        self.max_angle = float(max_angle)
        self.redraw_probability = float(redraw_probability)
        self._offset: tuple[float, float] | None = None  # (direction, radius) in rad
        self._away = False

    def draw(self) -> None:
        """Pick a new look-away offset."""
        direction = self.rng.uniform(0.0, 2.0 * np.pi)
        radius = self.rng.uniform(self.min_angle, self.max_angle)
        self._offset = (direction, radius)

    def step(self, away: bool, origin: np.ndarray, face: np.ndarray) -> np.ndarray | None:
        """Once per control step: the look-away point, or None when looking at the face.

        origin: where the robot looks from (its eyes' midpoint); face: the human's
        eyes. The point is at the face's distance, offset by the current offset.
        """
        if not away:
            self._away = False
            return None
        if not self._away:
            self.draw()
        elif self.rng.random() < self.redraw_probability:
            self.draw()
        self._away = True
        return self.target(origin, face)

    def target(self, origin: np.ndarray, face: np.ndarray) -> np.ndarray:
        """The point the current offset gives for this origin and face."""
        if self._offset is None:
            self.draw()
        direction, radius = self._offset
        ox, oy, oz = (float(v) for v in origin)
        ax, ay, az = float(face[0]) - ox, float(face[1]) - oy, float(face[2]) - oz
        dist = math.sqrt(ax * ax + ay * ay + az * az)
        if dist < 1e-6:
            raise InvalidInput("look-away: the face is at the robot's eyes")
        pan, tilt = math.atan2(ay, ax), math.atan2(az, math.hypot(ax, ay))
        # Tilt the face direction by exactly `radius` towards `direction` (0 = to the
        # face direction's left, pi/2 = up), in the face direction's own frame.
        local = (math.cos(radius), math.sin(radius) * math.cos(direction),
                 math.sin(radius) * math.sin(direction))
        frame = pan_tilt_rotation(pan, tilt)
        return np.array([o + dist * (r[0] * local[0] + r[1] * local[1] + r[2] * local[2])
                         for o, r in zip((ox, oy, oz), frame)])
