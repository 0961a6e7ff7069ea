"""The Monte Carlo study on the sampled loop: the same draws, one sampled run each.

:func:`sampled_montecarlo` draws the rows of :func:`wingctl.studies.montecarlo.sample`
(gust amplitude and duration, plant parameters, a calibrated e-skin where the
uncertainty has one), runs each on :func:`~wingctl.sampled.simulate_sampled`
with the real wing's plant and the nominal design's sampled controller, and
computes the study's metrics (:data:`wingctl.studies.montecarlo.METRICS`) on
the sample instants.  ``stable`` is the spectral radius of the one-period map
at the run's fixed point (its AD Jacobian) being below 1.  The runs are
sequential in this process (a gust run at 100 Hz takes a fraction of a second).
"""

from __future__ import annotations

import numpy as np

from ..errors import OperatingPointError, SimulationError
from ..params import WingParams
from ..studies.montecarlo.runs import METRICS, _gust, _metrics, _plant, _sensor
from ..studies.montecarlo.spec import Uncertainty, sample
from .loop import sampled_loop
from .sampling import Sampling
from .simulate import simulate_sampled

__all__ = ["sampled_montecarlo"]


def sampled_montecarlo(
    n: int,
    sampling: Sampling,
    *,
    params: WingParams | None = None,
    uncertainty: Uncertainty | None = None,
    seed: int | None = 0,
    dt: float = 0.02,
    eskin_scale: float = 1.0,
    eskin_bias: float = 0.0,
):
    """``n`` sampled gust runs over gust and plant uncertainty.

    Parameters
    ----------
    n : int
        Number of runs.
    sampling : Sampling
        Rate and latency of the digital loop.
    params : WingParams, optional
        The nominal wing and design.
    uncertainty : Uncertainty, optional
        The distributions (default :class:`~wingctl.studies.montecarlo.Uncertainty`).
    seed : int, optional
        Seed of the draws (the continuous study's rows for the same seed).
    dt : float
        Step of the gust's time grid, s (the run itself is on the sample instants).
    eskin_scale, eskin_bias : float
        The e-skin reading g theta + b, where a row does not set it.

    Returns
    -------
    pandas.DataFrame
        As :func:`wingctl.studies.montecarlo.montecarlo`.
    """
    import pandas as pd

    p = WingParams() if params is None else params
    spec = Uncertainty() if uncertainty is None else uncertainty
    df = sample(n, spec, p, seed)
    loop = sampled_loop(p, sampling)
    out = []
    for row in df.to_dict("records"):
        plant = _plant(row, p)
        sensor = {"scale": eskin_scale, "bias": eskin_bias, **_sensor(row)}
        t, alpha = _gust(row, dt)
        try:
            pp = loop.plant_params(sensor["scale"], sensor["bias"], plant)
            X0 = loop.trim(p.F_ref, float(alpha[0]), pp)
            w = loop.inputs(p.F_ref, float(alpha[0]))[:, 0]
            J = np.array(loop._fixed_point(X0, w, pp, loop.controller.p)[1], float)
            stable = bool(np.max(np.abs(np.linalg.eigvals(J))) < 1.0)
            r = simulate_sampled(
                p,
                sampling,
                t,
                alpha,
                p.F_ref,
                eskin_scale=sensor["scale"],
                eskin_bias=sensor["bias"],
                loop=loop,
                x0=X0,
                check_rate=False,
                plant=plant,
            )
            named = {k: r.signal(k) for k in ("F_l", "alpha_hat", "P_cmd")}
            m = _metrics(r.time, p.F_ref, r.signal("alpha"), named, p, stable)
            m["error"] = ""
        except (OperatingPointError, SimulationError) as exc:
            m = dict.fromkeys(METRICS, np.nan)
            m["error"] = " ".join(str(exc).split())
        out.append(m)
    res = pd.concat([df, pd.DataFrame(out, index=df.index, columns=[*METRICS, "error"])], axis=1)
    res.attrs["refused"] = df.attrs.get("refused", 0.0)
    res.attrs["sampling"] = sampling
    return res
