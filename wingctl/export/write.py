"""Writing an exported controller's directory: whole or not at all, never over work.

The policy is the command line's for files (:mod:`wingctl.cli.outputs`),
for a directory (:func:`wingctl.files.check_output_directory`):

- a directory that exists and is not empty is refused unless ``force``; with
  ``force`` only the exported files are replaced, anything else in it is kept;
- a path that exists and is not a directory is refused (even with ``force``);
- its parent must exist (only the directory itself is created).

The files are written to a temporary directory beside the target
(:func:`wingctl.files.temporary_path`) and moved into place when all are
complete: an error or a Ctrl-C leaves the target as it was.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from ..files import check_output_directory, temporary_path
from .sources import Provenance, render

__all__ = ["ExportedController", "export_c"]


@dataclass(frozen=True)
class ExportedController:
    """What :func:`export_c` wrote.

    Attributes
    ----------
    directory : Path
        The directory.
    files : tuple of str
        The file names written in it.
    prefix : str
        The C namespace (``<prefix>.h``, ``<prefix>_step`` ...).
    """

    directory: Path
    files: tuple[str, ...]
    prefix: str

    @property
    def demo_sources(self) -> list[Path]:
        """The C files of the demo program, in link order."""
        d, p = self.directory, self.prefix
        return [d / f"{p}_demo.c", d / f"{p}.c", d / f"{p}_casadi.c"]


def export_c(
    step: ca.Function,
    x0,
    directory: str | Path,
    *,
    sample_rate_hz: float,
    latency_s: float = 0.0,
    float32: bool = False,
    prefix: str = "wingctl_ctrl",
    provenance: Provenance | None = None,
    state_labels: Sequence[str] | None = None,
    force: bool = False,
) -> ExportedController:
    """Write the C99 code of a sampled controller's step Function to ``directory``.

    Parameters
    ----------
    step : casadi.Function
        The controller's one step: ``(x, theta_meas, P_meas, F_ref) -> (x_next,
        P_cmd, alpha_hat)`` (x the state, column; theta_meas rad, NaN for a dropped
        sample; P_meas Pa; F_ref N; P_cmd Pa; alpha_hat rad).
    x0 : array_like
        The initial state ``<prefix>_init`` sets (the same Python starts from).
    directory : str or Path
        Where to write (policy in the module notes).
    sample_rate_hz : float
        The rate the step was discretised for, Hz, > 0 (documented and checked by
        the demo: its rows must be one period apart).
    latency_s : float
        The latency the design assumes, s, >= 0 (documented only).
    float32 : bool
        Compute in ``float`` instead of ``double`` (the API stays double).
    prefix : str
        Namespace of every C symbol and file (a C identifier, <= 20 characters).
    provenance : Provenance, optional
        The configuration's name and hash and the wingctl version, for the header
        (:meth:`Provenance.of` a WingParams).
    state_labels : sequence of str, optional
        Names of the state's entries, for the header.
    force : bool
        Replace the exported files in a non-empty directory.

    Returns
    -------
    ExportedController

    Raises
    ------
    FileExistsError, FileNotFoundError, PermissionError
        The directory policy (before anything is generated).
    ValueError, TypeError
        A step that is not a controller step, a bad x0, rate, latency or prefix.

    Examples
    --------
    >>> import casadi as ca, tempfile, pathlib
    >>> x, th, P, F = (ca.SX.sym(n) for n in ("x", "th", "P", "F"))
    >>> step = ca.Function("s", [x, th, P, F], [x + 0.01 * th, 1e3 * x, F],
    ...                    ["x", "theta_meas", "P_meas", "F_ref"],
    ...                    ["x_next", "P_cmd", "alpha_hat"])
    >>> out = export_c(step, [0.0], pathlib.Path(tempfile.mkdtemp()) / "c",
    ...                sample_rate_hz=100.0)
    >>> sorted(out.files)[:3]
    ['Makefile', 'README.txt', 'wingctl_ctrl.c']
    """
    target = check_output_directory(directory, force)
    files = render(
        step,
        x0,
        sample_rate_hz=sample_rate_hz,
        latency_s=latency_s,
        float32=float32,
        prefix=prefix,
        provenance=provenance,
        state_labels=state_labels,
    )
    tmp = temporary_path(target)
    shutil.rmtree(tmp, ignore_errors=True)  # left by a killed process of this pid
    try:
        tmp.mkdir()
        for name, text in files.items():
            (tmp / name).write_text(text, encoding="utf-8")
        if not target.exists():
            os.rename(tmp, target)
        else:
            for name in files:
                os.replace(tmp / name, target / name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return ExportedController(Path(target), tuple(files), prefix)
