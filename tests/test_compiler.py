"""The C compilation of the engine's functions: flags, fallback, cache, bit-identical results."""

from __future__ import annotations

import os
import shutil
import stat

import casadi as ca
import numpy as np
import pytest

import wingctl
from wingctl.disturbances import gusts
from wingctl.sim import Simulator, compiler, engine
from wingctl.system import loop_model

CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def _fake_cc(tmp_path, body: str):
    """A compiler wrapper that logs each call and runs ``body`` (sh) before the real one."""
    log = tmp_path / "calls.log"
    script = tmp_path / "fakecc"
    script.write_text(f'#!/bin/sh\necho "$@" >> {log}\n{body}\nexec {CC} "$@"\n')
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return script, log


def _square():
    x = ca.SX.sym("x", 2)
    return ca.Function("square_fn", [x], [x * x + 1.0])


def test_compiler_without_native_flags_falls_back_and_the_cache_is_reused(tmp_path, monkeypatch):
    script, log = _fake_cc(tmp_path, 'case "$*" in *-march=native*) exit 1;; esac')
    monkeypatch.setenv("CC", str(script))
    monkeypatch.setenv("WINGCTL_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("WINGCTL_NO_COMPILE", raising=False)
    (fn,), compiled = compiler.compile_functions([_square()], "t")
    assert compiled
    np.testing.assert_array_equal(np.asarray(fn([2.0, 3.0])).ravel(), [5.0, 10.0])
    calls = log.read_text().splitlines()
    assert len(calls) == 2 and "-march=native" in calls[0] and "-march=native" not in calls[1]
    # an unchanged function is loaded from the cache: no further compiler call
    compiler.compile_functions([_square()], "t")
    assert len(log.read_text().splitlines()) == 2


def test_a_failing_compiler_is_an_error_naming_the_source(tmp_path, monkeypatch):
    script, _ = _fake_cc(tmp_path, "echo 'no such thing' >&2; exit 1")
    monkeypatch.setenv("CC", str(script))
    monkeypatch.setenv("WINGCTL_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("WINGCTL_NO_COMPILE", raising=False)
    msg = r"the C compiler failed on t_square_fn_[0-9a-f]+\.c: no such thing"
    with pytest.raises(RuntimeError, match=msg):
        compiler.compile_functions([_square()], "t")
    assert not list((tmp_path / "cache").glob("*.so"))  # nothing half-written is kept


def test_optimised_code_gives_the_same_bits_as_plain_O2(tmp_path, monkeypatch):
    """-O3 -march=native without FMA contraction changes the speed, not the numbers: the
    run's adaptive steps would otherwise move the outputs at the solver tolerance."""
    p = wingctl.WingParams()
    t = gusts.PAPER_GUSTS.time(0.01)[:301]
    inputs = {"F_ref": p.F_ref, "alpha": gusts.PAPER_GUSTS.alpha(t)}
    loop = wingctl.closed_loop(p)
    runs = []
    plain = ("-O2", "-fPIC", "-shared")
    assert compiler.FLAGS != plain
    for flags, native in ((compiler.FLAGS, compiler.NATIVE), (plain, ())):
        monkeypatch.setattr(compiler, "FLAGS", flags)
        monkeypatch.setattr(compiler, "NATIVE", native)
        monkeypatch.setenv("WINGCTL_CACHE", str(tmp_path / f"cache{len(native)}"))
        engine._functions.cache_clear()  # the per-process memo would hand back the first
        sim = Simulator(loop_model(loop))
        assert sim.compiled
        r = wingctl.simulate(loop, t, inputs, "trim", simulator=sim)
        runs.append(np.asarray(r.outputs))
    engine._functions.cache_clear()
    assert os.listdir(tmp_path / "cache2") and os.listdir(tmp_path / "cache0")
    np.testing.assert_array_equal(runs[0], runs[1])


def test_hand_written_code_is_compiled_apart_and_linked_with_the_functions_it_calls(
    tmp_path, monkeypatch
):
    """A unit's hand-written C is a file of its own (compiled in parallel with the
    generated one, each again with the plain flags where -march=native is refused) and
    the two objects are linked into one library whose plain C symbol ctypes loads."""
    script, log = _fake_cc(tmp_path, 'case "$*" in *-march=native*) exit 1;; esac')
    monkeypatch.setenv("CC", str(script))
    monkeypatch.setenv("WINGCTL_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("WINGCTL_NO_COMPILE", raising=False)
    code = """
CASADI_SYMBOL_EXPORT double t_twice_square(double v) {
  const casadi_real x[2] = {v, 0.0};
  casadi_real y[2];
  const casadi_real* arg[1] = {x};
  casadi_real* res[1] = {y};
  if (square_fn(arg, res, 0, 0, 0)) return -1.0;
  return 2.0 * y[0];
}
"""
    unit = compiler.CUnit((_square(),), code, (), ("t_twice_square",))
    (fn,), compiled = compiler.compile_functions([], "t", [unit])
    assert compiled
    import ctypes

    fn.restype, fn.argtypes = ctypes.c_double, [ctypes.c_double]
    assert fn(3.0) == 2.0 * (3.0 * 3.0 + 1.0)
    calls = log.read_text().splitlines()
    compiles = [c for c in calls if " -c " in f" {c} "]
    assert len(compiles) == 4  # two files, each refused with -march=native, then plain
    assert sum("-march=native" in c for c in compiles) == 2
    (link,) = [c for c in calls if c.startswith("-shared")]
    assert link.count(".o") == 2
