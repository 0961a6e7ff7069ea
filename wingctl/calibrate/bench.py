"""The bench plant of stage 3: actuator, wing and e-skin in open loop, compiled once.

A dynamic bench test drives the wing with a commanded pressure ``P_cmd(t)`` (at
an angle of attack ``alpha(t)``, 0 when not recorded) and records the e-skin's
reading of the curvature, and perhaps the tube pressure and the lift.  The
model of that test is the paper's plant without observer or controller,
:func:`wingctl.system.gust_loop` with ``observer=None, controller=None``:

    P_cmd -> actuator (Eq. pressure) -> P -> wing (Eq. state) -> theta, F_l
                                                 -> e-skin: theta_meas = g theta + b

:class:`BenchPlant` compiles it once (:class:`wingctl.sim.Simulator`) and
evaluates it for any values of the free parameters by changing the loop's
parameter vector only (``BlockModel.values_for``, the e-skin block's ``scale``
and ``bias`` slots), never rebuilding.  The run starts at rest at the first
sample (the steady state of ``P_cmd(t_0)``, ``alpha(t_0)``, polished by Newton).

Sensitivities of the outputs to the free parameters come from central finite
differences on the compiled path (``sensitivities="fd"``, the default: two runs
per parameter) or from the variational equations (``"ad"``:
:mod:`wingctl.sim.sensitivity`, CasADi AD, integrated with the state).  The two
agree to 1e-6 of the largest sensitivity (tested).  Measured on 60 s at 100 Hz
with three free parameters (benchmarks/calibrate_dynamics.py, docs/paper-notes.md
C8): once compiled a fit costs the same either way (0.30 s "ad", 0.29 s "fd"),
but the sensitivity model of "ad" costs 1.3 s more to compile on first use (2.5 s
against 1.2 s), once per machine and per number of free parameters, so "fd" is
the default.  Parameters enter the
loop's parameter vector through ``values_for``, plain numpy arithmetic, whose
derivative is taken by central differences of relative step 1e-6 (exact for
the linear maps of d, tau_p, g and b).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..blocks import actuator, eskin, wing
from ..params import WingParams
from ..sim import Simulator
from ..sim.sensitivity import sensitivity_model, split_sensitivities, steady_sensitivity
from ..system import gust_loop, loop_model, newton, trim_state

__all__ = ["BENCH_OUTPUTS", "ESKIN_PARAMETERS", "BenchPlant", "sensor_rows"]

#: The bench loop's outputs (the series' measured channels; ``theta_meas`` is the
#: ``theta`` column: the e-skin's reading).
BENCH_OUTPUTS = ("P", "theta", "F_l", "theta_meas")
#: Virtual parameters held in the e-skin block, by calibration name -> block parameter.
ESKIN_PARAMETERS = {"eskin_scale": "scale", "eskin_bias": "bias"}
_RTOL = 1e-8
_FD_STEP = 1e-6


class BenchPlant:
    """The open-loop bench plant compiled for a series (module notes).

    Parameters
    ----------
    params : WingParams
        The wing (everything not free).
    t : ndarray
        Sample times, s, strictly increasing.
    P_cmd, alpha : ndarray
        Commanded pressure (Pa) and angle of attack (rad) on ``t``.
    free : sequence of str
        Names of the free parameters: WingParams fields that enter the actuator
        or the wing, or ``eskin_scale`` / ``eskin_bias``.
    sensitivities : {"fd", "ad"}
        Central finite differences (default), or the variational equations by AD.
    rtol : float
        Integration tolerance (1e-8: integration error far below any data noise).

    Examples
    --------
    >>> import numpy as np
    >>> from wingctl import WingParams
    >>> t = np.linspace(0.0, 5.0, 251)
    >>> plant = BenchPlant(WingParams(), t, np.where(t < 1, 2e4, 6e4), 0 * t, ["d", "tau_p"])
    >>> y = plant.outputs({"d": 0.1, "tau_p": 1.0})
    >>> round(float(y["P"][-1]), -1)  # 4 s after the step: 1 - exp(-4) of it
    59270.0
    """

    def __init__(
        self,
        params: WingParams,
        t: np.ndarray,
        P_cmd: np.ndarray,
        alpha: np.ndarray,
        free: Sequence[str],
        sensitivities: str = "fd",
        rtol: float = _RTOL,
    ) -> None:
        if sensitivities not in ("ad", "fd"):
            raise ValueError(f"sensitivities must be 'ad' or 'fd', got {sensitivities!r}")
        self.params = params
        self.free = tuple(free)
        self.t = np.asarray(t, dtype=float)
        self.loop = gust_loop(
            params,
            plant=[actuator(params), wing(params)],
            sensor=eskin(params),
            observer=None,
            controller=None,
            outputs=list(BENCH_OUTPUTS),
            name="bench",
        )
        self.lm = loop_model(self.loop)
        n = self.t.size
        labels = list(self.loop.input_labels)
        self.U = np.zeros((len(labels), n))
        self.U[labels.index("P_cmd")] = P_cmd
        self.U[labels.index("alpha")] = alpha
        self.M = np.ones((self.lm.m.numel(), n))
        self.sim = Simulator(self.lm, rtol=rtol)
        self.sensitivities = sensitivities
        self._aug = (
            Simulator(sensitivity_model(self.lm, len(self.free)), rtol=rtol)
            if sensitivities == "ad" and self.free
            else None
        )
        self._guess = trim_state(self.loop, self.U[:, 0], model=self.lm)
        self.runs = 0

    # -- parameters ----------------------------------------------------------------
    def param_vector(self, values: Mapping[str, float]) -> np.ndarray:
        """The loop's parameter vector for ``values`` (others from ``params``).

        ``values`` holds WingParams fields, the e-skin's ``eskin_scale`` and
        ``eskin_bias``, and ``I_t_scale``: a factor on the configuration's I_t(P).
        """
        fields = {
            k: float(v)
            for k, v in values.items()
            if k not in ESKIN_PARAMETERS and k != "I_t_scale"
        }
        if "I_t_scale" in values:
            f = float(values["I_t_scale"])
            fields["I_t_poly"] = tuple(f * c for c in self.params.I_t_poly)
        q = self.params.replace(**fields) if fields else self.params
        blocks = {
            n: bm.values_for(q)
            for n, bm in zip(self.lm.names, self.lm.blocks, strict=True)
            if bm.values_from is not None
        }
        p = self.lm.params_for(blocks)
        sensor = self.lm.block("eskin")
        a0 = self.lm.param_slices[self.lm.index("eskin")][0]
        for k, v in values.items():
            if k in ESKIN_PARAMETERS:
                for name, a, _ in sensor.param_slices:
                    if name == ESKIN_PARAMETERS[k]:
                        p[a0 + a] = float(v)
        return p

    def directions(self, values: Mapping[str, float]) -> np.ndarray:
        """``dp/dvalue`` for each free parameter (columns), by central differences."""
        cols = []
        for k in self.free:
            v = float(values[k])
            h = _FD_STEP * (abs(v) if v != 0.0 else 1.0)
            up, dn = dict(values), dict(values)
            up[k], dn[k] = v + h, v - h
            cols.append((self.param_vector(up) - self.param_vector(dn)) / (2.0 * h))
        return np.column_stack(cols) if cols else np.zeros((self.lm.p0.size, 0))

    def _x0(self, p: np.ndarray) -> np.ndarray:
        return newton(self.lm, self._guess, self.U[:, 0], p)

    # -- runs ----------------------------------------------------------------------
    def _run(self, p: np.ndarray) -> np.ndarray:
        run = self.sim.integrate(self.t, self.U, self.M, self._x0(p), params=p, name="bench")
        self.runs += 1
        return run.outputs

    def outputs(self, values: Mapping[str, float]) -> dict[str, np.ndarray]:
        """The bench outputs (:data:`BENCH_OUTPUTS`) on ``t`` for ``values``."""
        Y = self._run(self.param_vector(values))
        return dict(zip(BENCH_OUTPUTS, Y, strict=True))

    def jacobian(self, values: Mapping[str, float]) -> dict[str, np.ndarray]:
        """d output / d free parameter: per output an array (N, k), physical units."""
        p = self.param_vector(values)
        V = self.directions(values)
        k = len(self.free)
        if self._aug is None:
            dY = np.empty((k, len(BENCH_OUTPUTS), self.t.size))
            for j, name in enumerate(self.free):
                v = float(values[name])
                h = 1e-5 * (abs(v) if v != 0.0 else 1.0)
                up = self._run(p + h * V[:, j])
                dn = self._run(p - h * V[:, j])
                dY[j] = (up - dn) / (2.0 * h)
        else:
            x0 = self._x0(p)
            S0 = steady_sensitivity(self.lm, x0, self.U[:, 0], p, V)
            pa = np.r_[p, V.ravel(order="F")]
            xa = np.r_[x0, S0.ravel(order="F")]
            # sensitivities are integrated per unit of each parameter; their tolerance
            # scale is the state's typical size per typical parameter size
            size = np.array([abs(float(values[n])) or 1.0 for n in self.free])
            sc = np.r_[self.lm.scales, np.concatenate([self.lm.scales / s for s in size])]
            run = self._aug.integrate(self.t, self.U, self.M, xa, params=pa, scales=sc)
            self.runs += 1
            _, dY = split_sensitivities(run.outputs, len(BENCH_OUTPUTS), k)
        return {o: dY[:, i, :].T for i, o in enumerate(BENCH_OUTPUTS)}


def sensor_rows(values: Mapping[str, float], se: Sequence[float], names: Sequence[str]) -> list:
    """The e-skin's fitted scale and bias with their SEs, and the correction of its readings.

    They are the sensor's, not configuration fields: a reading corrected as
    ``theta = (theta_meas - b) / g`` is what the loop's ideal e-skin assumes.
    """
    g = float(values.get("eskin_scale", 1.0))
    b = float(values.get("eskin_bias", 0.0))
    units = {"eskin_scale": "", "eskin_bias": "rad"}
    return [
        {
            "name": k,
            "value": float(values[k]),
            "se": float(se[list(names).index(k)]),
            "unit": units[k],
            "correction": f"theta = (theta_meas - {b:.6g}) / {g:.6g}",
        }
        for k in ESKIN_PARAMETERS
        if k in values
    ]
