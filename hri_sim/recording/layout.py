"""How a session recording reads in the Rerun viewer: each plotted series' human name,
colour and width (``rr.SeriesLines``, static, once per entity path), the floor as the
recording draws it, the text panel with the session's configuration and headline
statistics, and the stored blueprint. The entity paths themselves are listed in
``hri_sim.recording.recorder``; nothing here logs a signal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from hri_sim.physics.rendering import CAMERAS

#: The text panel's entity (a static markdown TextDocument).
ABOUT = "about"
SIM_TIME = "sim_time"        # the default timeline (hri_sim.recording.recorder's sim_time)


@dataclass(frozen=True)
class Style:
    name: str
    colour: tuple[int, ...]          # RGB or RGBA, 0..255
    width: float = 2.0


# Colours: the Okabe-Ito palette (distinguishable with the common colour-vision
# deficiencies) where it reaches, brightened for the viewer's dark background, then
# a few more hues; every series in one view has its own. Connection and awkwardness,
# always side by side, are blue against orange-red (opposite hues).
SKY, VERMILLION, GREEN, YELLOW = (86, 180, 233), (230, 97, 1), (0, 190, 140), (240, 228, 66)
PURPLE, ORANGE, WHITE, PINK = (204, 121, 167), (255, 176, 0), (235, 235, 235), (255, 105, 180)
TEAL, LIME, LAVENDER, RED = (0, 220, 220), (160, 220, 60), (170, 150, 255), (255, 60, 60)

#: Binary series overlap where they agree: in one view each is drawn narrower than
#: the one drawn before it (the viewer draws a view's series in entity-path order), so
#: that agreement reads as a line inside a line. The plant's inputs u0 .. u4 and the
#: blinks share views in that order (plant inputs: u0 .. u4; events: u3, u4, blinks).
WIDE, MEDIUM, NARROW = 6.0, 3.5, 1.5
U_WIDTHS = (7.0, 5.5, 4.5, 3.5, 2.5)

SERIES: dict[str, Style] = {
    "interaction/connection": Style("connection", SKY, 3.0),
    "interaction/awkwardness": Style("awkwardness", VERMILLION, 3.0),
    "interaction/d": Style("d: how long the robot has looked (s)", PURPLE),
    "interaction/z": Style("z: staring threshold (s)", YELLOW),
    "interaction/u0": Style("u0: robot looks", GREEN, U_WIDTHS[0]),
    "interaction/u1": Style("u1: person looks", ORANGE, U_WIDTHS[1]),
    "interaction/u2": Style("u2: not reciprocated", LAVENDER, U_WIDTHS[2]),
    "interaction/u3": Style("staring (u3)", RED, U_WIDTHS[3]),
    "interaction/u4": Style("switching (u4)", TEAL, U_WIDTHS[4]),
    "human/gaze": Style("person's gaze (true)", ORANGE, WIDE),
    "human/perceived_gaze": Style("person's gaze (perceived)", PINK, NARROW),
    "robot/gaze_commanded": Style("eye contact commanded", GREEN, MEDIUM),
    "robot/eye_contact": Style("eye contact realised", LIME, WIDE),
    "robot/mutual_gaze": Style("mutual gaze", WHITE, NARROW),
    "robot/blinks": Style("blinks started", LAVENDER, NARROW),
    "mpc/cost": Style("MPC cost", YELLOW),
    "mpc/solve_ms": Style("MPC solve time (ms)", TEAL),
    "mpc/status": Style("plan source (0 MPC, 1 previous plan, 2 late plan, 3 incumbent, "
                        "4 exact fallback, 5 other policy)", PURPLE),
    "mpc/solver_failure": Style("solver failure", RED, MEDIUM),
    "mpc/deadline_miss": Style("deadline miss", ORANGE, NARROW),
    "perception/face_found": Style("face found", GREEN),
    "perception/facing_deg": Style("head's angle off the robot's eyes (deg)", PINK),
    "perception/key_presses": Style("wizard's key presses", ORANGE),
    # A robot's head (hri-sim robot): the goal, the rate-limited target, the pose read back.
    "robot/head/goal_yaw": Style("yaw goal (deg)", GREEN, WIDE),
    "robot/head/target_yaw": Style("yaw target sent (deg)", YELLOW, MEDIUM),
    "robot/head/measured_yaw": Style("yaw read back (deg)", SKY, NARROW),
    "robot/head/goal_pitch": Style("pitch goal (deg, down +)", GREEN, WIDE),
    "robot/head/target_pitch": Style("pitch target sent (deg)", YELLOW, MEDIUM),
    "robot/head/measured_pitch": Style("pitch read back (deg)", SKY, NARROW),
    "robot/head/goal_error_deg": Style("head off its goal (deg)", VERMILLION),
    "robot/head/face_error_deg": Style("head off the face (deg)", PURPLE),
    "robot/command_late_ms": Style("command late (ms)", ORANGE),
}

#: The MPC's horizon, one series per step ahead: the hue of the state it predicts,
#: fading with the distance ahead (alpha from the first to the last), thin.
PREDICTED = {"connection": SKY, "awkwardness": VERMILLION}
PREDICTED_ALPHA = (200, 50)
PREDICTED_WIDTH = 1.0

#: Joints, one hue each (cycled past ten); the target in the same hue, lighter, thin.
JOINT_HUES = (SKY, VERMILLION, GREEN, YELLOW, PURPLE, ORANGE, PINK, TEAL, LIME, LAVENDER)
JOINT_TARGET_TINT = 0.5      # the share of white mixed into the joint's hue


def tint(colour, share: float) -> tuple[int, int, int]:
    """``colour`` mixed with white (share 0: unchanged, 1: white)."""
    rgb = np.asarray(colour[:3], dtype=float)
    return tuple(int(round(v)) for v in rgb + (255 - rgb) * share)


def prediction_styles(state: str, horizon: int) -> rr.SeriesLines:
    """The horizon's series for ``state`` (connection or awkwardness): at each solve, the
    state j = 0 .. P-1 steps ahead (j = 0: the state the plan started from). One name for
    all, so that the legend has one entry for the prediction and toggles it as a whole."""
    hue = PREDICTED[state]
    first, last = PREDICTED_ALPHA
    alphas = np.linspace(first, last, horizon) if horizon > 1 else [first]
    return rr.SeriesLines(names=[f"predicted {state}"] * horizon,
                          colors=[(*hue, int(round(a))) for a in alphas],
                          widths=[PREDICTED_WIDTH] * horizon)


def joint_styles(joint: str, index: int) -> dict[str, rr.SeriesLines]:
    hue = JOINT_HUES[index % len(JOINT_HUES)]
    return {f"robot/joints/{joint}/q": rr.SeriesLines(names=f"{joint} angle (rad)", colors=hue,
                                                      widths=2.0),
            f"robot/joints/{joint}/target": rr.SeriesLines(
                names=f"{joint} target (rad)", colors=tint(hue, JOINT_TARGET_TINT), widths=1.0),
            f"robot/joints/{joint}/torque": rr.SeriesLines(names=f"{joint} torque (N m)",
                                                           colors=hue, widths=1.5)}


def series_styles(horizon: int | None = None, joints=()) -> dict[str, rr.SeriesLines]:
    """Every series' style by entity path: the fixed table, the horizon's series (for a
    horizon of ``horizon`` steps) and each joint's."""
    styles = {path: rr.SeriesLines(names=s.name, colors=s.colour, widths=s.width)
              for path, s in SERIES.items()}
    if horizon:
        styles.update({f"mpc/prediction/{state}": prediction_styles(state, horizon)
                       for state in PREDICTED})
    for i, joint in enumerate(joints):
        styles.update(joint_styles(joint, i))
    return styles


def log_series_styles(rec, horizon: int | None = None) -> None:
    """Log the fixed table's styles and the horizon's as static data (they hold on every
    timeline from the start, so a live viewer names a series as soon as it arrives)."""
    for path, style in series_styles(horizon).items():
        rec.log(path, style, static=True)


def log_joint_styles(rec, joints) -> None:
    """Log each joint's q, target and torque styles (static)."""
    for i, joint in enumerate(joints):
        for path, style in joint_styles(joint, i).items():
            rec.log(path, style, static=True)


def default_horizon() -> int:
    """The paper's MPC horizon P, the horizon a session predicts over unless told otherwise."""
    from controllers.eye_contact.model import EyeContactModel
    return EyeContactModel().horizon


def result_horizon(result) -> int | None:
    """The horizon the session's plans predicted over (None: no plan predicted)."""
    for r in result.solves:
        if r.plan.predicted is not None:
            return len(r.plan.predicted)
    return None


# -- the 3D scene ----------------------------------------------------------------------
#: The floor the recording draws: a square of the scene's own extent (the model's
#: <statistic extent>, 1.5 m for mjcf/scene.xml) around the point under its centre,
#: instead of MuJoCo's infinite plane, so that the 3D view frames the two bodies.
#: Grey: the mean of the floor texture's two checker colours (mjcf/common/visual.xml).
FLOOR_GREY = (150, 147, 137)


def floor_box(model, g: int) -> rr.Boxes3D:
    """MuJoCo plane ``g`` as the recording's floor, in the geom's frame: a finite plane
    keeps its size; an infinite one becomes the square under the scene's centre."""
    import mujoco
    if model.geom_size[g, 0] > 0 and model.geom_size[g, 1] > 0:
        centre, half = np.zeros(2), model.geom_size[g, :2]
    else:
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, model.geom_quat[g])
        centre = (rotation.reshape(3, 3).T @ (model.stat.center - model.geom_pos[g]))[:2]
        half = np.full(2, float(model.stat.extent))
    return rr.Boxes3D(centers=[[*centre, -0.001]], half_sizes=[[*half, 0.001]],
                      colors=[FLOOR_GREY], fill_mode="solid")


#: Where the 3D view looks from and at (world frame, m): at the point between the
#: robot's face (x = 0, z ~ 1.5) and the mannequin's (x = 1.38, z ~ 1.6), from the
#: robot's right front, a little above eye height (mjcf/scene.xml's geometry).
EYE_POSITION = (-0.6, -1.8, 2.1)
EYE_TARGET = (0.69, 0.0, 1.15)


# -- the text panel -----------------------------------------------------------------------
def _percent(value) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{100 * value:.1f} %"


def _number(value, digits: int = 2) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return "–" if not math.isfinite(value) else f"{value:,.{digits}f}"
    return str(value)


def headline_rows(summary: dict) -> list[tuple[str, str]]:
    """The statistics the text panel leads with, as (label, value) rows."""
    s = summary.get
    rows = [
        ("eye contact commanded / realised",
         f"{_percent(s('robot_gaze_commanded'))} / {_percent(s('robot_eye_contact_realised'))}"),
        ("the person looks at the robot", _percent(s("human_gaze"))),
        ("mutual gaze", _percent(s("mutual_gaze"))),
        ("staring", _percent(s("staring"))),
        ("switches / blinks per minute",
         f"{_number(s('switches_per_min'), 1)} / {_number(s('blinks_per_min'), 1)}"),
        ("final connection / awkwardness",
         f"{_number(s('final_connection'))} / {_number(s('final_awkwardness'))}"),
        ("realised cost (per minute)",
         f"{_number(s('realised_cost'), 0)} ({_number(s('realised_cost_per_min'), 0)})"),
    ]
    if s("mpc_solve_ms_median") is not None:       # null: a policy that plans nothing
        rows += [("MPC solve time, median / p99",
                  f"{_number(s('mpc_solve_ms_median'), 3)} / {_number(s('mpc_solve_ms_p99'), 3)} ms"),
                 ("solver failures / deadline misses",
                  f"{_number(s('solver_failures'))} / {_number(s('deadline_misses'))}")]
    if "perception_accuracy_same_step" in summary:
        rows.append(("perception accuracy (same step)",
                     _percent(s("perception_accuracy_same_step"))))
    return rows


def about_markdown(config: dict, summary: dict, recording: dict) -> str:
    """The text panel: what the session was (its configuration, the recording's
    settings) and what came of it (the headline statistics)."""
    goal, policy, seed = config.get("goal"), config.get("policy"), config.get("seed")
    if config.get("robot"):             # a robot session (hri-sim robot): real time
        length = f"{_number(config.get('seconds'), 1)} s on the robot {config['robot']} " \
                 f"at {config.get('url')}"
    else:
        physics = ("kinematic (no physics)" if config.get("kinematic")
                   else f"{config.get('physics_hz')} Hz physics")
        length = f"{_number(config.get('seconds'), 1)} s simulated, {physics}"
    lines = [f"#### Session: goal {goal}, policy {policy}, seed {seed}", "",
             f"{length}, perception {config.get('perception')}.", "",
             "| headline statistics | |", "|---|---|"]
    lines += [f"| {label} | {value} |" for label, value in headline_rows(summary)]
    lines += ["", "#### Configuration", "", "| setting | value |", "|---|---|"]
    # The settings that acted on the session (describe()'s None: one that did not).
    lines += [f"| {key} | {_number(value, 4) if isinstance(value, float) else value} |"
              for key, value in config.items() if value is not None]
    lines += [f"| recording: {key} | {value} |" for key, value in recording.items()
              if value is not None]
    lines += ["", "#### Reading the plots", "",
              "Time is `sim_time` (seconds). Connection (blue) and awkwardness (orange-red) "
              "with the MPC's prediction at each solve as faint lines of the same hue, one "
              "per step ahead. In the gaze plots a narrow line inside a wide one means two "
              "signals agree."]
    return "\n".join(lines) + "\n"


def log_about(rec, result, recording: dict) -> None:
    """The text panel's document (static: it describes the whole session)."""
    rec.log(ABOUT, rr.TextDocument(about_markdown(result.config.describe(), result.summary(),
                                                  recording), media_type=rr.MediaType.MARKDOWN),
            static=True)


# -- the blueprint ---------------------------------------------------------------------------
BINARY_AXIS = rrb.ScalarAxis(range=(-0.05, 1.05), zoom_lock=True)

#: The time-series views: name -> (the series it plots, whether they are 0/1 signals).
#: The first three are stacked beside the 3D scene; the others are tabs below them.
PLOTS: dict[str, tuple[tuple[str, ...], bool]] = {
    "connection and awkwardness": (("interaction/connection", "interaction/awkwardness",
                                    "mpc/prediction/connection", "mpc/prediction/awkwardness"),
                                   False),
    "person's gaze": (("human/gaze", "human/perceived_gaze"), True),
    "robot's eye contact": (("robot/gaze_commanded", "robot/eye_contact", "robot/mutual_gaze"),
                            True),
    "events": (("interaction/u3", "interaction/u4", "robot/blinks"), True),
    "plant inputs": (tuple(f"interaction/u{i}" for i in range(5)), True),
    "gaze duration": (("interaction/d", "interaction/z"), False),
    "MPC cost": (("mpc/cost",), False),
    "MPC solve time": (("mpc/solve_ms", "mpc/solver_failure", "mpc/deadline_miss"), False),
    "plan source": (("mpc/status",), False),
    "joint angles": (("robot/joints/*/q", "robot/joints/*/target"), False),
    "joint torques": (("robot/joints/*/torque",), False),
    "perception signals": (("perception/face_found", "perception/facing_deg",
                            "perception/key_presses"), False),
    "robot head: yaw": (("robot/head/goal_yaw", "robot/head/target_yaw",
                         "robot/head/measured_yaw"), False),
    "robot head: pitch": (("robot/head/goal_pitch", "robot/head/target_pitch",
                           "robot/head/measured_pitch"), False),
    "robot head: error": (("robot/head/goal_error_deg", "robot/head/face_error_deg"), False),
    "robot timing": (("robot/command_late_ms",), False),
}
#: The views of a robot session's head alone.
ROBOT_PLOTS = ("robot head: yaw", "robot head: pitch", "robot head: error", "robot timing")
#: A MuJoCo body's joints (none on a robot).
JOINT_PLOTS = ("joint angles", "joint torques")
STACKED = ("connection and awkwardness", "person's gaze", "robot's eye contact")
#: The 3D scene's and the text panel's shares of the left column (blueprint row shares):
#: the panel's title and headline statistics (13 lines) show whole in the viewer's
#: 1600 x 1000 window (docs/images/viewer-session.png); the configuration below them
#: scrolls. (At 3 : 2 the panel showed the title and three of its statistics.)
#: A study's session, with the recording panel open, has a narrower left column: its
#: lines wrap, and the panel takes more of the column.
ABOUT_SHARES, ABOUT_SHARES_ONE_OF_MANY = [1, 1.3], [1, 1.8]


def _plot(name: str) -> rrb.TimeSeriesView:
    contents, binary = PLOTS[name]
    return rrb.TimeSeriesView(name=name, contents=list(contents),
                              axis_y=BINARY_AXIS if binary else None,
                              plot_legend=rrb.PlotLegend("LeftTop"))


def make_blueprint(render: bool = True, perception_frames: bool = False,
                   robot: bool = False, one_of_many: bool = False) -> rrb.Blueprint:
    """The layout a session recording opens with: the cameras side by side; the 3D
    scene over the text panel; connection and awkwardness with the MPC's prediction,
    the person's gaze, the robot's eye contact and, in tabs, events, plant inputs, the
    MPC and the joints (a robot session's: its head's goal, target and pose, in their
    place), all on ``sim_time``.

    one_of_many: the session is one of a study's (a recording with a name): the
    recording panel on the left is open, listing every recording a gathered file
    holds by its name (participant, condition, policy, perception) and the study's
    overview (study.overview), whichever of them the viewer opens on."""
    cameras = [rrb.Spatial2DView(origin=f"cameras/{name}", name=name)
               for name in (CAMERAS if render else ())]
    if perception_frames:
        cameras.append(rrb.Spatial2DView(origin="cameras/perception", name="perception"))
    scene = rrb.Spatial3DView(origin="world", name="3D scene",
                              eye_controls=None if robot else rrb.EyeControls3D(
                                  position=EYE_POSITION, look_target=EYE_TARGET))
    about = rrb.TextDocumentView(origin=ABOUT, name="session")
    hidden = set(STACKED) | set(JOINT_PLOTS if robot else ROBOT_PLOTS)
    if not perception_frames and not robot:
        hidden.add("perception signals")
    tabs = [_plot(name) for name in PLOTS if name not in hidden]
    signals = rrb.Vertical(*(_plot(name) for name in STACKED), rrb.Tabs(*tabs),
                           row_shares=[3, 1.4, 1.4, 2])
    left = rrb.Vertical(scene, about, row_shares=ABOUT_SHARES_ONE_OF_MANY if one_of_many
                        else ABOUT_SHARES)
    body = rrb.Horizontal(left, signals, column_shares=[1, 2])
    root = rrb.Vertical(rrb.Horizontal(*cameras), body, row_shares=[1, 2.4]) if cameras else body
    # Following: a file opens at its end (every frame and pose at the session's last
    # state), a live session follows what arrives.
    return rrb.Blueprint(root, rrb.TimePanel(timeline=SIM_TIME, state="collapsed",
                                             play_state="following"),
                         rrb.BlueprintPanel(state="expanded" if one_of_many else "collapsed"),
                         rrb.SelectionPanel(state="collapsed"))


def send_layout(rec, result, recording: dict, one_of_many: bool = False) -> None:
    """At the session's end: the horizon's styles (if the session's horizon is not the
    default that was styled at the start), the text panel and the blueprint."""
    horizon = result_horizon(result)
    if horizon is not None and horizon != default_horizon():
        for state in PREDICTED:
            rec.log(f"mpc/prediction/{state}", prediction_styles(state, horizon), static=True)
    log_about(rec, result, recording)
    rec.send_blueprint(make_blueprint(render=bool(recording.get("render", True)),
                                      perception_frames=bool(getattr(result, "perception_frames",
                                                                     None)),
                                      robot=bool(getattr(result, "body_series", None)),
                                      one_of_many=one_of_many))
