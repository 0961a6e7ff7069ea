"""Export a design: the sampled controller of a configuration, as C (``wingctl export --c``)."""

from __future__ import annotations

from pathlib import Path

from ..blocks.base import resolve
from ..params import WingParams
from .sources import Provenance
from .write import ExportedController, export_c

__all__ = ["export_design", "initial_state"]


def initial_state(controller, params: WingParams):
    """The state ``<prefix>_init`` sets: the controller at rest at the design point.

    The design point is the configuration's lift reference ``F_ref`` at alpha = 0
    (:func:`wingctl.model.statics.trim`): estimate at that equilibrium, covariance
    at the fixed point of the sampled Riccati recursion, and the integral holding
    the trim pressure (``SampledController.x0``).  A wing started elsewhere
    converges from it as the Python controller does.
    """
    from ..model.statics import trim

    tp = trim(params.F_ref, 0.0, params)
    return controller.x0(tp.theta, tp.P)


def export_design(
    params: WingParams | None,
    sampling,
    directory: str | Path,
    *,
    float32: bool = False,
    prefix: str = "wingctl_ctrl",
    Q=None,
    R: float | None = None,
    force: bool = False,
) -> ExportedController:
    """Write the C99 code of a configuration's sampled controller.

    Parameters
    ----------
    params : WingParams or None
        The design (the paper's if None): wing, gains, limits, Q and R.
    sampling : wingctl.sampled.Sampling
        The rate the controller is discretised for and the latency it assumes.
    directory : str or Path
        Where to write (refused if it exists and is not empty, unless ``force``).
    float32 : bool
        Compute in ``float`` (the API stays double).
    prefix : str
        Namespace of the C symbols and files.
    Q, R : optional
        Override the configuration's EKF tuning (as :func:`wingctl.observer`).
    force : bool
        Replace the exported files in a non-empty directory.

    Returns
    -------
    ExportedController
    """
    from ..files import check_output_directory
    from ..sampled import controller_step

    check_output_directory(directory, force)  # before the symbolic work
    p = resolve(params)
    ctrl = controller_step(p, sampling, Q=Q, R=R)
    return export_c(
        ctrl.step_fold,
        initial_state(ctrl, p),
        directory,
        sample_rate_hz=sampling.rate_hz,
        latency_s=sampling.latency_s,
        float32=float32,
        prefix=prefix,
        provenance=Provenance.of(p),
        state_labels=ctrl.state_labels,
        force=force,
    )
