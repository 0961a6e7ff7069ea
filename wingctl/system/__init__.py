"""Loops of blocks: the one builder, the paper's loops, their equations and states.

- :func:`gust_loop` (:mod:`.builder`): every loop of the diagram, opened at
  any break for analysis;
- :mod:`.loops`: the paper's loops under their public names;
- :func:`loop_model` (:mod:`.compose`): a loop's blocks composed into one
  symbolic model (compiled simulation, exact linearisation);
- :func:`trim_state`, :func:`default_state` (:mod:`.state`): steady and
  default states, asked from the blocks.
"""

from .builder import BREAKS, gust_loop
from .compose import LoopModel, loop_model
from .loops import (
    CLOSED_LOOP_INPUTS,
    CLOSED_LOOP_OUTPUTS,
    closed_loop,
    constant_pressure_loop,
    observer_test_loop,
    open_loop,
)
from .parts import config, find_part, part
from .state import default_state, newton, steady_state_sensitivity, trim_state

__all__ = [
    "BREAKS",
    "CLOSED_LOOP_INPUTS",
    "CLOSED_LOOP_OUTPUTS",
    "LoopModel",
    "closed_loop",
    "config",
    "constant_pressure_loop",
    "default_state",
    "find_part",
    "gust_loop",
    "loop_model",
    "newton",
    "observer_test_loop",
    "open_loop",
    "part",
    "steady_state_sensitivity",
    "trim_state",
]
