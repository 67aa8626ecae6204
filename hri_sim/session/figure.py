"""session.png / session.svg: one session over time, the counterpart of the paper's
Fig. 6: connection and awkwardness with the goal's reference, the robot's and the
person's gaze as bands, staring and blinks marked, and the realised eye contact."""

from __future__ import annotations

import numpy as np

from hri_sim.infra.figure_files import TEXT_WIDTH_IN, pyplot, render

COLOURS = {"connection": "#2a7fbf", "awkwardness": "#d9633b", "robot": "#2a7fbf",
           "person": "#4d9e3a", "staring": "#b0306a", "blink": "#555555",
           "contact": "#111111"}


def _bands(ax, t: np.ndarray, on: np.ndarray, dt: float, y: float, colour: str, label: str) -> None:
    """A horizontal band where ``on`` is true, one bar per run of steps."""
    on = np.asarray(on) > 0.5
    edges = np.flatnonzero(np.diff(np.concatenate(([0], on.astype(int), [0]))))
    spans = [(t[a], (b - a) * dt) for a, b in zip(edges[::2], edges[1::2])]
    ax.broken_barh(spans, (y - 0.35, 0.7), facecolors=colour, alpha=0.8, label=label)


def session_figure(result) -> dict[str, bytes]:
    """The figure as {"png", "svg"} bytes, from a hri_sim.session.loop.SessionResult."""
    plt = pyplot()
    s, c = result.signals, result.config
    dt = s.dt
    k = len(s.robot_gaze)
    t = np.arange(k) * dt                       # step k runs from k dt to (k + 1) dt
    after = t + dt                              # x_k: the state after step k
    fig, (top, mid, low) = plt.subplots(
        3, 1, sharex=True, figsize=(TEXT_WIDTH_IN, 5.4),
        gridspec_kw={"height_ratios": (2.2, 1.3, 1.0)})

    for i, name in enumerate(("connection", "awkwardness")):
        top.plot(after, s.x[:, i], color=COLOURS[name], lw=1.4, label=name)
        if s.y_ref is not None:
            top.axhline(s.y_ref[i], color=COLOURS[name], ls="--", lw=0.9,
                        label=f"{name} reference ({s.y_ref[i]:g})")
    top.set_ylabel("state")
    top.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=4, frameon=False, fontsize=7,
               borderaxespad=0.2, handlelength=1.6, columnspacing=1.0)
    top.grid(alpha=0.3)
    robot = getattr(c, "robot", None)         # a robot session (hri_sim.robots.config)
    body = (f"on the robot {robot}" if robot else
            "kinematic" if c.kinematic else f"physics {c.physics_hz} Hz")
    fig.suptitle(f"goal {c.goal}, policy {c.policy}, seed {c.seed}, {body}, {k * dt:g} s")

    rows = (("robot looks", s.robot_gaze, COLOURS["robot"]),
            ("person looks", s.human_gaze, COLOURS["person"]),
            ("staring", s.u[:, 3] if len(s.u) else np.zeros(k), COLOURS["staring"]))
    for j, (label, on, colour) in enumerate(rows):
        _bands(mid, t, on, dt, len(rows) - 1 - j, colour, label)
    blink_t = t[np.asarray(s.blinks) > 0] + dt / 2
    mid.plot(blink_t, np.full(blink_t.shape, -1.0), ls="", marker="|", ms=8,
             color=COLOURS["blink"], label="blink")
    mid.set_yticks([2, 1, 0, -1], [r[0] for r in rows] + ["blinks"])
    mid.set_ylim(-1.6, 2.6)
    mid.grid(axis="x", alpha=0.3)

    contact = 100 * np.asarray(s.eye_contact)
    edges = np.append(t, k * dt)                # the last step drawn to its end
    low.fill_between(edges, np.append(contact, contact[-1:]), step="post", color=COLOURS["contact"], alpha=0.25, lw=0)
    low.step(t, contact, where="post", color=COLOURS["contact"], lw=1.0,
             label="eye contact (realised)")
    low.step(t, 100 * np.asarray(s.mutual_gaze), where="post", color=COLOURS["person"], lw=1.0,
             ls=":", label="mutual gaze")
    low.set_ylim(-5, 105)
    low.set_ylabel("% of step")
    low.set_xlabel("time (s)" if robot else "simulated time (s)")
    low.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, frameon=False, fontsize=7,
               borderaxespad=0.2)
    low.grid(alpha=0.3)
    low.set_xlim(0, k * dt)
    fig.tight_layout()
    return render(fig)
