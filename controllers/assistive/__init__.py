"""Scenario I: the assistive robot's model, plant and mixed-integer MPC."""

from controllers.assistive.model import (CASES, INPUT_NAMES, PRESETS, STATE_NAMES, AssistiveParams,
                                         case_state, check_state, plant_step, preset)
from controllers.assistive.mpc import AssistiveMPC, Plan

__all__ = ["CASES", "INPUT_NAMES", "PRESETS", "STATE_NAMES", "AssistiveMPC", "AssistiveParams",
           "Plan", "case_state", "check_state", "plant_step", "preset"]
