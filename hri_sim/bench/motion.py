"""``hri-sim bench motion``: the head's gaze shifts measured against the human main sequence.

Physics sessions (seeds 0..runs-1, each with the step and/or the human motion,
hri_sim.physics.embodiment) run with a hri_sim.physics.gaze_trace.GazeTrace attached:
the eyes' lines of sight in space and the joint angles at every physics step, not the
3 Hz control steps nor the recording's 30 Hz. hri_sim.physics.gaze_shifts finds every
gaze shift in them; this compares them with the human curves of
controllers.main_sequence:

- duration and peak velocity of each shift of 5-40 deg against Carpenter's line
  and Baloh et al.'s saturating exponential: the median ratio, the share of shifts
  within 20 % of the curve (the issue's target), and the main sequence fitted to
  the shifts (a line for the duration, Vmax (1 - exp(-A / C)) for the peak velocity);
- the head's share of the shifts of 20-40 deg that start with the eyes near
  centred in the head (``CENTRED_EYES_DEG``), against the human band
  (controllers.main_sequence.head_amplitude_band_deg);
- how many shifts larger than 33 deg came with a blink (Evinger et al. 1994: 97 %).

Written: ``motion.png`` and ``motion.svg`` in ``--out`` (amplitude against duration
and peak velocity, the human curve and its 20 % band drawn in); ``--json`` prints
every shift (amplitude_deg, duration_ms, peak_velocity_deg_s, head_share, blink and
more) as JSON on stdout instead of the table.
"""

from __future__ import annotations

import json
import math

import numpy as np

from hri_sim.bench.machine import describe_machine

#: The amplitudes over which the main sequence is compared (deg; the issue's range).
COMPARED_DEG = (5.0, 40.0)
#: Within this of the human curve counts as on it (the issue's target).
TOLERANCE = 0.20
#: Shifts whose eyes start within this of straight ahead in the head (deg) are the ones
#: the head-share band describes (measured with the eyes centred).
CENTRED_EYES_DEG = 5.0
HEAD_COMPARED_DEG = (20.0, 40.0)


def traced_session(seconds: float, seed: int, motion: str, pd: str = "compiled"):
    """Run one physics session with a trace attached: (its SessionResult, its shifts)."""
    from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
    from hri_sim.physics.gaze_shifts import find_shifts
    from hri_sim.physics.gaze_trace import GazeTrace
    from hri_sim.session import SessionConfig, run_session
    from hri_sim.session.builder import make_body
    config = SessionConfig(seconds=seconds, seed=seed, motion=motion, pd=pd)
    # The body the session would build, from the same stream: the same session.
    body = make_body(config, independent_streams(config.seed, SESSION_STREAMS)["body"])
    trace = GazeTrace(body.world)
    body.attach_trace(trace)
    result = run_session(config, body=body)
    return result, find_shifts(trace.arrays())


def _fit_peak_velocity(a: np.ndarray, v: np.ndarray) -> tuple[float, float] | None:
    """Vmax and C of Vmax (1 - exp(-A / C)) fitted to the shifts, or None."""
    if a.size < 3:
        return None
    from scipy.optimize import curve_fit
    try:
        (vmax, c), _ = curve_fit(lambda x, vm, cc: vm * -np.expm1(-x / cc), a, v,
                                 p0=(600.0, 8.0), maxfev=10_000)
    except (RuntimeError, ValueError):
        return None
    return float(vmax), float(c)


def compare(shifts) -> dict:
    """The shifts against the human curves (see the module docstring)."""
    from controllers import main_sequence as ms
    lo, hi = COMPARED_DEG
    inside = [s for s in shifts if lo <= s.amplitude_deg <= hi]
    a = np.array([s.amplitude_deg for s in inside])
    d = np.array([s.duration_ms for s in inside])
    v = np.array([s.peak_velocity_deg_s for s in inside])
    out: dict = {"shifts": len(shifts), "compared": len(inside)}
    if inside:
        d_ratio = d / np.array([1e3 * ms.saccade_duration_s(x) for x in a])
        v_ratio = v / np.array([ms.saccade_peak_velocity_deg_s(x) for x in a])
        out.update(duration_ratio=float(np.median(d_ratio)),
                   duration_within=float(np.mean(np.abs(d_ratio - 1) <= TOLERANCE)),
                   peak_ratio=float(np.median(v_ratio)),
                   peak_within=float(np.mean(np.abs(v_ratio - 1) <= TOLERANCE)))
        if np.ptp(a) > 1.0 and a.size >= 2:
            slope, intercept = np.polyfit(a, d, 1)
            out.update(duration_slope_ms_deg=float(slope), duration_intercept_ms=float(intercept))
        fit = _fit_peak_velocity(a, v)
        if fit is not None:
            out.update(peak_vmax_deg_s=fit[0], peak_scale_deg=fit[1])
    hlo, hhi = HEAD_COMPARED_DEG
    headed = [s for s in shifts if hlo <= s.amplitude_deg <= hhi
              and s.start_eye_deg <= CENTRED_EYES_DEG]
    out["head_compared"] = len(headed)
    if headed:
        in_band, shares, mids = [], [], []
        for s in headed:
            low, high = ms.head_amplitude_band_deg(s.amplitude_deg)
            in_band.append(low <= s.head_amplitude_deg <= high)
            shares.append(s.head_share)
            mids.append(0.5 * (low + high) / s.amplitude_deg)
        out.update(head_in_band=float(np.mean(in_band)), head_share=float(np.median(shares)),
                   head_band_share=float(np.median(mids)))
    large = [s for s in shifts if s.amplitude_deg > ms.BLINK_LARGE_DEG]
    out["large"] = len(large)
    if large:
        out["large_with_blink"] = float(np.mean([s.blink for s in large]))
    return out


def _percent(x) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _table(summary: dict, out) -> None:
    from controllers import main_sequence as ms
    out(f"{'motion':<6} {'shifts':>6} {'5-40deg':>7} {'D/human':>7} {'D in 20%':>8} "
        f"{'Vp/human':>8} {'Vp in 20%':>9} {'head in band':>12} {'blink >33deg':>12}")
    for motion, c in summary.items():
        ratio = lambda k: f"{c[k]:.2f}" if k in c else "-"   # noqa: E731
        head = (f"{_percent(c.get('head_in_band'))} of {c['head_compared']}")
        blink = f"{_percent(c.get('large_with_blink'))} of {c['large']}"
        out(f"{motion:<6} {c['shifts']:>6} {c['compared']:>7} {ratio('duration_ratio'):>7} "
            f"{_percent(c.get('duration_within')):>8} {ratio('peak_ratio'):>8} "
            f"{_percent(c.get('peak_within')):>9} {head:>12} {blink:>12}")
    out(f"human: D = {1e3 * ms.DURATION_SLOPE_S_PER_DEG:.1f} ms/deg A + "
        f"{1e3 * ms.DURATION_INTERCEPT_S:.0f} ms (Carpenter 1988); Vp = "
        f"{ms.PEAK_VELOCITY_MAX_DEG_S:.0f} (1 - exp(-A / {ms.PEAK_VELOCITY_SCALE_DEG:g})) deg/s "
        f"(Baloh et al. 1975)")
    for motion, c in summary.items():
        parts = []
        if "duration_slope_ms_deg" in c:
            parts.append(f"D = {c['duration_slope_ms_deg']:.2f} ms/deg A + "
                         f"{c['duration_intercept_ms']:.0f} ms")
        if "peak_vmax_deg_s" in c:
            parts.append(f"Vp = {c['peak_vmax_deg_s']:.0f} (1 - exp(-A / "
                         f"{c['peak_scale_deg']:.1f})) deg/s")
        if "head_share" in c:
            parts.append(f"head share {c['head_share']:.2f} (human band's middle "
                         f"{c['head_band_share']:.2f})")
        out(f"{motion}, fitted: " + ("; ".join(parts) if parts else "too few shifts"))


def figure(shifts_by_motion: dict) -> dict[str, bytes]:
    """Amplitude against duration and peak velocity, each motion's shifts with the human
    curve and its 20 % band."""
    from controllers import main_sequence as ms
    from hri_sim.infra.figure_files import TEXT_WIDTH_IN, pyplot, render
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(TEXT_WIDTH_IN, 2.8), layout="constrained")
    a = np.linspace(0.5, 45.0, 200)
    curves = ((left, np.array([1e3 * ms.saccade_duration_s(x) for x in a]), "duration (ms)",
               "duration_ms", "Carpenter 1988"),
              (right, np.array([ms.saccade_peak_velocity_deg_s(x) for x in a]),
               "peak velocity (deg/s)", "peak_velocity_deg_s", "Baloh et al. 1975"))
    styles = {"step": dict(marker="x", color="tab:red"), "human": dict(marker="o", color="tab:blue",
                                                                        mfc="none")}
    for ax, human, label, field, source in curves:
        ax.fill_between(a, human * (1 - TOLERANCE), human * (1 + TOLERANCE), color="0.85",
                        label="human, +-20 %")
        ax.plot(a, human, color="k", lw=1, label=f"human ({source})")
        for motion, shifts in shifts_by_motion.items():
            xs = [s.amplitude_deg for s in shifts]
            ys = [getattr(s, field) for s in shifts]
            ax.plot(xs, ys, ls="none", ms=3.5, label=f"--motion {motion}",
                    **styles.get(motion, {}))
        ax.axvspan(0, COMPARED_DEG[0], color="0.95", zorder=-1)
        ax.set_xlim(0, 45)
        ax.set_xlabel("amplitude (deg)")
        ax.set_ylabel(label)
    left.legend(loc="upper left", frameon=False)
    return render(fig)


def run(seconds: float = 60.0, runs: int = 3, motion: str = "both", as_json: bool = False,
        out_dir=".", out=print) -> dict:
    """motion: "step", "human" or "both"; the summary per motion."""
    from hri_sim.infra.atomic import ensure_output_dir
    from hri_sim.infra.figure_files import write_figure
    motions = ("step", "human") if motion == "both" else (motion,)
    folder = ensure_output_dir(out_dir)
    say = (lambda *_: None) if as_json else out
    say(f"machine: {describe_machine()}")
    say(f"{runs} physics sessions of {seconds:g} s per motion, seeds 0..{runs - 1}, "
        f"gaze traced at the physics rate")
    sessions, by_motion = [], {m: [] for m in motions}
    for seed in range(runs):
        for m in motions:
            result, shifts = traced_session(seconds, seed, m)
            by_motion[m].extend(shifts)
            stats = result.summary()
            sessions.append({"motion": m, "seed": seed,
                             "robot_eye_contact_realised": stats["robot_eye_contact_realised"],
                             "mutual_gaze": stats["mutual_gaze"],
                             "shifts": [s.as_dict() for s in shifts]})
    summary = {m: compare(s) for m, s in by_motion.items()}
    names = write_figure(folder, "motion", figure(by_motion))
    if as_json:
        out(json.dumps({"seconds": seconds, "runs": runs, "machine": describe_machine(),
                        "summary": summary, "sessions": sessions}, indent=1,
                       default=lambda x: None if isinstance(x, float) and math.isnan(x) else x))
    else:
        _table(summary, out)
        out(f"wrote {', '.join(str(folder / n) for n in names)}")
    return {"summary": summary, "sessions": sessions}
