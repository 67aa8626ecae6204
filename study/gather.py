"""A study's recorded sessions gathered into one .rrd (``study --record ... --save FILE``).

Each session stays a recording of its own in FILE (its id, name, properties and
layout), so ``rerun FILE`` opens them all, one entry each in the viewer's list, and
``hri-sim inspect FILE --recording ID`` reads one back. Rerun's own ``rerun rrd merge``
writes the file: rerun-sdk 0.41 writes one recording per file from Python
(``rerun.chunk``'s ``write_rrd`` takes one recording id), and .rrd files appended byte
by byte do not read back (the reader's checksums fail at the seam). The merge also
regroups each recording's rows into fewer chunks; what they hold is unchanged.
"""

from __future__ import annotations

import errno
import os
import subprocess
from pathlib import Path


def gather_recordings(paths: list[Path], target: Path) -> Path:
    """Write every recording of ``paths`` into ``target``, whole (under a temporary
    name until the merged file ends with Rerun's footer); an OSError naming ``target``
    if Rerun's merge fails."""
    from hri_sim.infra.progress import rerun_binary
    from hri_sim.recording.rrd_file import check_file_complete, disk_full
    tmp = target.with_name(f".{target.name}.{os.getpid()}.partial")
    try:
        # RUST_LOG: the merge's progress lines are info; its errors are kept.
        # The binary itself: stopped with this process, it is the one that stops.
        run = subprocess.run([rerun_binary(), "rrd", "merge", *map(str, paths), "-o", str(tmp)],
                             capture_output=True, text=True, errors="replace",
                             env={**os.environ, "RUST_LOG": "error"})
        if run.returncode != 0:
            if disk_full(target.parent):
                raise OSError(errno.ENOSPC, "no space left on device", str(target))
            lines = [line for line in run.stderr.splitlines() if line.strip()]
            raise OSError(errno.EIO, f"rerun rrd merge failed ({lines[-1] if lines else run.returncode})",
                          str(target))
        check_file_complete(tmp, target)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target


def gather_study(design, summary: dict, rows: list[dict], recordings: dict, out: Path,
                 target: Path) -> list[Path]:
    """The study's gathered file: its overview recording first (study.overview: the viewer
    opens on it, and it names every session recording), then each recorded session's,
    in participant order. ``recordings``: study.runner.recording_paths's (participant,
    arm) -> path; returns the session files gathered."""
    import tempfile

    from hri_sim.recording.reader import recording_ids
    from study.overview import overview_id, write_overview
    from study.runner import recording_name
    by_key = {(r["participant"], (r["policy"], r["perception"])): r for r in rows}
    sessions, paths = [], []
    for (participant, (policy, perception)), path in recordings.items():
        row = by_key[participant, (policy, perception)]
        path = Path(path)
        paths.append(path)
        sessions.append({"name": recording_name({"id": participant, "condition": row["condition"]},
                                                policy, perception),
                         "participant": participant, "condition": row["condition"],
                         "policy": policy, "perception": perception, "row": row,
                         "recording_id": recording_ids(path)[0]})
    figures = [out / "gaze.png", out / "policies.png"]
    with tempfile.TemporaryDirectory(prefix=f".{target.name}.", dir=target.parent) as tmp:
        overview = write_overview(Path(tmp) / "overview.rrd", summary, sessions, figures,
                                  overview_id(design.fingerprint(),
                                              [s["recording_id"] for s in sessions]))
        gather_recordings([overview, *paths], target)
    return paths
