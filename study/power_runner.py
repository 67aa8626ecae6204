"""Running a power analysis: its pool of sessions, then its replicate studies, each
resumable, on any engine, with the same result.

Both kinds of work are jobs for study.runner.run_jobs (the one place jobs meet an
engine: in this process, on local workers or on Ray), and each job's result is written
atomically as it finishes: the pool's chunks to ``DIR/pool/``, the replicate studies'
p values and estimates to ``DIR/replicates/``. A re-run of the same analysis into the
same folder (its manifest names the plan, hri_sim.infra.outputs) skips what is there.
Every result is a function of the plan alone (seeds, not timing or the order in which
jobs finish), so the worker count and the engine do not change it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from hri_sim.infra.atomic import write_json
from hri_sim.infra.progress import progress_bar, tell
from study.power_estimate import CHUNKED_TESTS, replicate_draws, replicate_jobs, run_replicates
from study.power_plan import PowerPlan
from study.power_pool import chunk_jobs, chunk_name, gather, path, pool_participants, read_chunk, run_chunk

REPLICATES_FORMAT = "hri-sim power replicates/1"


def folder_config(plan: PowerPlan) -> dict:
    """What a power analysis's manifest.json says of it (the same plan resumes)."""
    return {"fingerprint": plan.fingerprint(), "plan": plan.as_record()}


def prepare_output(out: Path, plan: PowerPlan, overwrite: bool) -> Path:
    """The output folder of this analysis; one of another run refused unless ``overwrite``."""
    from hri_sim.infra.outputs import claim_folder
    out = claim_folder(out, "power", folder_config(plan), overwrite)
    (out / "pool").mkdir(exist_ok=True)
    (out / "replicates").mkdir(exist_ok=True)
    return out


def run_power(plan: PowerPlan, out: Path, workers: int = 1, engine: str = "local",
              progress: bool = True, ray_address: str | None = None) -> tuple:
    """The pool's values (arms, pool) and every replicate study's result, running what is
    not yet in ``out`` (ray_address: with engine "ray", the cluster; default
    RAY_ADDRESS)."""
    values = _run_pool(plan, out, workers, engine, progress, ray_address)
    return values, _run_replicates(plan, values, out, workers, engine, progress, ray_address)


def _warn(file: Path, problem: str) -> None:
    tell("power", f"warning: {file} {problem}; running it again")


def _run_pool(plan: PowerPlan, out: Path, workers: int, engine: str, progress: bool,
              ray_address: str | None = None):
    jobs = chunk_jobs(plan, pool_participants(plan))
    chunks, todo = {}, []
    for job in jobs:
        file = out / "pool" / chunk_name(job)
        values, problem = read_chunk(file, job) if file.exists() else (None, None)
        if values is not None:
            chunks[job[0], job[2]] = values
            continue
        if problem is not None:
            _warn(file, problem)
        todo.append(job)
    total = plan.sessions()
    bar = progress_bar(total, "session", enabled=progress, initial=total - sum(len(j[3]) for j in todo),
                       bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} sessions "
                                  "[{elapsed}<{remaining}]")

    def finished(result: dict) -> None:
        k = next(i for i, arm in enumerate(plan.arms) if arm.name == result["arm"]["name"])
        write_json(out / "pool" / f"{k:02d}-{result['start']:07d}.json", result)
        chunks[k, result["start"]] = result["values"]
        bar.update(result["stop"] - result["start"])

    from study.runner import _preload_physics, run_jobs
    try:
        run_jobs(run_chunk, todo, finished, engine=engine, workers=workers,
                 preload=_preload_physics if path(plan) == "physics" else None,
                 ray_address=ray_address)
    finally:
        bar.close()
    return gather(plan, chunks)


def _replicates_file(out: Path, job: tuple) -> Path:
    return out / "replicates" / f"n{job[3]:06d}-{job[4]:07d}.json"


def _read_replicates(file: Path, plan: PowerPlan, job: tuple) -> tuple[dict | None, str | None]:
    """A finished replicate job's result, if the file is this plan's job's."""
    try:
        doc = json.loads(file.read_text(encoding="utf-8"))
    except OSError as exc:
        return None, f"cannot be read ({exc.strerror})"
    except ValueError:
        return None, "is not a result hri-sim wrote"
    expected = len(job[6])
    if not isinstance(doc, dict) or doc.get("format") != REPLICATES_FORMAT \
            or doc.get("plan") != plan.fingerprint():
        return None, "is not a result of this analysis"
    result = doc.get("result")
    try:
        ok = result["n"] == job[3] and result["first"] == job[4] and len(result["p"]) == expected \
            and all(len(d) == expected for d in result["difference"] + result["effect_size"]) \
            and all(v is None or (isinstance(v, float) and math.isfinite(v)) for v in result["p"])
    except (TypeError, KeyError):
        ok = False
    return (result, None) if ok else (None, "is not a whole result of its replicate studies")


def _run_replicates(plan: PowerPlan, values, out: Path, workers: int, engine: str,
                    progress: bool, ray_address: str | None = None) -> list[dict]:
    jobs = replicate_jobs(plan, values, replicate_draws(plan))
    results, todo = [], []
    for job in jobs:
        file = _replicates_file(out, job)
        result, problem = _read_replicates(file, plan, job) if file.exists() else (None, None)
        if result is not None:
            results.append(result)
            continue
        if problem is not None:
            _warn(file, problem)
        todo.append(job)
    bar = progress_bar(plan.replicates * len(plan.sizes), "study", enabled=progress,
                       initial=sum(len(r["p"]) for r in results),
                       bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} replicate studies "
                                  "[{elapsed}<{remaining}]")

    def finished(result: dict) -> None:
        name = f"n{result['n']:06d}-{result['first']:07d}.json"
        write_json(out / "replicates" / name,
                   {"format": REPLICATES_FORMAT, "plan": plan.fingerprint(), "result": result})
        results.append(result)
        bar.update(len(result["p"]))

    from study.runner import run_jobs
    try:
        run_jobs(run_replicates, todo, finished, engine=engine,
                 workers=workers if plan.test in CHUNKED_TESTS else 1, ray_address=ray_address)
    finally:
        bar.close()
    return results
