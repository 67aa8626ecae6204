"""``hri-sim validate``: does the simulation explain the logged sessions? A posterior predictive check against the 2016 logs."""

from __future__ import annotations

from pathlib import Path

from hri_sim.commands.options import int_in


def add_parser(sub) -> None:
    p = sub.add_parser("validate", help="check simulated sessions against the original logs",
                       description=__doc__.split("``: ")[1])
    p.add_argument("files", nargs="+", metavar="LOG", help="original session logs (at least 3)")
    p.add_argument("--sessions", type=int_in(20, 100_000), default=200,
                   help="simulated sessions per log and variant (default: %(default)s)")
    p.add_argument("--seed", type=int_in(0, 2**63 - 1), default=0,
                   help="the one seed of the check (default: %(default)s)")
    p.add_argument("--workers", type=int_in(1, 1024), default=None,
                   help="local processes (default: one per core)")
    p.add_argument("--json", action="store_true",
                   help="print validate.json's content as one JSON object instead of the table")
    p.add_argument("--out", type=Path, default=Path("logs") / "validate",
                   help="output folder (default: %(default)s)")
    p.set_defaults(run=run)


def run(args) -> int:
    import time

    from hri_sim.atomic import ensure_output_dir, write_json, write_text
    from study.validation import read_logs, validate_logs
    from hri_sim.figure_files import write_figure
    from study.validation_figure import validation_figure

    t0 = time.perf_counter()
    from hri_sim.progress import progress_bar, tell
    logs, failed = read_logs(args.files, warn=lambda m: tell("validate", m))
    out = ensure_output_dir(args.out)
    with progress_bar(None, "batch", "validate") as bar:
        def progress(total: int, done: int) -> None:
            bar.total = total
            bar.update(done - bar.n)
        result = validate_logs(logs, args.sessions, args.seed, args.workers, progress=progress)
    figure = validation_figure(result["logs"], result["simulated"], args.sessions)
    document = {k: v for k, v in result.items() if k != "simulated"}
    report = "# The simulation against the 2016 logs\n\n" + "\n\n".join(result["verdict"]) + "\n"
    write_json(out / "validate.json", document)
    write_figure(out, "validate", figure)
    write_text(out / "verdict.md", report)

    if args.json:
        import json
        print(json.dumps(document, allow_nan=False))
    else:
        _print_table(result["logs"])
        print()
        for line in result["verdict"]:
            print(line)
    tell("validate", f"wrote {out}/validate.json, validate.png, validate.svg, verdict.md "
                     f"({2 * len(logs) * args.sessions} sessions, "
                     f"{time.perf_counter() - t0:.1f} s wall)")
    return 1 if failed else 0


def _print_table(entries) -> None:
    from study.validation import STATISTICS, short_name
    print(f"{'log':<10} {'goal':<10} {'statistic':<20} {'log':>7}  {'own chain: pct':>14} {'z':>6}  "
          f"{'population: pct':>15} {'z':>6}")
    for e in entries:
        for key, label in STATISTICS:
            s = e["statistics"][key]
            scale, unit = (1.0, "") if key == "switches_per_min" else (100.0, "%")
            cells = []
            for v in ("own_chain", "population"):
                mark = " " if s[v]["inside"] else "*"
                z = "-" if s[v]["z"] is None else f"{s[v]['z']:+.2f}"
                cells.append((f"{s[v]['percentile']:.1f}{mark}", z))
            print(f"{short_name(e['log']):<10} {e['goal']:<10} {label:<20} "
                  f"{scale * s['own_chain']['observed']:6.1f}{unit or ' '} {cells[0][0]:>14} {cells[0][1]:>6}  "
                  f"{cells[1][0]:>15} {cells[1][1]:>6}")
    print("pct: the log's percentile among the simulated sessions; * outside the central 95 %")
