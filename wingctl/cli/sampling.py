"""The sensor-reality options shared by simulate, analyse, montecarlo and report.

``--sample-rate HZ`` and ``--latency S`` switch to the sampled loop
(:mod:`wingctl.sampled`); without ``--sample-rate`` the continuous loop runs,
unchanged.  ``--eskin-scale G`` and ``--eskin-bias RAD`` set the e-skin
reading ``g theta + b`` of either loop.
"""

from __future__ import annotations

import argparse

from .options import add_numeric

__all__ = ["add_sampling", "sampling_from"]


def add_sampling(p: argparse.ArgumentParser) -> None:
    """Add ``--sample-rate``, ``--latency``, ``--eskin-scale`` and ``--eskin-bias``."""
    add_numeric(
        p,
        "--sample-rate",
        default_text="none: the continuous loop, the paper's idealisation",
    )
    add_numeric(p, "--latency", default_text="0; only with --sample-rate")
    add_numeric(p, "--eskin-scale", default=1.0)
    add_numeric(p, "--eskin-bias", default=0.0)


def sampling_from(args: argparse.Namespace, params):
    """The :class:`~wingctl.sampled.Sampling` of the options (None: continuous), checked
    against the design's minimum rate.

    Raises
    ------
    ParameterError
        A rate below :func:`~wingctl.sampled.min_sample_rate`.
    ValueError
        ``--latency`` without ``--sample-rate``.
    """
    rate = getattr(args, "sample_rate", None)
    latency = getattr(args, "latency", None)
    if rate is None:
        if latency is not None:
            raise ValueError("--latency needs --sample-rate (the continuous loop has none)")
        return None
    from ..sampled import Sampling, check_sampling

    return check_sampling(Sampling(rate, 0.0 if latency is None else latency), params)


def describe(args: argparse.Namespace, sampling) -> dict:
    """What a provenance block records of these options."""
    rec = {
        "eskin_scale": float(args.eskin_scale),
        "eskin_bias_rad": float(args.eskin_bias),
    }
    if sampling is not None:
        rec["sample_rate_Hz"] = sampling.rate_hz
        rec["latency_s"] = sampling.latency_s
    return rec
