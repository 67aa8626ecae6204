"""Offscreen rendering in worker processes, so that frames render on every core.

Software rasterising takes 7-8 ms a 320x240 frame on one core, while a
session's physics needs well under one core: the session sends each frame's joint
positions (a few hundred bytes) to a worker, which has its own copy of the model
and its own EGL context, renders the cameras and returns each camera's frame encoded
(hri_sim.physics.video.FrameEncoding): JPEG bytes, or a sample of its camera's H.264
stream. Video frames are encoded a group of pictures (GOP) at a time, so each worker
has its own queue and every frame of a GOP goes to one worker, in order; images go
round the workers one frame at a time. Frames come back in any order; each carries
its key and its index.
"""

from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import queue
from pathlib import Path

import numpy as np

from hri_sim.infra.errors import SetupError

_STOP = None


def _worker(scene: str, width: int, height: int, cameras: tuple[str, ...], video, tasks,
            results, parent_pid: int) -> None:
    import signal

    from hri_sim.infra.lifecycle import die_with_parent
    # Frames are only for the session that asked: it stops the worker, or its death does.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid, signal.SIGKILL)
    os.environ.setdefault("MUJOCO_GL", "egl")
    # Mesa's llvmpipe rasterises on its own threads (one per core by default); the
    # workers already fill the cores, one each, so a worker rasterises in its own
    # thread and spends no time handing each frame's tiles to the others.
    os.environ.setdefault("LP_NUM_THREADS", "0")
    import mujoco

    from hri_sim.physics.rendering import CameraRenderer
    from hri_sim.physics.video import FrameEncoding
    from hri_sim.physics.world import load_model
    try:
        model = load_model(scene)
        data = mujoco.MjData(model)
        renderer = CameraRenderer(model, width, height, cameras)
        encoding = FrameEncoding(cameras, width, height, *(video or ()))
    except Exception as exc:  # noqa: BLE001 - reported to the session, which raises it
        results.put(("error", str(exc)))
        return
    results.put(("ready", None))
    while (task := tasks.get()) is not _STOP:
        key, index, qpos, look = task
        data.qpos[:] = qpos
        model.mat_rgba[:], model.light_diffuse[:] = look    # the session's appearance
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        try:
            encoded = encoding.encode(index, {name: renderer.render(data, name)
                                              for name in cameras})
        except Exception as exc:  # noqa: BLE001 - reported to the session, which raises it
            results.put(("error", f"encoding frame {index}: {exc}"))
            continue
        results.put(("frame", (key, index, encoded)))
    renderer.close()


class RenderPool:
    """Workers rendering ``cameras`` of the scene at ``scene`` from joint positions.

    video: (fps, crf) to encode each camera's frames as an H.264 stream at that rate and
    quality (hri_sim.physics.video), or None for JPEG images."""

    def __init__(self, scene: str | Path, width: int, height: int, cameras: tuple[str, ...],
                 workers: int, video: tuple[float, int] | None = None):
        from hri_sim.physics.video import FrameEncoding
        self.settings = (width, height, tuple(cameras), workers, video)
        self.owner = os.getpid()              # a forked child must not use its parent's pool
        self.gop = FrameEncoding((), width, height, *(video or ())).gop
        context = mp.get_context("spawn")     # a fresh process: its own GL context
        self._tasks = [context.Queue() for _ in range(workers)]
        self._results = context.Queue()
        self._workers = [context.Process(target=_worker, daemon=True,
                                         args=(str(scene), width, height, cameras, video, tasks,
                                               self._results, os.getpid()))
                         for tasks in self._tasks]
        for w in self._workers:
            w.start()
        self._pending = 0
        self._ready = 0
        self._frames: list = []
        while self._ready < workers:
            self._receive(block=True)

    def _receive(self, block: bool) -> bool:
        try:
            kind, payload = self._results.get(block=block, timeout=60 if block else None)
        except queue.Empty:
            if block:
                self.close()
                raise SetupError("offscreen rendering: a render worker stopped answering") from None
            return False
        if kind == "error":
            self.close()
            raise SetupError(payload)
        if kind == "ready":
            self._ready += 1
        else:
            self._pending -= 1
            self._frames.append(payload)
        return True

    def submit(self, key, qpos: np.ndarray, look: tuple[np.ndarray, np.ndarray],
               index: int = 0) -> None:
        """Frame ``index`` of the session (0, 1, ...), the scene at ``qpos`` as it looks in
        the session: ``look`` is its model's (mat_rgba, light_diffuse), which
        hri_sim.physics.appearance may have changed from the scene file's (a pool also
        outlives one session). A session's video frames must be submitted in order."""
        worker = (index // self.gop) % len(self._tasks)
        self._tasks[worker].put((key, index, np.array(qpos),
                                 (np.array(look[0]), np.array(look[1]))))
        self._pending += 1

    def finished(self, wait: bool = False) -> list:
        """The frames rendered so far (all of them, when ``wait``): [(key, index, {camera:
        bytes})], the bytes a JPEG image or an H.264 sample."""
        while self._receive(block=False):
            pass
        while wait and self._pending:
            self._receive(block=True)
        frames, self._frames = self._frames, []
        return frames

    def close(self) -> None:
        for tasks in self._tasks:
            tasks.put(_STOP)
        for w in self._workers:
            w.join(timeout=5)
            if w.is_alive():
                w.terminate()

    def abort(self) -> None:
        """Stop the workers now, dropping the frames in flight (the session failed or
        was stopped: nothing waits for them)."""
        for w in self._workers:
            if w.is_alive():
                w.terminate()
        for w in self._workers:
            w.join(timeout=5)

    def alive(self) -> bool:
        return all(w.is_alive() for w in self._workers)

    @property
    def idle(self) -> bool:
        """No frame asked for and not yet returned."""
        return self._pending == 0 and not self._frames


# Pools kept for the next session of the process (a study worker runs many): starting
# workers (a process, MuJoCo, the model, an EGL context each) costs about a second.
_shared: dict[tuple, RenderPool] = {}


def shared_pool(scene: str | Path, width: int, height: int, cameras: tuple[str, ...],
                workers: int, video: tuple[float, int] | None = None) -> RenderPool:
    """A pool for these settings: the one an earlier session released, or a new one."""
    for stale in [k for k, p in _shared.items() if p.owner != os.getpid()]:
        del _shared[stale]                    # inherited through fork: the parent's to close
    key = (str(Path(scene).resolve()), width, height, tuple(cameras), workers, video)
    pool = _shared.pop(key, None)
    if pool is not None and not pool.alive():
        pool.close()
        pool = None
    for other in list(_shared):               # one idle pool at a time, not one per setting
        _shared.pop(other).close()
    return pool if pool is not None else RenderPool(scene, width, height, cameras, workers,
                                                    video)


def release_pool(pool: RenderPool, scene: str | Path, reuse: bool = True) -> None:
    """Keep an idle pool for the next session of this process (closed at exit), else close it."""
    if reuse and pool.idle and pool.alive():
        w, h, cameras, n, video = pool.settings
        _shared[(str(Path(scene).resolve()), w, h, tuple(cameras), n, video)] = pool
    else:
        pool.close()


@atexit.register
def _close_shared() -> None:
    while _shared:
        pool = _shared.popitem()[1]
        if pool.owner == os.getpid():
            pool.close()


def default_render_workers() -> int:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(4, cores or 1))
