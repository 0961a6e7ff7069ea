"""The allocator setting that spares a run's arrays their page faults (wingctl.sim.memory)."""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import pytest

from wingctl.sim import memory


def _pad_in_fresh_process(value: str | None, **extra: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("WINGCTL_TOP_PAD", None)
    env.pop("MALLOC_TOP_PAD_", None)
    env.update(extra)
    if value is not None:
        env["WINGCTL_TOP_PAD"] = value
    # the module alone, without importing the package (it needs nothing of it)
    code = (
        "import importlib.util as u; s = u.spec_from_file_location('m', sys.argv[1]); "
        "m = u.module_from_spec(s); s.loader.exec_module(m); print(m.keep_heap_pad())"
    )
    return subprocess.run(
        [sys.executable, "-c", "import sys; " + code, memory.__file__],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc only")
def test_the_pad_is_set_once_per_process_and_can_be_changed_or_left_alone():
    assert _pad_in_fresh_process(None).stdout.strip() == str(memory.TOP_PAD)
    assert _pad_in_fresh_process(str(2**20)).stdout.strip() == str(2**20)
    assert _pad_in_fresh_process("0").stdout.strip() == "0"
    # the user's own glibc setting is not overwritten
    assert _pad_in_fresh_process(None, MALLOC_TOP_PAD_="1048576").stdout.strip() == "0"


@pytest.mark.parametrize("bad", ["-1", "lots", str(2**30 + 1), "1.5"])
def test_a_bad_pad_names_the_variable_and_its_range(bad):
    run = _pad_in_fresh_process(bad)
    assert run.returncode != 0
    assert "WINGCTL_TOP_PAD" in run.stderr and "[0, 2**30]" in run.stderr
