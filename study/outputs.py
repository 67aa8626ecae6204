"""Writing a study's outputs, each atomically."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from hri_sim.atomic import write_json, write_text
from study.analysis import analyse
from study.design import StudyDesign
from study.figure import gaze_figure
from study.report import study_report


def participants_csv(rows: list[dict]) -> str:
    columns = list(rows[0])
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def write_outputs(design: StudyDesign, rows: list[dict], out: Path) -> dict:
    summary = {"design": {"participants": design.participants,
                          "conditions": list(design.conditions),
                          "seconds": list(design.seconds), "seed": design.seed,
                          "kinematic": design.kinematic},
               **analyse(rows, design.conditions)}
    write_text(out / "participants.csv", participants_csv(rows))
    write_json(out / "summary.json", summary)
    title = (f"{design.participants} simulated participants, "
             f"{'kinematic' if design.kinematic else 'physics'}, seed {design.seed}")
    gaze_figure(rows, summary, design.conditions, out / "gaze.png", title)
    write_text(out / "report.md", study_report(design, summary))
    return summary
