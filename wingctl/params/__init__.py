"""The parameters module: every constant of the paper lives here, once.

- :class:`WingParams` (:mod:`.wing`): the wing, its limits, gains and
  observer tuning; validated, TOML round trip (:mod:`.toml`);
- :mod:`.paper`: the paper's scenarios (the observer test, the steps) and
  the results it reports.
"""

from .paper import OBSERVER_TEST, PAPER_RESULTS, STEP_TEST, ObserverTestSpec, StepSpec
from .validation import ParameterError
from .wing import PAPER, WingParams

__all__ = [
    "OBSERVER_TEST",
    "PAPER",
    "PAPER_RESULTS",
    "STEP_TEST",
    "ObserverTestSpec",
    "ParameterError",
    "StepSpec",
    "WingParams",
]
