"""Output folders: each holds one command's results for one configuration, whole.

``DIR/manifest.json`` names the command and configuration that wrote the folder
and the files of that run. A command refuses a folder that holds another
command's results (or files hri-sim did not write) unless told ``--overwrite``.

A run that replaces its results as a whole (``session``, ``assist``) writes them
into a staging folder beside ``DIR`` and swaps it into place with one atomic
exchange of the two names (Linux ``renameat2(RENAME_EXCHANGE)``): whatever moment
the run is killed at, ``DIR`` holds the previous run's whole set or the new whole
set, never a mix, and the old set (recordings included) is removed after the
swap. A resumable run (``study``, ``power``) claims the folder once (a fresh folder is
swapped in the same way when it replaces another run's results) and then adds
files to it, each written atomically (hri_sim.infra.atomic).

Staging folders of runs that were killed are named ``.DIR.staging-PID-NONCE`` and
are removed by the next run into ``DIR`` once their process is gone.

A run holds its folder (and a ``--save`` file outside it) for its whole lifetime
with an advisory lock (``flock``) on ``.NAME.lock`` beside it (not inside: the
folder itself is swapped by the atomic exchange). A second run into the same place
is refused before any work, naming the run that holds it; the kernel drops the lock
when its process ends, also after ``kill -9``, so a killed run never blocks the next.

A folder without a readable manifest is judged by its files' names against the
files each command writes (``OUTPUTS``).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import fcntl
import json
import os
import re
import secrets
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Iterator

from hri_sim.infra.atomic import ensure_output_dir, write_json
from hri_sim.infra.errors import OutputError

MANIFEST = "manifest.json"
#: The names each command writes in DIR, today and in earlier versions (study.json:
#: a study's record before manifests); besides these, any ``*.rrd`` (a --save into DIR).
#: A folder without a readable manifest is judged against them.
OUTPUTS = {
    "session": frozenset({"summary.json", "session.rrd", "session.png", "session.svg"}),
    "assist": frozenset({"trajectory.csv", "summary.json", "assist.png", "assist.rrd"}),
    "study": frozenset({"participants", "participants.csv", "summary.json", "gaze.png",
                        "gaze.svg", "policies.png", "policies.svg", "report.md",
                        "recordings", "study.json"}),
    "power": frozenset({"pool", "replicates", "power.json", "power.png", "power.svg",
                        "report.md"}),
    "train": frozenset({"model.zip", "policy.json", "curve.csv", "learning_curve.png",
                        "learning_curve.svg", "checkpoints"}),
}
_RENAME_EXCHANGE = 2          # linux/fs.h
_AT_FDCWD = -100
#: A staging folder's name (_new_staging, _swap_into_place): .DIR.staging-PID-...
_STAGING_NAME = re.compile(r"\..+\.staging-\d+-.+")


def read_manifest(out: str | Path) -> dict | None:
    """The folder's manifest, or None if it has none (or an unreadable one)."""
    try:
        data = json.loads((Path(out) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "command" in data else None


def _plain(config: dict) -> dict:
    """The configuration as it reads back from JSON (tuples become lists)."""
    return json.loads(json.dumps(config, allow_nan=False))


def check_folder(out: Path, command: str, config: dict, overwrite: bool,
                 same_config_only: bool = False,
                 recognise: Callable[[Path], str | None] | None = None) -> str:
    """What a run of ``command`` may do with ``out``: "new" (absent or empty), "same"
    (its own results, same configuration), "replace", or "adopt" (its own results, whose
    manifest is missing or corrupt, recognised by ``recognise``: the manifest is to be
    written again); else an InvalidInput.

    recognise: for a folder of ``command``'s files without a readable manifest, None
    if its results are of this configuration, else why not (a resumable run's check)."""
    if not out.exists():
        return "new"
    if not out.is_dir():
        raise OutputError(f"--out {out}: not a folder")
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    if not names:
        return "new"
    manifest = read_manifest(out)
    if manifest is None:
        return _without_manifest(out, names, command, overwrite, recognise)
    if manifest["command"] != command:
        if not overwrite:
            raise OutputError(f"--out {out}: holds the results of `hri-sim {manifest['command']}`"
                            f" (use --overwrite to replace them)")
        return "replace"
    if manifest.get("config") == _plain(config):
        return "same"
    if same_config_only and not overwrite:
        raise OutputError(f"--out {out}: holds the results of a different {command} "
                        f"(use --overwrite to replace them)")
    return "replace"


def _written_by(name: str, command: str) -> bool:
    return name in OUTPUTS[command] or name.endswith(".rrd")


def _without_manifest(out: Path, names: set[str], command: str, overwrite: bool,
                      recognise: Callable[[Path], str | None] | None) -> str:
    """check_folder for a folder whose manifest is missing or unreadable: judged by the
    names of its files against the files each command writes."""
    files = names - {MANIFEST}
    unknown = sorted(n for n in files if not any(_written_by(n, c) for c in OUTPUTS))
    if unknown:
        raise OutputError(f"--out {out}: holds files hri-sim did not write ({unknown[0]}"
                        f"{', ...' if len(unknown) > 1 else ''}); give an empty or new folder")
    problem = ("manifest.json is corrupt (not a manifest hri-sim wrote)" if MANIFEST in names
               else "manifest.json is missing (an older hri-sim, or the file was removed)")
    writers = [c for c in OUTPUTS if all(_written_by(n, c) for n in files)]
    if command in writers:
        if overwrite:
            return "replace"
        if recognise is None:
            beside = f", beside files `hri-sim {command}` writes" if files else ""
            raise OutputError(f"--out {out}: {problem}{beside}; use --overwrite to replace "
                            f"{'them' if files else 'it'}")
        reason = recognise(out)
        if reason is None:
            return "adopt"
        raise OutputError(f"--out {out}: {problem}, and {reason}; use --overwrite to start "
                        f"again")
    if overwrite:
        return "replace"
    whose = " or ".join(f"`hri-sim {c}`" for c in writers) if writers else \
        "more than one hri-sim command"
    raise OutputError(f"--out {out}: {problem}, beside files {whose} writes; use --overwrite "
                    f"to replace them")


def run_folder_holding(path: str | Path) -> str | None:
    """If ``path`` lies in another run's folder (one that holds a run's manifest.json,
    or a run's staging folder), or below one: that folder and whose it is, in words;
    else None."""
    folder = Path(os.path.abspath(path))
    for here in (folder, *folder.parents):
        if _STAGING_NAME.fullmatch(here.name):
            return f"{here} (the staging folder of a run in progress or killed)"
        manifest = read_manifest(here)
        if manifest is not None:
            return f"{here} (the results of `hri-sim {manifest['command']}`)"
        if here == folder and (here / MANIFEST).exists():
            return f"{here} (an hri-sim output folder: it holds a manifest.json)"
    return None


#: The locks this process holds: path -> how many nested holders.
_HELD: dict[str, int] = {}


@contextlib.contextmanager
def exclusive(path: str | Path, flag: str = "--out") -> Iterator[None]:
    """Hold ``path`` (an output folder, or a --save file) for the run: an advisory lock
    on ``.NAME.lock`` beside it, taken before any work and kept until the block ends.
    While it is held, a run in another process that asks for the same path gets a
    OutputError (one line naming the path and this process's PID). Nested holds in one
    process share the lock. The lock file is removed when the hold ends; one left by a
    killed run is unlocked (the kernel drops a dead process's flock) and taken over."""
    path = Path(os.path.abspath(path))
    key = str(path)
    if key in _HELD:
        _HELD[key] += 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    if not path.parent.exists():
        ensure_output_dir(path.parent)
    fd = _lock(path, path.with_name(f".{path.name}.lock"), flag)
    _HELD[key] = 1
    try:
        yield
    finally:
        del _HELD[key]
        with contextlib.suppress(OSError):
            # Removed while still locked: a run that opened this file meanwhile finds
            # it is no longer the file under the name, and takes the name's new one.
            os.unlink(path.with_name(f".{path.name}.lock"))
        os.close(fd)


def _lock(path: Path, lock: Path, flag: str) -> int:
    """The descriptor of ``lock``, flock'ed by this process; an InvalidInput if another holds it."""
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        except OSError as exc:
            raise OutputError(f"{flag} {path}: cannot create its lock file {lock.name} beside "
                            f"it: {exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = _lock_owner(fd)
            os.close(fd)
            who = f"another hri-sim run (PID {owner})" if owner else "another hri-sim run"
            raise OutputError(f"{flag} {path}: {who} is writing it; wait for that run to end, "
                            f"or give another {'folder' if flag == '--out' else 'file'}") from None
        try:
            current = os.stat(lock)
        except FileNotFoundError:
            current = None
        held = os.fstat(fd)
        if current is not None and (current.st_dev, current.st_ino) == (held.st_dev, held.st_ino):
            break
        os.close(fd)            # its previous holder removed it as we opened it: again
    try:                        # who holds it, for a run that is refused (best effort:
        os.ftruncate(fd, 0)     # a full disk may not take even this)
        os.write(fd, f"{os.getpid()}\n".encode())
    except OSError:
        pass
    return fd


def _lock_owner(fd: int) -> int | None:
    """The PID of the process holding the flock on ``fd``'s file: what it wrote there,
    or, before it has written it, the kernel's table of locks (/proc/locks)."""
    with contextlib.suppress(OSError, ValueError):
        return int(os.pread(fd, 32, 0).decode().strip())
    st = os.fstat(fd)
    inode = f"{os.major(st.st_dev):02x}:{os.minor(st.st_dev):02x}:{st.st_ino}"
    with contextlib.suppress(OSError, ValueError, IndexError):
        with open("/proc/locks", encoding="ascii") as table:
            for line in table:       # "1: FLOCK  ADVISORY  WRITE 1234 fe:00:2154955 0 EOF"
                fields = line.split()
                if "FLOCK" in fields:
                    at = fields.index("FLOCK")
                    if fields[at + 4] == inode:
                        return int(fields[at + 3])
    return None


def _manifest(command: str, config: dict, run: str, files: list[str] | None) -> dict:
    """files: the whole set of a staged run; None for a resumable run (it adds files)."""
    import hri_sim
    manifest = {"command": command, "config": _plain(config), "run": run,
                "hri_sim": hri_sim.__version__}
    if files is not None:
        manifest["files"] = sorted(files)
    return manifest


def _remove_stale_staging(out: Path) -> None:
    """Staging folders beside ``out`` whose process is gone (killed runs)."""
    for stale in out.parent.glob(f".{out.name}.staging-*"):
        try:
            pid = int(stale.name.rsplit(".staging-", 1)[1].split("-")[0])
        except ValueError:
            continue
        if pid != os.getpid() and not _running(pid):
            shutil.rmtree(stale, ignore_errors=True)


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _new_staging(out: Path) -> Path:
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-{os.getpid()}-",
                                        dir=out.parent))
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot create a staging folder beside it: "
                        f"{exc.strerror}") from None
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)        # mkdtemp's 0700 -> a folder's usual mode
    return staging


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically; False where the system or filesystem cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def _swap_into_place(staging: Path, out: Path) -> None:
    """``staging`` becomes ``out``; the previous ``out`` (if any) is removed."""
    if not out.exists():
        os.rename(staging, out)
        return
    if _exchange(staging, out):
        shutil.rmtree(staging, ignore_errors=True)          # now the old set
        return
    # No atomic exchange here: move the old set aside, then the new one in.
    old = out.with_name(f".{out.name}.staging-{os.getpid()}-old{secrets.token_hex(3)}")
    os.rename(out, old)
    os.rename(staging, out)
    shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def staged_run(out: str | Path, command: str, config: dict,
               overwrite: bool = False) -> Iterator[Path]:
    """Yield a staging folder for a whole run's files; on success they replace
    ``out``'s previous set in one step, on any failure (or kill) ``out`` is untouched."""
    out = Path(out)
    with exclusive(out):
        check_folder(out, command, config, overwrite)
        _remove_stale_staging(out)
        staging = _new_staging(out)
        try:
            yield staging
            files = [p.name for p in staging.iterdir() if not p.name.startswith(".")]
            write_json(staging / MANIFEST, _manifest(command, config, staging.name[-8:], files))
            _swap_into_place(staging, out)
        except OSError as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise _named_for(exc, staging, out) from None
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise


def _named_for(exc: OSError, staging: Path, out: Path) -> OSError:
    """The error with the file named where the user will look for it (in ``out``)."""
    name = exc.filename
    if isinstance(name, str) and name.startswith(str(staging)):
        return OSError(exc.errno, exc.strerror, str(out) + name[len(str(staging)):])
    return exc


def claim_folder(out: str | Path, command: str, config: dict, overwrite: bool = False,
                 recognise: Callable[[Path], str | None] | None = None) -> Path:
    """The folder of a resumable run: its own results (same configuration) are kept,
    another run's results replaced as a whole when ``overwrite`` allows it.
    recognise: as check_folder's; results it recognises are kept and the manifest
    written again."""
    out = Path(out)
    with exclusive(out):
        state = check_folder(out, command, config, overwrite, same_config_only=True,
                             recognise=recognise)
        if state == "same":
            return ensure_output_dir(out)
        if state == "adopt":
            write_json(out / MANIFEST, _manifest(command, config, secrets.token_hex(4), None))
            return ensure_output_dir(out)
        _remove_stale_staging(out)
        staging = _new_staging(out)
        try:
            write_json(staging / MANIFEST, _manifest(command, config, staging.name[-8:], None))
            _swap_into_place(staging, out)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        return ensure_output_dir(out)
