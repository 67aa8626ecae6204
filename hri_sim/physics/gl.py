"""Which OpenGL platform MuJoCo renders with (``MUJOCO_GL``), chosen once at import.

The user's MUJOCO_GL is kept when it can work here. Unset, it is EGL. A value that
cannot work (empty, unknown, or a platform whose library is missing) is replaced by
EGL for MuJoCo's import, so that runs that do not render still run, and remembered:
a run that would render stops before any work with one line naming what works.
"""

from __future__ import annotations

import ctypes.util
import os

from hri_sim.infra.errors import SetupError

#: MUJOCO_GL values MuJoCo's Python bindings take on Linux, and the library each needs.
PLATFORMS = {"egl": "EGL", "osmesa": "OSMesa", "glfw": "glfw"}

_problem: str | None = None
#: The process that created a GL context (inherited by a forked child, which then
#: knows that its parent rendered).
_context_pid: int | None = None
#: The platforms whose context a forked child cannot make: EGL (Mesa's) blocks in the
#: child for ever once its parent has rendered (measured; tests/test_gym_env.py).
FORK_UNSAFE = ("egl",)


def available() -> list[str]:
    """The platforms whose library is installed here (glfw also needs a display)."""
    found = [name for name, lib in PLATFORMS.items() if ctypes.util.find_library(lib)]
    if "glfw" in found and not os.environ.get("DISPLAY"):
        found.remove("glfw")
    return found


def choose_backend() -> None:
    global _problem
    requested = os.environ.get("MUJOCO_GL")
    if requested is None:
        os.environ["MUJOCO_GL"] = "egl"
        return
    value = requested.strip().lower()
    if value in PLATFORMS and ctypes.util.find_library(PLATFORMS[value]):
        return
    reason = ("is empty" if not value else
              "is not one of " + ", ".join(PLATFORMS) if value not in PLATFORMS else
              f"needs the {PLATFORMS[value]} library, which is not installed")
    _problem = f"MUJOCO_GL={requested!r} {reason}"
    os.environ["MUJOCO_GL"] = "egl"


def check_rendering() -> None:
    """Before a run that renders: an InvalidInput if MUJOCO_GL cannot work here."""
    if _problem is not None:
        works = ", ".join(available()) or "none found (install Mesa's libEGL)"
        raise SetupError(f"offscreen rendering: {_problem}; values that work here: {works} "
                        f"(or run without rendering: --no-render, --kinematic)")


def note_context() -> None:
    """A GL context now exists in this process."""
    global _context_pid
    if _context_pid is None:
        _context_pid = os.getpid()


def check_not_forked() -> None:
    """Before a GL context is made: a SetupError, instead of a hang, in a process forked
    from one that had rendered with EGL (Gymnasium's AsyncVectorEnv and
    multiprocessing fork on Linux by default)."""
    platform = os.environ.get("MUJOCO_GL", "egl").strip().lower()
    if _context_pid is not None and _context_pid != os.getpid() and platform in FORK_UNSAFE:
        raise SetupError(f"offscreen rendering: this process was forked from one that had "
                         f"rendered (pid {_context_pid}), and MUJOCO_GL={platform} cannot render "
                         f"after fork: start the workers with the 'spawn' start method "
                         f"(gymnasium.vector.AsyncVectorEnv(..., context=\"spawn\"), "
                         f"multiprocessing.get_context(\"spawn\"))")
