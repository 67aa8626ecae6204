"""A run that fills its disk ends in one line naming the path and "no space left",
exit 2, with nothing incomplete under a final name and no temporary files left.

The disk is real: a small tmpfs mounted in a private mount namespace (``unshare
--user --map-root-user --mount``, so no privileges are needed), the command run
inside it, and the filesystem's contents then read back from inside it.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from tests.conftest import REPO

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

INSIDE = r'''
import json, subprocess, sys
from pathlib import Path
mount, size, args = Path(sys.argv[1]), sys.argv[2], sys.argv[3:]
subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mount)], check=True)
run = subprocess.run([sys.executable, "-m", "hri_sim.cli", *args], capture_output=True, text=True,
                     timeout=900)
files = sorted(str(p.relative_to(mount)) for p in mount.rglob("*") if p.is_file())
complete = {}
for name in files:
    if name.endswith(".rrd"):
        from controllers.errors import InvalidInput
        from hri_sim.recording.reader import read_recording
        try:
            read_recording(mount / name, require_complete=not name.endswith("assist.rrd"))
            complete[name] = True
        except InvalidInput:
            complete[name] = False
    elif name.endswith(".json"):
        try:
            json.loads((mount / name).read_text())
            complete[name] = True
        except ValueError:
            complete[name] = False
print(json.dumps({"code": run.returncode, "stderr": run.stderr, "files": files,
                  "complete": complete}))
'''


def run_on_a_small_disk(tmp_path, size: str, *args: str) -> dict:
    assert shutil.which("unshare"), "util-linux's unshare is needed for the full-disk tests"
    mount = tmp_path / "disk"
    mount.mkdir()
    out = subprocess.run(["unshare", "--user", "--map-root-user", "--mount", sys.executable,
                          "-c", INSIDE, str(mount), size,
                          *[a.replace("DISK", str(mount)) for a in args]],
                         capture_output=True, text=True, cwd=REPO, timeout=1200)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    report["mount"] = str(mount)
    return report


CASES = {
    # 20 s of frames make a 1.9 MB recording as video (measured), well past the 1 MB
    # disk, and a 3.2 MB one as JPEG images, well past the 2 MB disk.
    "session-rendered": ("1m", "session", "--seconds", "20", "--out", "DISK/run"),
    "session-rendered-images": ("2m", "session", "--seconds", "20", "--no-video", "--out",
                                "DISK/run"),
    "session-not-rendered": ("64k", "session", "--seconds", "20", "--no-render", "--out",
                             "DISK/run"),
    "session-kinematic": ("32k", "session", "--kinematic", "--seconds", "300", "--out", "DISK/run"),
    "assist": ("48k", "assist", "--case", "a", "--seconds", "3", "--out", "DISK/run"),
    "study-recorded": ("96k", "study", "--participants", "4", "--seconds", "20", "--kinematic",
                       "--record", "all", "--workers", "2", "--quiet", "--out", "DISK/run"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_full_disk_is_one_line_exit_2_and_nothing_incomplete(tmp_path, case):
    size, *args = CASES[case]
    report = run_on_a_small_disk(tmp_path, size, *args)
    assert report["code"] == 2, report
    lines = report["stderr"].splitlines()
    assert len(lines) == 1 and "no space left" in lines[0] and f"{report['mount']}/run" in lines[0]
    assert not [f for f in report["files"] if ".partial" in f or ".staging-" in f]
    assert all(report["complete"].values()), report["complete"]
    if args[0] in ("session", "assist"):
        assert report["files"] == []           # a whole set or nothing
