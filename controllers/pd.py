"""PD joint control: torques from joint targets, every physics step, without allocation.

    tau = Kp (q* - q) - Kd qdot + tau_ff,   saturated to [tau_min, tau_max]

tau_ff is the caller's gravity (and Coriolis) feed-forward, e.g. MuJoCo's
``qfrc_bias`` for the actuated dofs; this module knows nothing about MuJoCo.

Gains come per joint kind (``neck_pan``, ``eye_tilt``, ``eyelid``, ...) as a closed-loop
bandwidth and damping ratio, turned into Kp and Kd with each joint's own inertia, so
they stay right when a mass in the MJCF changes.

Coupling lets one joint's target follow another joint's tracking error, so the
vestibulo-ocular reflex and lid-eye coordination run at the physics rate:
``Coupling(dst, src, gain)`` adds ``gain * (q*_src - q_src)`` to dst's target (and
``gain * qdot_src`` to the velocity it damps). With dst an eye and src the neck
joint about the same axis (gain 1), the eye's target becomes "planned gaze minus
the current head angle": the eyes hold the gaze while the head is still turning.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from controllers.errors import InvalidInput


@dataclass(frozen=True)
class KindGains:
    """Closed-loop bandwidth (rad/s) and damping ratio for one joint kind."""

    omega: float
    zeta: float = 1.0


# Bandwidths: fast enough for the motion each kind makes in a person, slow enough
# for a 500 Hz loop (omega * dt <= 0.3; the explicit PD is stable to ~2/dt).
#  - eyes: a 20 deg human saccade takes ~60-70 ms (Bahill et al. 1975, main
#    sequence); omega 70 rad/s with zeta 0.85 reaches 90 % in ~45 ms;
#  - eyelids: a blink closes in ~70-100 ms (Evinger et al. 1991), and even a
#    100 ms blink must bring the lids together; omega 140;
#  - neck: head movements in gaze shifts are 3-5x slower than the eyes
#    (Guitton & Volle 1987); omega 20;
#  - the mannequin's neck: a person turning to look, omega 12.
DEFAULT_KIND_GAINS: dict[str, KindGains] = {
    "neck_pan": KindGains(omega=20.0, zeta=1.0),
    "neck_tilt": KindGains(omega=20.0, zeta=1.0),
    "eye_pan": KindGains(omega=70.0, zeta=0.85),
    "eye_tilt": KindGains(omega=70.0, zeta=0.85),
    "eyelid": KindGains(omega=140.0, zeta=0.9),
    "human_neck_pan": KindGains(omega=12.0, zeta=1.0),
    "human_neck_tilt": KindGains(omega=12.0, zeta=1.0),
}


@dataclass(frozen=True)
class Coupling:
    """Joint ``dst``'s target follows joint ``src``'s tracking error, times ``gain``."""

    dst: int
    src: int
    gain: float = 1.0


def gains_from_bandwidth(inertia: np.ndarray, omega: np.ndarray,
                         zeta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kp = J omega^2, Kd = 2 zeta omega J for joints of (effective) inertia J."""
    inertia = np.asarray(inertia, dtype=float)
    omega = np.asarray(omega, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    if np.any(inertia <= 0):
        raise InvalidInput(f"inertia: expected positive values, found {inertia}")
    return inertia * omega**2, 2.0 * zeta * omega * inertia


def kind_gains(kinds: Sequence[str], inertia: np.ndarray,
               table: Mapping[str, KindGains] = DEFAULT_KIND_GAINS
               ) -> tuple[np.ndarray, np.ndarray]:
    """Kp and Kd per joint from its kind's bandwidth and the joint's inertia."""
    missing = sorted({k for k in kinds if k not in table})
    if missing:
        raise InvalidInput(f"joint kinds {missing}: no gains; known kinds {sorted(table)}")
    omega = np.array([table[k].omega for k in kinds])
    zeta = np.array([table[k].zeta for k in kinds])
    return gains_from_bandwidth(inertia, omega, zeta)


class PDController:
    """Saturated PD with feed-forward over n joints, allocation-free per call."""

    def __init__(self, kp: np.ndarray, kd: np.ndarray, tau_min: np.ndarray,
                 tau_max: np.ndarray, couplings: Sequence[Coupling] = ()):
        self.kp = np.array(kp, dtype=float)
        self.kd = np.array(kd, dtype=float)
        self.tau_min = np.array(tau_min, dtype=float)
        self.tau_max = np.array(tau_max, dtype=float)
        n = self.kp.size
        for name, arr in (("kd", self.kd), ("tau_min", self.tau_min), ("tau_max", self.tau_max)):
            if arr.shape != (n,):
                raise InvalidInput(f"{name}: expected shape ({n},), found {arr.shape}")
        if np.any(self.tau_min > self.tau_max):
            raise InvalidInput("tau_min: expected tau_min <= tau_max for every joint")
        # The coupling as a matrix C = I + sum gain * e_dst e_src^T acting on the
        # error and velocity vectors; folded with the gains into two n x n matrices
        # so a call is two mat-vecs and a few element-wise ops.
        c = np.eye(n)
        for cp in couplings:
            if not (0 <= cp.dst < n and 0 <= cp.src < n) or cp.dst == cp.src:
                raise InvalidInput(f"coupling {cp}: expected two different joints in 0..{n - 1}")
            c[cp.dst, cp.src] += cp.gain
        self.coupling_matrix = c
        self._kp_c = self.kp[:, None] * c
        self._kd_c = self.kd[:, None] * c
        self._err = np.zeros(n)
        self._damp = np.zeros(n)

    @property
    def n(self) -> int:
        return self.kp.size

    def torque(self, q: np.ndarray, qdot: np.ndarray, target: np.ndarray,
               feedforward: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write the saturated torques for state (q, qdot) and targets into ``out``."""
        err, damp = self._err, self._damp
        np.subtract(target, q, out=err)
        np.matmul(self._kp_c, err, out=out)
        np.matmul(self._kd_c, qdot, out=damp)
        np.subtract(out, damp, out=out)
        np.add(out, feedforward, out=out)
        np.minimum(out, self.tau_max, out=out)
        np.maximum(out, self.tau_min, out=out)
        return out
