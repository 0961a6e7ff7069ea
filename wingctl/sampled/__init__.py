"""The sampled, delayed, miscalibrated e-skin loop (issue 12 items 1 and 3).

- :class:`Sampling`, :func:`min_sample_rate`: the timing and its lower bound;
- :func:`controller_step`: the digital controller (continuous-discrete EKF, lift
  inversion, discretised PI) as one CasADi Function, the single source of the
  sampled simulation and the C export;
- :func:`sampled_loop`, :func:`simulate_sampled`: the plant between the samples,
  the hold with latency, the nonlinear run;
- :class:`SampledAnalyser`, :func:`sampled_loop_transfer`, :func:`sampled_margins`:
  the discrete linearisation at the breaks (exact ZOH, AD Jacobian of the step)
  and its margins.
"""

from .controller import SampledController, controller_step
from .linear import SampledAnalyser, sampled_loop_transfer, sampled_margins
from .loop import SampledLoop, sampled_loop
from .sampling import Sampling, check_sampling, min_sample_rate
from .simulate import simulate_sampled

__all__ = [
    "SampledAnalyser",
    "SampledController",
    "SampledLoop",
    "Sampling",
    "check_sampling",
    "controller_step",
    "min_sample_rate",
    "sampled_loop",
    "sampled_loop_transfer",
    "sampled_margins",
    "simulate_sampled",
]
