"""Writing a study's outputs, each atomically."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from hri_sim.infra.atomic import write_text
from study.analysis import REFERENCE_POLICY, analyse, analyse_perceptions, analyse_policies
from study.design import StudyDesign
from study.figure import gaze_figure
from hri_sim.infra.figure_files import write_figure
from study.policy_figure import policies_figure
from study.policy_report import policies_report
from study.report import study_report


def participants_csv(rows: list[dict]) -> str:
    # Every row's columns, in first-seen order (a camera's rows have a few more).
    columns = list(dict.fromkeys(k for r in rows for k in r))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def write_outputs(design: StudyDesign, rows: list[dict], out: Path) -> dict:
    """participants.csv, summary.json, gaze.png and .svg, report.md; with several
    policies also policies.png and .svg. Each paired dimension is compared at the other's reference level: the
    policies under the first perception, the perceptions under the paper's MPC (or,
    without it, the first policy listed); the per-condition statistics and gaze.png
    are of both references."""
    several = len(design.policies) > 1
    # Reports name each policy as it names itself (a learned one by its policy.json's
    # name); participants.csv keeps the spec beside it.
    names = design.policy_names()
    rows = [{**r, "policy": names[r["policy"]], "policy_spec": r["policy"]}
            if names.get(r.get("policy"), r.get("policy")) != r.get("policy") else r for r in rows]
    policies = tuple(names[p] for p in design.policies)
    main = REFERENCE_POLICY if REFERENCE_POLICY in policies else policies[0]
    seen = design.perceptions[0]
    under_seen = [r for r in rows if r["perception"] == seen]
    main_rows = [r for r in under_seen if r.get("policy", main) == main]
    summary = {"design": {"participants": design.participants,
                          "conditions": list(design.conditions),
                          "seconds": list(design.seconds), "seed": design.seed,
                          "kinematic": design.kinematic, **design.recorded_options(),
                          **({"policies": list(policies),
                              "policy_specs": list(design.policies)} if several else {}),
                          "perceptions": list(design.perceptions),
                          "population": design.population.name},
               **analyse(main_rows, design.conditions)}
    if several:
        summary["conditions_policy"] = main
        summary.update(analyse_policies(under_seen, design.conditions, policies))
    if len(design.perceptions) > 1:
        summary["perception"] = analyse_perceptions(
            [r for r in rows if r.get("policy", main) == main], design.perceptions)
    title = (f"{design.participants} simulated participants, "
             f"{'kinematic' if design.kinematic else 'physics'}, seed {design.seed}")
    # Everything is made before anything is written, so a failure writes nothing.
    table = participants_csv(rows)
    summary_text = json.dumps(summary, indent=2, allow_nan=False) + "\n"
    figure = gaze_figure(main_rows, summary, design.conditions,
                         title + (f", policy {main}" if several else "")
                         + (f", perception {seen}" if len(design.perceptions) > 1 else ""))
    report = study_report(design, summary)
    files = {}
    if several:
        files["policies"] = policies_figure(under_seen, summary, design, title)
        report += "\n" + policies_report(design, summary, policies)
    write_text(out / "participants.csv", table)
    write_text(out / "summary.json", summary_text)
    write_figure(out, "gaze", figure)
    for stem, images in files.items():
        write_figure(out, stem, images)
    write_text(out / "report.md", report)
    return summary
