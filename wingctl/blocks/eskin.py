"""The e-skin curvature sensor."""

from __future__ import annotations

import control as ct
import numpy as np

from ..params import WingParams
from ._common import Kernel, make_block, resolve

__all__ = ["EskinKernel", "eskin"]


class EskinKernel(Kernel):
    """``theta_meas = theta + theta_noise``."""

    def g(self, x, u):
        return [u[0] + u[1]]

    def jacobian(self, x, u):
        """(A, B, C, D) of the static sensor (no states)."""
        return np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[1.0, 1.0]])


def eskin(params: WingParams | None = None, name: str = "eskin") -> ct.NonlinearIOSystem:
    """Capacitive e-skin measuring the curvature: ``theta_meas = theta + theta_noise``.

    The noise enters as an input signal generated outside the ODE, so every
    run is deterministic and the solver never sees randomness.  A NaN in
    ``theta_noise`` models a dropped sample: ``theta_meas`` is then NaN and the
    observer predicts without correcting (:func:`wingctl.observer`).

    Parameters
    ----------
    params : WingParams, optional
        Unused by the ideal sensor; accepted for a uniform factory signature.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Static block: inputs ``theta`` (rad), ``theta_noise`` (rad); output
        ``theta_meas`` (rad).
    """
    resolve(params)
    return make_block(
        EskinKernel(), inputs=["theta", "theta_noise"], outputs=["theta_meas"], name=name
    )
