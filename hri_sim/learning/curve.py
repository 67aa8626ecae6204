"""learning_curve.png / .svg: a training run's realised cost per session against the
steps trained, with the running mean the run is judged by."""

from __future__ import annotations

import numpy as np

from hri_sim.infra.figure_files import COLUMN_WIDTH_IN, pyplot, render

#: Episodes in the running mean (about 1/15 of a 300 k-step run's 1,100 sessions).
WINDOW = 75


def running_mean(values: np.ndarray, window: int = WINDOW) -> np.ndarray:
    """The mean of the last ``window`` values (fewer at the start)."""
    c = np.concatenate([[0.0], np.cumsum(np.asarray(values, dtype=float))])
    end = np.arange(1, len(values) + 1)
    start = np.maximum(0, end - window)
    return (c[end] - c[start]) / (end - start)


def learning_curve_figure(curve: list[tuple], title: str,
                          references: dict[str, float] | None = None) -> dict[str, bytes]:
    """The figure's PNG and SVG bytes; references: other policies' mean realised cost
    (drawn as horizontal lines), by name."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH_IN * 1.4, 2.6))
    if curve:
        steps = np.array([row[0] for row in curve])
        cost = np.array([row[1] for row in curve])
        ax.plot(steps, cost, ".", ms=1.5, color="0.7", label="one session")
        ax.plot(steps, running_mean(cost), color="C0", lw=1.2,
                label=f"running mean ({WINDOW} sessions)")
    for k, (name, value) in enumerate((references or {}).items()):
        ax.axhline(value, color=f"C{k + 1}", lw=0.8, ls="--", label=name)
    ax.set_xlabel("steps trained")
    ax.set_ylabel("realised cost per session")
    ax.set_title(title)
    ax.legend(frameon=False)
    fig.tight_layout()
    return render(fig)
