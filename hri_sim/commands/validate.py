"""``hri-sim validate``: does the simulation explain the logged sessions? A posterior predictive check against the 2016 logs, for each participant model asked."""

from __future__ import annotations

import json
import time
from pathlib import Path

from hri_sim.commands import command_parser, flags
from hri_sim.infra.atomic import ensure_output_dir, write_json, write_text
from hri_sim.infra.figure_files import write_figure
from hri_sim.infra.progress import progress_bar, tell
from hri_sim.participants.hazard import MODELS
from study.validation import (
    CENTRAL,
    PLAIN,
    STATISTICS,
    VARIANTS,
    distinct_decimals,
    in_printed_units,
    outside_decimals,
    read_logs,
    short_name,
    validate_logs,
)
from study.validation_figure import validation_figure


def add_parser(sub) -> None:
    p = command_parser(sub, "validate", __doc__)
    p.add_argument("files", nargs="+", metavar="LOG", help="original session logs (at least 3)")
    p.add_argument("--sessions", type=flags.int_in(20, 100_000), default=200,
                   help="simulated sessions per log, model and variant (default: %(default)s)")
    p.add_argument("--model", choices=(*MODELS, "all"), default="markov",
                   help="the participant model(s) the logs are checked against, side by side "
                        "(default: %(default)s)")
    flags.add(p, "seed", "workers", "engine", "ray-address", seed={"help": "the one seed of the check (default: "
                                                  "%(default)s)"})
    p.add_argument("--json", action="store_true",
                   help="print validate.json's content as one JSON object instead of the table")
    p.add_argument("--out", type=Path, default=Path("logs") / "validate",
                   help="output folder (default: %(default)s)")
    p.set_defaults(run=run)


def run(args) -> int:


    t0 = time.perf_counter()
    flags.check_engine(args)
    models = list(MODELS) if args.model == "all" else [args.model]
    logs, failed = read_logs(args.files, warn=lambda m: tell("validate", m), models=models)
    out = ensure_output_dir(args.out)
    with progress_bar(None, "batch", "validate") as bar:
        def progress(total: int, done: int) -> None:
            bar.total = total
            bar.update(done - bar.n)
        result = validate_logs(logs, args.sessions, args.seed, args.workers, progress=progress,
                               models=models, engine=args.engine, ray_address=args.ray_address)
    figure = validation_figure(result["logs"], result["simulated"], args.sessions)
    document = {k: v for k, v in result.items() if k != "simulated"}
    report = "# The simulation against the 2016 logs\n\n" + "\n\n".join(result["verdict"]) + "\n"
    write_json(out / "validate.json", document)
    write_figure(out, "validate", figure)
    write_text(out / "verdict.md", report)

    if args.json:
        print(json.dumps(document, allow_nan=False))
    else:
        _print_table(result["logs"])
        print()
        for line in result["verdict"]:
            print(line)
    tell("validate", f"wrote {out}/validate.json, validate.png, validate.svg, verdict.md "
                     f"({2 * len(models) * len(logs) * args.sessions} sessions, "
                     f"{time.perf_counter() - t0:.1f} s wall)")
    return 1 if failed else 0


def _print_table(entries) -> None:
    """Per log and statistic: the log's value, and per model and variant the simulated
    central 95 % range (with one model also the log's percentile and z-score). A row's
    numbers have the decimals at which a value outside a range prints apart from the
    range's end (outside_decimals), and a percentile prints apart from 2.5 and 97.5."""
    models = list(entries[0]["models"]) if entries else []
    columns = [(m, v) for m in models for v, _ in VARIANTS]
    single = len(models) == 1
    header = f"{'log':<10} {'goal':<10} {'statistic':<20} {'log':>7}  "
    for m, v in columns:
        title = f"{v if single else m + ' ' + v}: 95 % range"
        header += f"{title:>22} {'pct':>6} {'z':>6}  " if single else f"{title:>34} "
    print(header.rstrip())
    for e in entries:
        for key, label in STATISTICS:
            placed = [e["models"][m]["statistics"][key].get(v) for m, v in columns]
            if all(p is None for p in placed):
                continue
            unit = "" if key in PLAIN else "%"
            present = [p for p in placed if p is not None]
            d = outside_decimals(key, present)
            observed = in_printed_units(key, [present[0]["observed"]])[0]
            cells = []
            for p in placed:
                if p is None:
                    cells.append(f"{'-':>22} {'':>6} {'':>6}" if single else f"{'-':>34}")
                    continue
                low, high = in_printed_units(key, [p["p2.5"], p["p97.5"]])
                span = f"{low:.{d}f}-{high:.{d}f}{unit}{' ' if p['inside'] else '*'}"
                if single:
                    z = "-" if p["z"] is None else f"{p['z']:+.2f}"
                    pct = p["percentile"]
                    cells.append(f"{span:>22} {pct:>6.{distinct_decimals([pct, *CENTRAL])}f} {z:>6}")
                else:
                    cells.append(f"{span:>34}")
            value = f"{observed:.{d}f}{unit or ' '}"
            print(f"{short_name(e['log']):<10} {e['goal']:<10} {label:<20} {value:>7}  "
                  + ("  " if single else " ").join(cells))
    print("95 % range: the simulated sessions' 2.5th to 97.5th percentile (interpolated); "
          "* the log's value outside it")
    if single:
        print("pct: the log's mid-rank percentile among the simulated sessions (a value equal to "
              "an end of the range, where sessions tie, can rank below 2.5 or above 97.5)")
