"""Targets that make PD-driven joints follow a trajectory: the PD's closed loop inverted.

A PD (controllers.pd) pulls each joint towards its target with a lag: given a moving
target it trails behind by about 2 zeta / omega (24 ms for the eyes), far too much
for a 30-100 ms saccade. For joints of mass matrix M and passive damping D driven by

    tau = Kp C (r - q) - Kd C qdot,     M qddot + D qdot = tau

(the Coriolis part cancelled by the PD's feed-forward, gravity by gravcomp), the
target r(t) that makes q(t) follow a wanted q*(t) exactly is

    r = q* + (Kp C)^-1 [ (Kd C + D) q*' + M q*'' ].

``TrackingReference`` holds the two matrices of that law, built once from the PD's
gains (coupling included, so the eyes' counter-rotation against the neck is part of
it) and the plant's M and D at a pose; ``targets`` turns a sampled trajectory into
the targets to feed the PD at each physics step. The PD itself is unchanged: it
tracks these targets as it tracks any. At rest (no velocity, no acceleration) the
target is the position itself.
"""

from __future__ import annotations

import numpy as np

from controllers.errors import InvalidInput


class TrackingReference:
    """The PD's inverse for n joints: targets from a wanted position, velocity and
    acceleration."""

    def __init__(self, kp_c: np.ndarray, kd_c: np.ndarray, damping: np.ndarray,
                 mass: np.ndarray):
        """kp_c, kd_c: (n, n) the PD's gains with its couplings folded in
        (controllers.pd.PDController's); damping: (n,) the joints' passive damping;
        mass: (n, n) the joints' block of the mass matrix (armature included)."""
        kp_c, kd_c, mass = (np.asarray(x, dtype=float) for x in (kp_c, kd_c, mass))
        damping = np.asarray(damping, dtype=float)
        n = kp_c.shape[0]
        for name, x, shape in (("kp_c", kp_c, (n, n)), ("kd_c", kd_c, (n, n)),
                               ("mass", mass, (n, n)), ("damping", damping, (n,))):
            if x.shape != shape or not np.all(np.isfinite(x)):
                raise InvalidInput(f"{name}: expected finite values of shape {shape}, found {x.shape}")
        try:
            inverse = np.linalg.inv(kp_c)
        except np.linalg.LinAlgError as exc:
            raise InvalidInput("kp_c: the PD's gains are singular: no target reaches a joint") from exc
        #: r = q + q' @ velocity_gain.T + q'' @ acceleration_gain.T
        self.velocity_gain = inverse @ (kd_c + np.diag(damping))
        self.acceleration_gain = inverse @ mass

    @property
    def n(self) -> int:
        return self.velocity_gain.shape[0]

    def targets(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                out: np.ndarray | None = None) -> np.ndarray:
        """(T, n) targets for (T, n) wanted positions, velocities and accelerations
        (into ``out`` if given)."""
        out = np.matmul(qd, self.velocity_gain.T, out=out)
        out += q
        out += qdd @ self.acceleration_gain.T
        return out
