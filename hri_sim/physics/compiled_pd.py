"""A world's PD run inside MuJoCo's stepping: one ``mj_step(m, d, n)`` a chunk of steps.

``CompiledPD(world)`` binds a World's PD (gains and couplings, saturation, the
feed-forward ``qfrc_bias - qfrc_gravcomp`` of the actuated dofs, per-step lid
targets) to the compiled control callback of ``hri_sim.physics.pd_kernel``; ``step``
then advances n physics steps in one call into MuJoCo, the callback writing the
torques and copying the sensors of every step into the caller's record rows. The
kernel sets the targets of the joints its index array names from one row a step: the
lids by default; ``step(..., rows_for=...)`` names others for one call (a motion
layer's reference trajectory for the neck, the eyes and the lids), the kernel
unchanged.

Where the compiled code cannot be loaded (numba missing or failing on this
machine), ``load`` raises ``CompiledPDUnavailable`` with a one-line reason, and
the world falls back to the Python PD (controllers.pd), the reference.
"""

from __future__ import annotations

import sys
import threading

import mujoco
import numpy as np


class CompiledPDUnavailable(RuntimeError):
    """The compiled PD cannot be loaded here; the message says why, in one line."""


_kernel = None
_failure: str | None = None
_told = False
# MuJoCo's callback and the kernel's slot are one per process, and mj_step releases
# the GIL: worlds stepped from several threads take turns.
_stepping = threading.Lock()


def load():
    """The compiled kernel module (compiled or loaded from cache on first use)."""
    global _kernel, _failure
    if _kernel is None and _failure is None:
        try:
            from hri_sim.physics import pd_kernel
            pd_kernel.control.ctypes          # noqa: B018 - the machine code must link here
            _kernel = pd_kernel
        except Exception as exc:  # noqa: BLE001 - any failure means: use the Python PD
            text = str(exc).strip().splitlines()
            _failure = f"{type(exc).__name__}: {text[0] if text else 'no message'}"
    if _failure is not None:
        raise CompiledPDUnavailable(_failure)
    return _kernel


def tell_fallback_once(reason: str) -> None:
    """One line on stderr, the first time a world in this process falls back."""
    global _told
    if not _told:
        _told = True
        print(f"hri-sim: warning: the compiled PD cannot be used ({reason}); "
              f"using the Python PD (same results, slower)", file=sys.stderr)


class CompiledPD:
    """A World's PD law as MuJoCo's control callback."""

    def __init__(self, world):
        kernel = load()
        self._kernel = kernel
        self._callback = kernel.control.ctypes
        self._world = world
        self.bind()

    def bind(self) -> None:
        """(Re)read the world's PD and arrays into the header (after World.reset)."""
        k, w = self._kernel, self._world
        m, d, pd = w.model, w.data, w.pd
        if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            # RK4 evaluates the dynamics, and so the controller, 4 times a step.
            raise CompiledPDUnavailable("the RK4 integrator calls the controller 4 times a step")
        n = pd.n
        # Arrays whose addresses the header holds are kept alive here.
        self._arrays = arrays = {
            "kp": np.ascontiguousarray(pd._kp_c, dtype=float).ravel(),
            "kd": np.ascontiguousarray(pd._kd_c, dtype=float).ravel(),
            "tau_min": np.ascontiguousarray(pd.tau_min, dtype=float),
            "tau_max": np.ascontiguousarray(pd.tau_max, dtype=float),
            "qpos_idx": np.ascontiguousarray(w.qpos_idx, dtype=np.int64),
            "dof_idx": np.ascontiguousarray(w.dof_idx, dtype=np.int64),
            "ctrl_idx": np.ascontiguousarray(w.ctrl_idx, dtype=np.int64),
            "lid_idx": np.ascontiguousarray(w.lid_index, dtype=np.int64),
            "rows_idx": np.zeros(0, dtype=np.int64),    # step(rows_for=...)'s joints
            "err": np.zeros(n),
        }
        for name in ("targets", "torque"):
            a = getattr(w, name)
            if a.dtype != np.float64 or not a.flags.c_contiguous or a.shape != (n,):
                raise CompiledPDUnavailable(f"world.{name}: expected a contiguous float64 ({n},)")
        self._targets, self._torque = w.targets, w.torque
        h = np.zeros(k.HEADER, dtype=np.int64)
        h[k.DATA] = d._address
        h[k.N] = n
        h[k.NSENSORS] = m.nsensordata
        h[k.NLIDS] = arrays["lid_idx"].size
        for slot, array in ((k.QPOS, d.qpos), (k.QVEL, d.qvel), (k.BIAS, d.qfrc_bias),
                            (k.GRAVCOMP, d.qfrc_gravcomp), (k.CTRL, d.ctrl),
                            (k.SENSORS, d.sensordata), (k.KP, arrays["kp"]), (k.KD, arrays["kd"]),
                            (k.TAU_MIN, arrays["tau_min"]), (k.TAU_MAX, arrays["tau_max"]),
                            (k.TARGET, w.targets), (k.TORQUE, w.torque),
                            (k.QPOS_IDX, arrays["qpos_idx"]), (k.DOF_IDX, arrays["dof_idx"]),
                            (k.CTRL_IDX, arrays["ctrl_idx"]), (k.LID_IDX, arrays["lid_idx"]),
                            (k.ERR, arrays["err"])):
            h[slot] = array.ctypes.data
        self._header = h

    def step(self, n: int, lid_targets: np.ndarray | None, record: np.ndarray | None,
             rows_for: np.ndarray | None = None) -> None:
        """n physics steps in one mj_step call; lid_targets (n, lids), record (n, nsensordata).
        rows_for: the joints (positions in the PD vectors) whose targets the rows set,
        instead of the lids, for this call; lid_targets is then (n, len(rows_for))."""
        k, w, h = self._kernel, self._world, self._header
        if w.targets is not self._targets or w.torque is not self._torque:
            self.bind()
            h = self._header
        if rows_for is not None:
            idx = self._arrays["rows_idx"]
            if not np.array_equal(idx, rows_for):
                idx = self._arrays["rows_idx"] = np.ascontiguousarray(rows_for, dtype=np.int64)
            h[k.LID_IDX], h[k.NLIDS] = idx.ctypes.data, idx.size
        lids = None if lid_targets is None else np.ascontiguousarray(lid_targets, dtype=np.float64)
        rows = record
        if record is not None and (record.dtype != np.float64 or not record.flags.c_contiguous):
            rows = np.empty(record.shape)
        h[k.STEP] = 0
        h[k.NSTEPS] = n
        h[k.LID_ROWS] = 0 if lids is None else lids.ctypes.data
        h[k.RECORD] = 0 if rows is None else rows.ctypes.data
        with _stepping:
            previous = mujoco.get_mjcb_control()
            k.SLOT[0] = h.ctypes.data
            mujoco.set_mjcb_control(self._callback)
            try:
                mujoco.mj_step(w.model, w.data, n)
            finally:
                mujoco.set_mjcb_control(previous)
                k.SLOT[0] = 0
                h[k.LID_ROWS] = h[k.RECORD] = 0
                if rows_for is not None:        # the lids again, as bound
                    h[k.LID_IDX] = self._arrays["lid_idx"].ctypes.data
                    h[k.NLIDS] = self._arrays["lid_idx"].size
        if h[k.STEP] != n:
            raise RuntimeError(f"compiled PD: the control callback ran {h[k.STEP]} times "
                               f"in {n} physics steps")
        if rows is not record:
            record[:] = rows
