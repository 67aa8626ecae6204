"""The paper's wizard at a terminal (hri_sim.perception.keyboard.KeyWizard): space bar
presses, read from a pipe or a pseudo-terminal by its thread, stamped with an injected
clock; each press waited for on its event (never the clock)."""

from __future__ import annotations

import os
import termios

import pytest

from hri_sim.perception.keyboard import KEY_HOLD_S, KeyWizard
from tests.reachy_standin import VirtualClock


@pytest.fixture
def pipe():
    r, w = os.pipe()
    yield r, w
    for fd in (r, w):
        try:
            os.close(fd)
        except OSError:
            pass


def press(wizard: KeyWizard, fd: int, keys: bytes = b" ") -> None:
    """Write keys and wait until the wizard's thread has read them."""
    wizard.pressed.clear()
    os.write(fd, keys)
    assert wizard.pressed.wait(60), "the wizard's thread read nothing"


def test_a_press_reads_as_looking_for_the_hold_and_then_not(pipe):
    r, w = pipe
    clock = VirtualClock()
    wizard = KeyWizard(r, clock=clock)
    wizard.start()
    try:
        assert wizard.observe(0, 0) == 0                 # nothing pressed yet
        clock.now = 1.0
        press(wizard, w)
        clock.now = 1.0 + 1 / 3
        assert wizard.observe(0, 1) == 1
        clock.now = 1.0 + KEY_HOLD_S - 1e-3
        assert wizard.observe(0, 2) == 1
        clock.now = 1.0 + KEY_HOLD_S
        assert wizard.observe(0, 3) == 0
    finally:
        wizard.close()
    assert wizard.stats() == {"wizard_presses": 1, "wizard_other_keys": 0}
    assert list(wizard.series()["perception/key_presses"]) == [0, 1, 0, 0]


def test_a_held_key_reads_as_looking_throughout(pipe):
    """A held key's auto-repeat (presses less than the hold apart) never reads as away."""
    r, w = pipe
    clock = VirtualClock()
    wizard = KeyWizard(r, clock=clock)
    wizard.start()
    seen = []
    try:
        for k in range(12):                  # a press every 0.5 s, a step every 1/3 s
            clock.now = k / 3
            if k % 3 in (0, 2) and k < 9:
                press(wizard, w)
            seen.append(wizard.observe(0, k))
    finally:
        wizard.close()
    assert seen[:9] == [1] * 9
    assert seen[-1] == 0


def test_other_keys_are_counted_and_not_taken_for_the_space_bar(pipe):
    r, w = pipe
    clock = VirtualClock()
    wizard = KeyWizard(r, clock=clock)
    wizard.start()
    try:
        press(wizard, w, b"ab\n")
        assert wizard.observe(0, 0) == 0
    finally:
        wizard.close()
    assert wizard.stats() == {"wizard_presses": 0, "wizard_other_keys": 3}


def test_a_terminal_is_read_without_enter_and_given_back_as_it_was():
    main, side = os.openpty()
    try:
        before = termios.tcgetattr(side)
        wizard = KeyWizard(side, clock=VirtualClock())
        wizard.start()
        during = termios.tcgetattr(side)
        press(wizard, main)                  # no newline: cbreak mode hands it over at once
        assert wizard.observe(0, 0) == 1
        wizard.close()
        assert termios.tcgetattr(side) == before
        assert during[3] & termios.ICANON == 0 and during[3] & termios.ECHO == 0
        assert during[3] & termios.ISIG              # Ctrl-C still interrupts
    finally:
        os.close(main)
        os.close(side)


def test_the_end_of_the_input_ends_the_reading_not_the_session(pipe):
    r, w = pipe
    wizard = KeyWizard(r, clock=VirtualClock())
    wizard.start()
    os.close(w)
    assert wizard._closed.wait(60)
    assert wizard.observe(0, 0) == 0
    wizard.close()
