"""The world: mjcf/scene.xml in MuJoCo, PD-driven joints, and named read-outs.

The scene is package data of the top-level ``mjcf`` package (``SCENE_PATH``). Its
moving bodies compensate their own gravity (gravcomp); the PD's feed-forward is
``pd_feedforward``: qfrc_bias - qfrc_gravcomp for the actuated dofs. As gravity
then changes nothing in the motion, ``World`` skips it (``gravity_skipped``): the
bias is the Coriolis part alone and qfrc_gravcomp is 0.

``World`` loads the scene, builds the actuated joints' index arrays once, and
steps the physics with the PD every physics step (``step``): by default compiled,
as MuJoCo's control callback (hri_sim.physics.compiled_pd: one ``mj_step(m, d, n)`` a
chunk of steps), or ``pd="python"``, ``controllers.pd`` between ``mj_step1`` and
``mj_step2`` (the reference; same law, same results to rounding). Targets
are a plain array (``targets``) addressed by the index constants below; the
read-outs (eye positions, gaze directions, realised eye contact, ...) do name
look-ups and are meant for once per control step, not the physics loop.

Timing, CPU time a physics step on the 2-core development machine (MuJoCo 4.0.1,
this scene: 10 hinges, 40 geoms, collision detection off), with the lid rows and
sensor records of a session, while other work was running: the compiled PD 4.0 us
(mj_step with the callback), the Python PD 10.3 us (mj_step1, PD, mj_step2). At
600 Hz (the default) a 90 s session is 54,000 physics steps; at twice the rate
the 20 deg gaze step response changes by 2 ms (tests/test_gaze_step_response.py).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping

import numpy as np

import mujoco

from mjcf import model_path
from controllers.gaze import HeadGeometry
from controllers.pd import DEFAULT_KIND_GAINS, Coupling, KindGains, PDController, kind_gains
from controllers.errors import InvalidInput
from hri_sim.infra.errors import InputFileError

# The installed models (package data of the top-level ``mjcf`` package).
SCENE_PATH = model_path("scene.xml")

# The actuated joints, in the order of the PD vectors (and of the scene's actuators).
JOINTS: tuple[str, ...] = (
    "neck_pan", "neck_tilt",
    "left_eye_pan", "left_eye_tilt", "right_eye_pan", "right_eye_tilt",
    "left_upper_lid", "right_upper_lid",
    "human_neck_pan", "human_neck_tilt",
)
KIND: dict[str, str] = {
    "neck_pan": "neck_pan", "neck_tilt": "neck_tilt",
    "left_eye_pan": "eye_pan", "right_eye_pan": "eye_pan",
    "left_eye_tilt": "eye_tilt", "right_eye_tilt": "eye_tilt",
    "left_upper_lid": "eyelid", "right_upper_lid": "eyelid",
    "human_neck_pan": "human_neck_pan", "human_neck_tilt": "human_neck_tilt",
}
# Positions in the PD vectors (targets, q, torques).
NECK = np.array([0, 1])                 # neck_pan, neck_tilt
EYES = np.array([[2, 3], [4, 5]])       # (left, right) x (pan, tilt)
LIDS = np.array([6, 7])                 # left, right upper lid
HUMAN_NECK = np.array([8, 9])           # human_neck_pan, human_neck_tilt
#: The joints a motion layer steers every physics step (``World.step``'s joint_targets):
#: the neck, the eyes and the lids, JOINTS[0:8].
STEERED = np.arange(8)
EYE_NAMES = ("left", "right")

# The scene's gaze sensors, in order (mjcf/scene.xml): camera z axes, camera
# positions, then the eye centres. A body samples them every physics step.
GAZE_CAMERAS = ("left_eye", "right_eye", "human_view")
GAZE_SITES = ("human_eyes", "left_eye_center", "right_eye_center")
GAZE_SENSORS = tuple(f"{c}_zaxis" for c in GAZE_CAMERAS) + tuple(f"{c}_pos" for c in GAZE_CAMERAS) \
    + tuple(f"{s}_pos" for s in GAZE_SITES)
# The head's joints with a position sensor ``{joint}_q`` each (mjcf/scene.xml), in the
# order a motion trace keeps them (hri_sim.physics.gaze_trace).
JOINT_SENSORS = ("neck_pan", "neck_tilt", "left_eye_pan", "left_eye_tilt", "right_eye_pan",
                 "right_eye_tilt", "left_upper_lid", "right_upper_lid")
# Of those, the angles a lid covers a pupil by: upper lids, then eye tilts, in
# EYE_NAMES order; a body reads them every physics step.
LID_SENSORS = tuple(f"{joint}_q" for joint in ("left_upper_lid", "right_upper_lid",
                                               "left_eye_tilt", "right_eye_tilt"))

DEFAULT_PHYSICS_DT = 0.002
DEFAULT_EYE_CONTACT_DEG = 5.0  # the "cone of gaze" people accept as eye contact is
#                                about +-4-5 deg at 1 m (Gamer & Hecht 2007)


def pd_feedforward(qfrc_bias: np.ndarray, qfrc_gravcomp: np.ndarray,
                   out: np.ndarray) -> np.ndarray:
    """The PD's feed-forward for the actuated dofs: qfrc_bias - qfrc_gravcomp, into out.

    The models' moving bodies have gravcomp="1", so MuJoCo cancels gravity passively
    (qfrc_gravcomp, part of qfrc_passive); what is left of the bias for the motors
    to cancel is the Coriolis and centrifugal part. The only definition of the
    feed-forward: World.step and any other PD implementation use exactly this.
    """
    return np.subtract(qfrc_bias, qfrc_gravcomp, out)


def gravity_fully_compensated(model: mujoco.MjModel) -> bool:
    """Whether every body that can move (a joint on its path to the world) has gravcomp 1."""
    moving = np.zeros(model.nbody, dtype=bool)
    for b in range(1, model.nbody):   # parents come before their children
        moving[b] = model.body_dofnum[b] > 0 or moving[model.body_parentid[b]]
    return bool(np.all(model.body_gravcomp[moving] == 1.0))


def load_model(path: Path | str | None = None) -> mujoco.MjModel:
    """The compiled scene, or an InvalidInput that says which file and what is wrong."""
    path = Path(path) if path is not None else SCENE_PATH
    if not path.is_file():
        where = ("the installed hri-sim's package data is incomplete: reinstall hri-sim"
                 if path == SCENE_PATH else "expected a path to an MJCF scene file")
        raise InputFileError(f"MJCF scene {path}: no such file ({where})")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # MuJoCo reports XML and compile errors as ValueError
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "unknown error"
        missing = re.search(r"Error opening file '([^']+)'", first)
        if missing:  # MuJoCo's path is one of the places it tried: name the file itself
            raise InputFileError(f"MJCF scene {path}: cannot be loaded: a file it uses is missing or "
                            f"unreadable: {Path(missing.group(1)).name}") from exc
        raise InputFileError(f"MJCF scene {path}: cannot be loaded: {first}") from exc


def scene_cameras(path: Path | str | None = None) -> tuple[str, ...]:
    """The names of a scene's cameras (the scene compiled once to read them)."""
    model = load_model(path)
    return tuple(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam))


PD_CHOICES = ("compiled", "python")


def _span(idx: np.ndarray) -> slice | np.ndarray:
    """A slice when idx is a contiguous ascending range (so reads are views), else idx."""
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + idx.size)
    return idx


class World:
    """The MuJoCo scene with PD joint control and named read-outs."""

    def __init__(self, path: Path | str | None = None, *, physics_dt: float = DEFAULT_PHYSICS_DT,
                 gains: Mapping[str, KindGains] = DEFAULT_KIND_GAINS, vor: bool = True,
                 lid_follow_gain: float = 1.0, keyframe: str | None = "home",
                 pd: str = "compiled"):
        """
        physics_dt: the physics timestep (s); the PD runs every step;
        gains: closed-loop bandwidth per joint kind (controllers.pd);
        vor: eyes hold the gaze while the neck moves (eye targets corrected every
            step by the neck's tracking error);
        lid_follow_gain: upper lids follow their eye's tilt every step (0 = off; use
            0 with Eyelids(enabled=False), the condition with the lid motors lost);
        keyframe: the keyframe to start from (None: the model's qpos0);
        pd: "compiled" (MuJoCo's control callback; falls back to "python", saying so
            once on stderr, where it cannot load: see ``pd_mode``, ``pd_fallback``)
            or "python" (controllers.pd, the reference).
        """
        if pd not in PD_CHOICES:
            raise InvalidInput(f"pd: expected one of {', '.join(PD_CHOICES)}, got {pd!r}")
        if not 0.0 < physics_dt <= 0.01:
            raise InvalidInput(f"physics_dt: expected 0 < dt <= 0.01 s, found {physics_dt}")
        self.scene_path = Path(path) if path is not None else SCENE_PATH
        self.model = load_model(path)
        self.model.opt.timestep = physics_dt
        # Every moving body cancels its own gravity (gravcomp="1" in the models), so
        # gravity changes nothing in the motion: skip it (no gravity term in qfrc_bias,
        # no gravcomp pass; qfrc_gravcomp is then 0). The same motion to 1e-16 rad,
        # about 1 us a physics step cheaper; pd_feedforward is unchanged.
        self.gravity_skipped = gravity_fully_compensated(self.model)
        if self.gravity_skipped:
            self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_GRAVITY
        self.data = mujoco.MjData(self.model)
        m = self.model

        self.joint_names = JOINTS
        self.kinds = tuple(KIND[j] for j in JOINTS)
        try:
            jnt = np.array([m.joint(j).id for j in JOINTS])
            act = np.array([m.actuator(f"{j}_motor").id for j in JOINTS])
        except KeyError as exc:
            raise InputFileError(f"MJCF scene: a joint or motor is missing ({exc}); expected "
                            f"joints {list(JOINTS)}, each with a <joint>_motor") from exc
        if np.any(m.jnt_type[jnt] != mujoco.mjtJoint.mjJNT_HINGE):
            raise InputFileError("MJCF scene: every actuated joint must be a hinge")
        if np.any(m.actuator_trnid[act, 0] != jnt):
            raise InputFileError("MJCF scene: each <joint>_motor must drive its own joint")
        names = [m.sensor(i).name for i in range(m.nsensor)]
        expected = GAZE_SENSORS + LID_SENSORS
        if tuple(names[:len(expected)]) != expected \
                or m.nsensordata < 3 * len(GAZE_SENSORS) + len(LID_SENSORS):
            raise InputFileError(f"MJCF scene: expected the gaze sensors {list(expected)} first, "
                            f"in that order (see mjcf/scene.xml)")
        self.qpos_idx = m.jnt_qposadr[jnt].copy()
        self.dof_idx = m.jnt_dofadr[jnt].copy()
        self.ctrl_idx = act
        self._q = _span(self.qpos_idx)
        self._qd = _span(self.dof_idx)
        self._u = _span(self.ctrl_idx)
        self.joint_range = m.jnt_range[jnt].copy()

        self.lid_index = LIDS.copy()
        self.targets = np.zeros(len(JOINTS))
        self.torque = np.zeros(len(JOINTS))
        self._feedforward = np.zeros(len(JOINTS))
        self._site_ids: dict[str, int] = {}
        self.pd_requested = pd
        self.pd_mode = pd                    # the PD that runs
        self.pd_fallback: str | None = None  # why the compiled PD does not, if it does not
        self._compiled = None
        self._vor = vor
        self._lid_follow_gain = float(lid_follow_gain)
        self._gains = gains
        self.reset(keyframe)

    # -- set-up ------------------------------------------------------------------

    def reset(self, keyframe: str | None = "home") -> None:
        """Back to a keyframe (or qpos0), targets = that pose, PD rebuilt for it."""
        m, d = self.model, self.data
        if keyframe is None:
            mujoco.mj_resetData(m, d)
        else:
            try:
                key = m.key(keyframe).id
            except KeyError as exc:
                raise InvalidInput(f"keyframe {keyframe!r}: not in the scene") from exc
            mujoco.mj_resetDataKeyframe(m, d, key)
        mujoco.mj_forward(m, d)
        self.targets[:] = d.qpos[self.qpos_idx]
        self.pd = self._build_pd()
        if self.pd_mode == "compiled":
            self._bind_compiled_pd()

    def _bind_compiled_pd(self) -> None:
        from hri_sim.physics.compiled_pd import CompiledPD, CompiledPDUnavailable, tell_fallback_once
        try:
            if self._compiled is None:
                self._compiled = CompiledPD(self)
            else:
                self._compiled.bind()
        except CompiledPDUnavailable as exc:
            self._compiled = None
            self.pd_mode, self.pd_fallback = "python", str(exc)
            tell_fallback_once(self.pd_fallback)

    def _build_pd(self) -> PDController:
        m, d = self.model, self.data
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        inertia = full[self.dof_idx, self.dof_idx]  # includes armature
        kp, kd = kind_gains(self.kinds, inertia, self._gains)
        # The joints' own damping (MJCF) is part of the loop: the PD adds the rest.
        kd = np.maximum(kd - m.dof_damping[self.dof_idx], 0.0)
        lo = m.actuator_ctrlrange[self.ctrl_idx, 0]
        hi = m.actuator_ctrlrange[self.ctrl_idx, 1]
        couplings: list[Coupling] = []
        if self._vor:
            for eye in EYES:
                couplings += [Coupling(int(eye[0]), int(NECK[0])),
                              Coupling(int(eye[1]), int(NECK[1]))]
        if self._lid_follow_gain:
            # Lid target = -gain * eye tilt: the lid's error gains gain * the eye's.
            for lid, eye in zip(LIDS, EYES):
                couplings.append(Coupling(int(lid), int(eye[1]), self._lid_follow_gain))
        return PDController(kp, kd, lo, hi, couplings)

    def index(self, joint: str) -> int:
        """Position of an actuated joint in the PD vectors."""
        try:
            return JOINTS.index(joint)
        except ValueError as exc:
            raise InvalidInput(f"joint {joint!r}: not actuated; expected one of {list(JOINTS)}") from exc

    def set_targets(self, **angles: float) -> None:
        """Set joint targets by name (rad), e.g. set_targets(neck_pan=0.3)."""
        for name, value in angles.items():
            self.targets[self.index(name)] = value

    # -- physics -----------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def physics_dt(self) -> float:
        return float(self.model.opt.timestep)

    def step(self, n: int = 1, lid_targets: np.ndarray | None = None,
             record: np.ndarray | None = None, joint_targets: np.ndarray | None = None) -> None:
        """Advance n physics steps with the PD every step.

        lid_targets: optional (n, 2) upper-lid targets, one row per physics step
        (from controllers.eyelids.Eyelids.targets); otherwise targets stay fixed.
        joint_targets: instead, optional (n, 8) targets of the neck, eyes and lids
        (``STEERED``), one row per physics step: a motion layer's reference trajectory.
        record: optional (n, model.nsensordata) array that receives the scene's
        sensors (GAZE_SENSORS) at every step, for measurements per physics step.
        """
        m, d = self.model, self.data
        qpos, qvel, qfrc_bias, qfrc_gravcomp, ctrl = d.qpos, d.qvel, d.qfrc_bias, d.qfrc_gravcomp, d.ctrl
        qs, qds, us = self._q, self._qd, self._u
        contiguous = all(isinstance(s, slice) for s in (qs, qds, us))
        rows_for = LIDS
        if joint_targets is not None:
            if lid_targets is not None:
                raise InvalidInput("step: give lid_targets or joint_targets, not both")
            lid_targets, rows_for = joint_targets, STEERED
        if lid_targets is not None:
            lid_targets = np.asarray(lid_targets, dtype=float)
            if lid_targets.shape != (n, rows_for.size):
                name = "lid_targets" if rows_for is LIDS else "joint_targets"
                raise InvalidInput(f"{name}: expected shape ({n}, {rows_for.size}), "
                                f"found {lid_targets.shape}")
        if record is not None and record.shape != (n, m.nsensordata):
            raise InvalidInput(f"record: expected shape ({n}, {m.nsensordata}), found {record.shape}")
        if self._compiled is not None:
            self._compiled.step(n, lid_targets, record,
                                rows_for=None if rows_for is LIDS else rows_for)
            return
        # The reference: the PD in Python between the two halves of each step.
        torque = self.pd.torque
        target, tau = self.targets, self.torque
        step1, step2 = mujoco.mj_step1, mujoco.mj_step2
        sensors = d.sensordata
        ff, subtract = self._feedforward, np.subtract
        if contiguous:
            q, qd, u = qpos[qs], qvel[qds], ctrl[us]  # views
            bias, grav = qfrc_bias[qds], qfrc_gravcomp[qds]
            # Gravity skipped: qfrc_gravcomp is 0 and pd_feedforward is qfrc_bias itself.
            subtracts = not self.gravity_skipped
            feedforward = ff if subtracts else bias
            lid = target[rows_for[0]:rows_for[-1] + 1]     # the rows' joints (contiguous)
            for k in range(n):
                step1(m, d)  # positions and velocities: fresh bias, gravcomp and sensors
                if lid_targets is not None:
                    lid[:] = lid_targets[k]
                if subtracts:
                    subtract(bias, grav, ff)   # pd_feedforward, inlined
                torque(q, qd, target, feedforward, u)
                step2(m, d)
                if record is not None:
                    record[k] = sensors
            tau[:] = u
        else:  # general layout: gather and scatter through the index arrays
            for k in range(n):
                step1(m, d)
                if lid_targets is not None:
                    target[rows_for] = lid_targets[k]
                pd_feedforward(qfrc_bias[self.dof_idx], qfrc_gravcomp[self.dof_idx], ff)
                torque(qpos[self.qpos_idx], qvel[self.dof_idx], target, ff, tau)
                ctrl[self.ctrl_idx] = tau
                step2(m, d)
                if record is not None:
                    record[k] = sensors

    def sensor_slices(self) -> dict[str, slice]:
        """Where each named sensor's values sit in a row of ``record``."""
        m = self.model
        return {m.sensor(i).name: slice(int(m.sensor_adr[i]), int(m.sensor_adr[i] + m.sensor_dim[i]))
                for i in range(m.nsensor)}

    def tracking_model(self, joints: np.ndarray = STEERED[:6]) -> tuple[np.ndarray, ...]:
        """What controllers.tracking.TrackingReference needs to invert the PD for these
        joints (positions in JOINTS): the PD's gains with its couplings, (n, n) each, the
        joints' passive damping (n,), and their block of the mass matrix (armature
        included) at the current pose. The joints' couplings must stay among them (the
        eyes follow the neck: the neck and the eyes together)."""
        joints = np.asarray(joints)
        outside = np.delete(np.arange(len(JOINTS)), joints)
        if np.any(self.pd.coupling_matrix[np.ix_(joints, outside)] != 0):
            raise InvalidInput(f"tracking_model: joints {list(joints)} are coupled to others")
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, full)
        dofs = self.dof_idx[joints]
        return (self.pd._kp_c[np.ix_(joints, joints)].copy(),
                self.pd._kd_c[np.ix_(joints, joints)].copy(),
                self.model.dof_damping[dofs].copy(), full[np.ix_(dofs, dofs)].copy())

    # -- read-outs (name look-ups: once per control step, not per physics step) ---

    def q(self) -> np.ndarray:
        """Actuated joint positions (a copy), in JOINTS order."""
        return self.data.qpos[self.qpos_idx].copy()

    def qdot(self) -> np.ndarray:
        return self.data.qvel[self.dof_idx].copy()

    def eye_position(self, eye: str) -> np.ndarray:
        """World position of an eye centre ('left' or 'right')."""
        return self._site_position(f"{_eye(eye)}_eye_center")

    def eyes_midpoint(self) -> np.ndarray:
        return 0.5 * (self.eye_position("left") + self.eye_position("right"))

    def gaze_direction(self, eye: str) -> np.ndarray:
        """Unit forward axis of an eye camera in the world (a camera looks along its -z)."""
        return -self.data.cam(f"{_eye(eye)}_eye").xmat.reshape(3, 3)[:, 2].copy()

    def human_eye_position(self) -> np.ndarray:
        """World position of the point between the mannequin's eyes."""
        return self._site_position("human_eyes")

    def _site_position(self, name: str) -> np.ndarray:
        """A site's world position (a copy), its id looked up once (read three times a
        control step; MuJoCo's named accessors cost more than the read)."""
        site_id = self._site_ids.get(name)
        if site_id is None:
            site_id = self._site_ids[name] = self.model.site(name).id
        return self.data.site_xpos[site_id].copy()

    def human_gaze_direction(self) -> np.ndarray:
        """Unit forward axis of the mannequin's view (its face direction)."""
        return -self.data.cam("human_view").xmat.reshape(3, 3)[:, 2].copy()

    def head_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Robot head (neck_tilt_link) position and 3x3 rotation in the world."""
        body = self.data.body("neck_tilt_link")
        return body.xpos.copy(), body.xmat.reshape(3, 3).copy()

    def eye_contact_angles(self) -> np.ndarray:
        """(2,) angle (rad) between each eye camera's axis and the direction to the human's eyes."""
        target = self.human_eye_position()
        out = np.empty(2)
        for i, eye in enumerate(EYE_NAMES):
            to_human = target - self.data.cam(f"{eye}_eye").xpos
            out[i] = _angle(self.gaze_direction(eye), to_human)
        return out

    def eye_contact(self, threshold_deg: float = DEFAULT_EYE_CONTACT_DEG) -> bool:
        """Realised eye contact: both eye cameras within threshold of the human's eyes."""
        return bool(np.all(self.eye_contact_angles() <= np.radians(threshold_deg)))

    def human_looks_at_robot(self, threshold_deg: float = DEFAULT_EYE_CONTACT_DEG) -> bool:
        """Whether the mannequin's face points at the robot's eyes, within threshold."""
        to_robot = self.eyes_midpoint() - self.data.cam("human_view").xpos
        return bool(_angle(self.human_gaze_direction(), to_robot) <= np.radians(threshold_deg))

    def head_geometry(self) -> HeadGeometry:
        """The robot head's kinematic description for controllers.gaze."""
        m = self.model
        base = self.data.body("torso")
        return HeadGeometry(
            base_pos=base.xpos.copy(), base_rot=base.xmat.reshape(3, 3).copy(),
            pan_origin=m.body("neck_pan_link").pos.copy(),
            tilt_offset=m.body("neck_tilt_link").pos.copy(),
            eye_offsets=np.stack([m.body(f"{e}_eye_pan_link").pos for e in EYE_NAMES]),
            neck_range=self.joint_range[NECK].copy(),
            eye_range=self.joint_range[EYES[0]].copy(),
        )

    def human_head_geometry(self) -> HeadGeometry:
        """The mannequin's head for controllers.gaze (one 'eye': the point between its eyes)."""
        m = self.model
        base = self.data.body("human")
        eyes_local = m.site("human_eyes").pos.copy()  # in human_neck_tilt_link
        return HeadGeometry(
            base_pos=base.xpos.copy(), base_rot=base.xmat.reshape(3, 3).copy(),
            pan_origin=m.body("human_neck_pan_link").pos.copy(),
            tilt_offset=m.body("human_neck_tilt_link").pos.copy(),
            eye_offsets=eyes_local[None, :],
            neck_range=self.joint_range[HUMAN_NECK].copy(),
        )

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far, by name (empty when there were none)."""
        return {mujoco.mjtWarning(i).name: int(w.number)
                for i, w in enumerate(self.data.warning) if w.number}


def _eye(eye: str) -> str:
    if eye not in EYE_NAMES:
        raise InvalidInput(f"eye {eye!r}: expected 'left' or 'right'")
    return eye


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two vectors (rad)."""
    cos = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))
