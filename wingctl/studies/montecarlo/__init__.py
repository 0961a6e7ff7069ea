"""Batch Monte Carlo of the gust loop: many runs over gusts and plant uncertainty.

>>> from wingctl.studies.montecarlo import montecarlo
>>> df = montecarlo(4, seed=1, progress=False)      # doctest: +SKIP
>>> list(df.columns[-5:])                           # doctest: +SKIP
['lift_rmse', 'lift_peak_error', 'alpha_hat_rmse', 'alpha_hat_peak_error', 'saturation_time']

Runs are split into chunks and executed in this process (``workers=1``), in
a local process pool (``workers > 1``), or on a Dask cluster
(``backend="dask"`` with a ``distributed.Client``).  Every backend computes
each run with the same code and the same numbers, so the DataFrame does not
depend on the backend or the number of workers.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TYPE_CHECKING

from ...params import WingParams
from ..pool import local_map

if TYPE_CHECKING:
    import pandas
from .runs import METRICS, _batch, run_rows, single_run, uncertain_loop
from .spec import DEFAULT_SPREAD, Uncertainty, sample

__all__ = [
    "DEFAULT_SPREAD",
    "METRICS",
    "Uncertainty",
    "montecarlo",
    "sample",
    "single_run",
    "uncertain_loop",
]


def _chunks(rows: list[dict], size: int) -> list[tuple[int, list[dict]]]:
    return [(i, rows[i : i + size]) for i in range(0, len(rows), size)]


def _run_chunk(args) -> tuple[int, list[dict]]:
    from ...sim.threads import single_threaded_blas

    start, rows, params, dt = args
    with single_threaded_blas():
        return start, run_rows(rows, params, dt)


def _local(tasks, workers: int, tick: Callable[[int], None]):
    if workers > 1:
        # the compiled loop is built here first; forked workers inherit it
        _batch(tasks[0][2])
    for res in local_map(_run_chunk, tasks, workers):
        tick(len(res[1]))
        yield res


def _dask(tasks, client, tick: Callable[[int], None]):
    from distributed import as_completed

    futures = client.map(_run_chunk, tasks, pure=False)
    try:
        for fut in as_completed(futures):
            res = fut.result()
            tick(len(res[1]))
            yield res
    except BaseException:
        client.cancel(futures)
        raise


def montecarlo(
    n: int,
    *,
    params: WingParams | None = None,
    uncertainty: Uncertainty | None = None,
    seed: int | None = 0,
    workers: int | None = None,
    backend: str = "local",
    client=None,
    chunk_size: int | None = None,
    dt: float = 0.02,
    progress: bool | None = None,
    eskin: tuple[float, float] | None = None,
) -> pandas.DataFrame:
    """Run ``n`` closed-loop gust simulations over gusts and plant uncertainty.

    Each run draws a gust train (amplitude, duration) and a plant (stiffness,
    damping, lift-fit coefficients, tau_p, see :class:`Uncertainty`); the
    observer and controller keep the nominal wing.  Each run equals
    :func:`single_run` of its row exactly.

    Parameters
    ----------
    n : int
        Number of runs.
    params : WingParams, optional
        The nominal wing (default the paper's).
    uncertainty : Uncertainty, optional
        The distributions (default :class:`Uncertainty()`; a calibration's:
        :meth:`Uncertainty.from_calibration`).
    seed : int, optional
        Seed of the samples (default 0: reproducible).
    workers : int, optional
        Local processes (default: the CPU count); 1 runs in this process.
    backend : {"local", "dask"}
        ``"dask"`` submits the chunks to ``client`` (a
        ``distributed.Client``, e.g. on a ``LocalCluster``).
    client : distributed.Client, optional
        Required for ``backend="dask"``.
    chunk_size : int, optional
        Runs per task (default: about 8 tasks per worker, at most 50 runs).
    dt : float
        Sample time of inputs and outputs, s.
    progress : bool, optional
        Show a tqdm progress bar on stderr (default: when stderr is a terminal).
    eskin : (float, float), optional
        Every run's e-skin reading ``g theta + b``: (scale g, bias b rad), where the
        uncertainty does not draw it (adds the ``eskin_scale``, ``eskin_bias`` columns).

    Returns
    -------
    pandas.DataFrame
        Index ``run``; the sampled ``amplitude`` (rad), ``duration`` (s) and
        plant parameters, then the metrics :data:`METRICS` (see
        :func:`single_run` for their units) and ``error``: empty, or why the
        run has no metrics (NaN), e.g. a plant that the nominal controller
        cannot hold at rest.
    """
    import pandas as pd
    from tqdm.auto import tqdm

    p = WingParams() if params is None else params
    spec = Uncertainty() if uncertainty is None else uncertainty
    if backend not in ("local", "dask"):
        raise ValueError(f"backend must be 'local' or 'dask', got {backend!r}")
    if backend == "dask" and client is None:
        raise ValueError("backend='dask' needs a distributed.Client as client=")
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers = {workers!r} must be an integer >= 1")
    if not (dt > 0):
        raise ValueError(f"dt = {dt!r} s must be > 0")
    df = sample(n, spec, p, seed)
    if eskin is not None:
        for col, v in zip(("eskin_scale", "eskin_bias"), eskin, strict=True):
            if col not in df:
                df[col] = float(v)
    rows = df.to_dict("records")
    if chunk_size is None:
        chunk_size = max(1, min(50, -(-n // (8 * workers))))
    tasks = [(start, chunk, p, dt) for start, chunk in _chunks(rows, chunk_size)]
    results: dict[int, list[dict]] = {}
    bar = tqdm(
        total=n, desc="montecarlo", unit="run", disable=None if progress is None else not progress
    )
    try:
        runner = (
            _dask(tasks, client, bar.update)
            if backend == "dask"
            else _local(tasks, min(workers, len(tasks)), bar.update)
        )
        for start, metrics in runner:
            results[start] = metrics
    finally:
        bar.close()
    metrics = [m for start in sorted(results) for m in results[start]]
    out = pd.DataFrame(metrics, index=df.index, columns=[*METRICS, "error"])
    res = pd.concat([df, out], axis=1)
    res.attrs["refused"] = df.attrs.get("refused", 0.0)
    return res
