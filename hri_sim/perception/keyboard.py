"""The paper's own wizard: a person at a terminal who presses the space bar while the
participant looks at the robot (Jorgensen et al. 2017, "the operator would press the
space bar key every time the human made eye contact with the robot"; at 3 Hz it was
the MPC's u1).

A reader thread takes the key presses from a file descriptor (the terminal, put in
cbreak mode: no echo, no Enter needed, Ctrl-C still interrupts; or a pipe) and stamps
each with the clock. The gaze perceived for a control step is whether the key was
down when the step began: pressed within the last ``hold_s``. A terminal sends no
key-up, only the press and, while the key is held, its auto-repeat; ``hold_s`` bridges
the pause before the first repeat (660 ms in X11 by default, 500 ms in GNOME, 250 ms on
the Linux console), so a held key reads as held throughout, and one tap as about two
steps of looking. Like the modelled wizard (hri_sim.perception.wizard, one step late
by default), what it reports is what the person did in the step before.
"""

from __future__ import annotations

import os
import select
import threading
import time

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.perception.base import SeesNoFrames

#: How long a press counts as the key held (s): the longest common auto-repeat delay
#: (X11's 660 ms) and a little.
KEY_HOLD_S = 0.7
#: The key the wizard presses, as the paper's.
SPACE = b" "


class KeyWizard(SeesNoFrames):
    """Key presses on ``fd`` as the person's gaze. ``clock``: seconds (monotonic)."""

    name = "wizard"

    def __init__(self, fd: int, *, key: bytes = SPACE, hold_s: float = KEY_HOLD_S,
                 clock=time.monotonic):
        if not (np.isfinite(hold_s) and hold_s > 0):
            raise InvalidInput(f"key hold: expected a positive number of seconds, got {hold_s!r}")
        self.fd, self.key, self.hold_s, self.clock = fd, key, float(hold_s), clock
        self.presses: list[float] = []              # clock times of every press
        self.other_keys = 0
        self.pressed = threading.Event()            # set on every press (for a test)
        self._lock = threading.Lock()
        self._wake_r, self._wake_w = os.pipe()
        self._terminal = None
        self._thread: threading.Thread | None = None
        self._closed = threading.Event()            # the input ended (end of file)
        self.per_step: list[int] = []               # presses seen in each step's window
        self._seen = 0

    def start(self) -> None:
        """Start reading (a terminal is put in cbreak mode until ``close``)."""
        if os.isatty(self.fd):
            import termios
            import tty
            self._terminal = termios.tcgetattr(self.fd)
            tty.setcbreak(self.fd)
        self._thread = threading.Thread(target=self._read, name="hri-sim key wizard", daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while True:
            ready, _, _ = select.select([self.fd, self._wake_r], [], [])
            if self._wake_r in ready:
                return
            try:
                data = os.read(self.fd, 64)
            except OSError:
                data = b""
            if not data:                            # end of input: no more presses
                self._closed.set()
                return
            now = self.clock()
            with self._lock:
                for byte in data:
                    if bytes([byte]) == self.key:
                        self.presses.append(now)
                    else:
                        self.other_keys += 1
            self.pressed.set()

    def observe(self, true_gaze: int, step: int) -> int:
        """1 when the key was pressed within the last ``hold_s``, else 0 (the true gaze
        is not known: it is what the wizard reports)."""
        now = self.clock()
        with self._lock:
            presses = self.presses[self._seen:]
            self._seen = len(self.presses)
            looking = bool(self.presses) and now - self.presses[-1] < self.hold_s
        self.per_step.append(len(presses))
        return int(looking)

    def close(self) -> None:
        """Stop reading and give the terminal back as it was."""
        if self._thread is not None:
            os.write(self._wake_w, b"x")
            self._thread.join()
            self._thread = None
        if self._terminal is not None:
            import termios
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._terminal)
            self._terminal = None
        for fd in (self._wake_r, self._wake_w):
            try:
                os.close(fd)
            except OSError:
                pass
        self._wake_r = self._wake_w = -1

    def stats(self) -> dict:
        return {"wizard_presses": len(self.presses), "wizard_other_keys": int(self.other_keys)}

    def series(self) -> dict[str, np.ndarray]:
        """Per step: the presses that arrived since the step before."""
        return {"perception/key_presses": np.array(self.per_step, dtype=float)}
