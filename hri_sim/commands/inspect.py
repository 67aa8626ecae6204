"""``hri-sim inspect``: a session recording's statistics, recomputed from the file alone."""

from __future__ import annotations

import json


def add_parser(sub) -> None:
    p = sub.add_parser("inspect", help="recompute a recording's statistics from the file",
                       description=__doc__.split("``: ")[1])
    p.add_argument("file", metavar="FILE.rrd", help="a session recording")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


def run(args) -> int:
    from hri_sim.recording_reader import inspect_recording
    report = inspect_recording(args.file)
    if args.json:
        print(json.dumps(report))
        return 0
    c = report["contents"]
    frames = ", ".join(f"{name} {n}" for name, n in sorted(c["frames"].items())) or "none"
    print(f"{c['file']}: {c['size_mb']:.1f} MB, {c['simulated_s']:.1f} s simulated, "
          f"{c['control_steps']} control steps, {c['entities']} entities")
    print(f"frames: {frames}")
    for key, value in report["summary"].items():
        shown = f"{value:.4f}" if isinstance(value, float) else value
        print(f"  {key:<28} {shown}")
    return 0
