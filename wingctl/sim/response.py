"""The result of a simulation run (:class:`Response`) and the checks of its outputs."""

from __future__ import annotations

from typing import Any

import control as ct
import numpy as np

from ..errors import SimulationError

__all__ = ["Response", "attach_findings", "check_outputs", "dropped_rows", "make_response"]


class Response(ct.TimeResponseData):
    """python-control's ``TimeResponseData`` with what wingctl's checks found.

    Attributes
    ----------
    findings : list of Finding
        Every block check's findings (:mod:`wingctl.sim.checks`).
    saturation : SaturationReport or None
        The lift inversion's saturation report (None without a lift reference).
    min_covariance_eigenvalue : float or None
        Smallest eigenvalue of the observer's covariance along the run (None
        without an observer).
    stats : dict
        Counters of the integration (groups, calls, compiled).
    """

    findings: list
    saturation: Any
    stats: dict

    @property
    def min_covariance_eigenvalue(self) -> float | None:
        """Smallest eigenvalue of the observer's covariance along the run, in its units
        (None without an observer), from the findings (computed when first read: see
        :func:`wingctl.observers.ekf_checks.covariance_check`)."""
        if not getattr(self, "_min_eig_known", False):
            values = [
                f.data["min_covariance_eigenvalue"][0]
                for f in getattr(self, "findings", [])
                if "min_covariance_eigenvalue" in f.data
            ]
            self._min_eig = min(values) if values else None
            self._min_eig_known = True
        return self._min_eig

    @min_covariance_eigenvalue.setter
    def min_covariance_eigenvalue(self, value: float | None) -> None:
        self._min_eig, self._min_eig_known = value, True

    def signal(self, name: str) -> np.ndarray:
        """An input, output or state of the response by name."""
        for labels, data in (
            (self.output_labels, self.outputs),
            (self.input_labels, self.inputs),
            (self.state_labels, self.states),
        ):
            if labels is not None and name in labels:
                return np.atleast_2d(data)[list(labels).index(name)]
        raise KeyError(f"no signal {name!r} in the response of {self.sysname!r}")


def make_response(system, t, y, x, u, findings=(), stats=None) -> Response:
    r = Response(
        t,
        y,
        x,
        u,
        issiso=system.issiso(),
        output_labels=system.output_labels,
        input_labels=system.input_labels,
        state_labels=system.state_labels,
        sysname=system.name,
        title="Input/output response for " + system.name,
        return_x=True,
    )
    r.stats = dict(stats or {})
    attach_findings(r, findings)
    return r


def attach_findings(r: Response, findings) -> None:
    """Set a response's findings and the summaries read from them (saturation, the
    smallest covariance eigenvalue)."""
    r.findings = list(findings)
    r.saturation = None
    r._min_eig_known = False  # the property reads the findings when asked
    for f in r.findings:
        if "saturation" in f.data:
            r.saturation = f.data["saturation"]


def check_outputs(system, t, Y, U, lm) -> None:
    """A non-finite output that no dropped sample explains is an error."""
    if np.isfinite(Y).all():  # the common case, at the cost of one pass
        return
    dropped = np.zeros(t.size, bool)
    for name in lm.droppable if lm is not None else []:
        dropped |= np.isnan(U[list(system.input_labels).index(name)])
    for i, k in enumerate(system.output_labels):
        bad = ~np.isfinite(Y[i])
        if lm is not None:
            bad &= ~dropped
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            raise SimulationError(
                f"output {k!r} = {float(Y[i, j])!r} is not finite (no input dropout explains it)",
                float(t[j]),
                system.name,
            )


def dropped_rows(system, lm, M) -> np.ndarray:
    """Where each loop input was a dropped sample (NaN in the response's inputs)."""
    out = np.zeros((system.ninputs, M.shape[1] if M.size else 0), bool)
    for r, name in enumerate(lm.droppable):
        out[list(system.input_labels).index(name)] = M[r] == 0
    return out if out.size else np.zeros((system.ninputs, 1), bool)
