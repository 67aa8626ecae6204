"""``hri-sim fit-participants``: the logged people's gaze fitted by participant models (maximum likelihood, 95 % intervals, per log and pooled), the models compared, and the population a model's people come from."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from controllers.errors import InvalidInput
from hri_sim.commands import command_parser
from hri_sim.commands.errors import UserError
from hri_sim.infra.atomic import write_json
from hri_sim.original_logs.log_format import refuse_repeated_logs
from hri_sim.participants.comparison import LogFits, compare, models_named
from hri_sim.participants.fitting import fit_gaze, log_transitions, read_log
from hri_sim.participants.hazard import MODELS
from hri_sim.participants.model_fit import NotFittable, fit_model
from study.population import fit_population, population_document

NAME = "hri-sim fit-participants"


def add_parser(sub) -> None:
    p = command_parser(sub, "fit-participants", __doc__)
    p.add_argument("files", nargs="+", metavar="LOG", help="original session log(s)")
    p.add_argument("--model", choices=(*MODELS, "all"), default="markov",
                   help="the participant model to fit, or all of them, compared (default: "
                        "%(default)s)")
    p.add_argument("--out", type=Path, default=None, metavar="FILE",
                   help="write the fitted population of --model here (e.g. population.json; "
                        "default: not written)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout instead of the table")
    p.set_defaults(run=run)


def run(args) -> int:
    if args.out is not None and not (args.out.parent.is_dir() and not args.out.is_dir()):
        raise UserError(f"--out {args.out}: not a file in an existing folder")
    if args.out is not None and args.model == "all":
        raise UserError("--out: a population is of one model; give --model NAME with --out")
    refuse_repeated_logs(args.files)
    models = models_named(args.model)
    fitted, chains, failed = [], [], []
    for path in args.files:
        try:
            log, warned = read_log(path)
            data = log_transitions(log, str(path))
            chain = fit_gaze(log.u[:, 1], data.dt, source=str(path))
        except InvalidInput as exc:         # this log's: the others are still fitted
            failed.append({"log": path, "error": str(exc)})
            print(f"{NAME}: error: {exc}", file=sys.stderr)
            continue
        for message in warned:
            print(f"{NAME}: warning: {message}", file=sys.stderr)
        fits = {}
        for model in models:
            try:
                fits[model.name] = fit_model(model, data)
            except NotFittable as exc:      # too short for this model: named, the others kept
                fits[model.name] = str(exc)
                failed.append({"log": path, "model": model.name, "error": str(exc)})
                print(f"{NAME}: error: {exc}", file=sys.stderr)
        fitted.append(LogFits(data, fits))
        chains.append(chain)
    if not fitted:
        print(f"{NAME}: error: no log could be fitted", file=sys.stderr)
        return 2
    comparison = compare(fitted, models)
    population = document = None
    if len(models) == 1:
        name = models[0].name
        usable = [(f.fits[name], c) for f, c in zip(fitted, chains) if not isinstance(f.fits[name], str)]
        if len(usable) >= 2:
            fits = [c for _, c in usable] if name == "markov" else [m for m, _ in usable]
            population = fit_population(fits, name=args.out.name if args.out else "fitted")
            document = population_document(population, fits)
        elif args.out is not None:
            print(f"{NAME}: error: a population needs at least 2 fitted logs; {args.out} not "
                  "written", file=sys.stderr)
    if args.json:
        logs = [{**chain.as_dict(), "models": entry["models"]}
                for chain, entry in zip(chains, comparison["logs"])]
        print(json.dumps({"models": comparison["models"], "logs": logs, "pooled": comparison["pooled"],
                          "comparison": comparison["all_logs"], "failed": failed,
                          "population": document}, allow_nan=False))
    else:
        from hri_sim.commands.fit_tables import print_tables
        print_tables(chains, comparison, failed, population)
    if args.out is not None and document is not None:
        write_json(args.out, document)
        print(f"wrote {args.out}", file=sys.stderr)
    return 1 if failed or (args.out is not None and document is None) else 0
