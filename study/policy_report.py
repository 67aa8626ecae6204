"""report.md's policies section: the policies ranked per condition on the goal's
realised cost, in plain words, and where the paper's MPC is not the best."""

from __future__ import annotations

from study.analysis import REFERENCE_POLICY


def _p(p: float | None) -> str:
    if p is None:
        return "p undefined"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def _num(x: float | None, digits: int = 2) -> str:
    return "n/a" if x is None else f"{x:.{digits}f}"


def policies_report(design, summary: dict, policies: tuple[str, ...] | None = None) -> str:
    """The section; policies: their names (default: the design's specs)."""
    policies = design.policies if policies is None else policies
    lines = ["## Gaze policies on the same participants", "",
             f"Every participant met every policy ({', '.join(policies)}) with the same traits, "
             "session length and the same person's gaze sequence. Each condition's goal is "
             "scored by its realised cost, Σ (x − y_ref)ᵀ Q (x − y_ref) over the session's true "
             "interaction state (lower is better: the MPC's own objective). Comparisons with "
             "the paper's MPC are paired by participant (Wilcoxon signed-rank, paired t-test; "
             "d_z = mean difference / SD of the differences).", ""]
    for c in design.conditions:
        per = summary["policies"][c]
        ranked = sorted(policies, key=lambda pol: per[pol]["realised_cost"]["mean"])
        n = per[ranked[0]]["realised_cost"]["n"]
        lines += [f"### {c} ({n} participants)", "",
                  "| rank | policy | realised cost (mean, 95 % CI) | per min | robot eye contact "
                  "(realised) | commanded | mutual gaze | staring | switches/min | final "
                  "connection | final awkwardness | against mpc (paired) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        against = summary["against_mpc"].get(c, {})
        for rank, pol in enumerate(ranked, 1):
            s = per[pol]
            cost = s["realised_cost"]
            ci = cost["ci95"]
            versus = "—"
            if pol in against:
                t = against[pol]["realised_cost"]
                versus = (f"{t['difference']:+.0f} (Wilcoxon {_p(t['wilcoxon_p'])}, "
                          f"adjusted {_p(t['wilcoxon_p_bh'])}; t {_p(t['paired_t_p'])}, "
                          f"d_z {_num(t['cohens_dz'])})")
            lines.append(
                f"| {rank} | {pol} | {cost['mean']:.0f} ({_num(ci[0], 0)}–{_num(ci[1], 0)}) | "
                f"{s['realised_cost_per_min']['mean']:.0f} | "
                f"{100 * s['robot_eye_contact_realised']['mean']:.1f} % | "
                f"{100 * s['robot_gaze_commanded']['mean']:.1f} % | "
                f"{100 * s['mutual_gaze']['mean']:.1f} % | {100 * s['staring']['mean']:.1f} % | "
                f"{s['switches_per_min']['mean']:.1f} | {s['final_connection']['mean']:.1f} | "
                f"{s['final_awkwardness']['mean']:.1f} | {versus} |")
        lines += ["", _verdict(c, ranked, against), ""]
    lines += ["Adjusted p: Benjamini-Hochberg (scipy.stats.false_discovery_control) over every "
              "policy against the MPC in every condition; significance below is judged on it.", ""]
    lines += ["`policies.png` and `policies.svg`: per condition the realised cost and the robot's eye contact of "
              "every policy (mean, 95 % CI), each participant's sessions joined by a line.", ""]
    return "\n".join(lines)


def _verdict(condition: str, ranked: list[str], against: dict) -> str:
    """The plain-words answer for one condition."""
    order = ", then ".join(ranked)
    text = f"Under {condition}, lowest realised cost first: {order}."
    if REFERENCE_POLICY not in ranked:
        return text
    better = [pol for pol in ranked[:ranked.index(REFERENCE_POLICY)]]
    if not better:
        return text + (" The paper's MPC has the lowest mean cost on its own goal.")
    clauses = []
    for pol in better:
        t = against[pol]["realised_cost"]
        p = t["wilcoxon_p_bh"]
        sure = "significantly (Wilcoxon, adjusted p < 0.05)" if p is not None and p < 0.05 else \
            f"but not significantly (Wilcoxon, adjusted {_p(p)})"
        clauses.append(f"{pol} is cheaper by {-t['difference']:.0f} a session on average, {sure}")
    return text + " The paper's MPC is not the best on its own goal here: " + "; ".join(clauses) + "."
