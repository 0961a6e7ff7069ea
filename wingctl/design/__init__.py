"""A fixed-structure tuner for the paper's loop (``wingctl tune``; issue 12, item 4).

- :mod:`.space`: the free knobs (PI gains, EKF Q, the alpha model's leak) and
  their log-scaled bounds;
- :mod:`.evaluate`: one design's margin constraints (every break, envelope,
  e-skin scales, sampled-data allowance) and its gust-lift RMSE ratio;
- :mod:`.search`: Sobol screening and epsilon-constraint Nelder-Mead refinement,
  in parallel, deterministic for a seed;
- :mod:`.pareto`: the non-dominated set (RMSE ratio against e-skin disk margin).
"""

from .evaluate import Evaluation, Evaluator, Setting, evaluator
from .pareto import pareto_mask
from .search import TuneResult, tune
from .space import DesignSpace

__all__ = [
    "DesignSpace",
    "Evaluation",
    "Evaluator",
    "Setting",
    "TuneResult",
    "evaluator",
    "pareto_mask",
    "tune",
]
