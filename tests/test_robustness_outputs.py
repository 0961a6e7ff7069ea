"""Output files: one overwrite policy, checked before any work; whole files with provenance.

Issue 14: a simulate ``-o`` overwrote any file, even its own input, while
``config --write`` needed ``--force``; output paths were checked only after
the whole computation; output without a seed was not reproducible and the
CSV carried no units.  Each case below names the command line and the
fragment of its one-line error; the computation is replaced by a function
that fails the test, so "checked before any work" is tested, not assumed.
"""

import math
import sys

import numpy as np
import pandas as pd
import pytest

import wingctl
from wingctl.cli import main
from wingctl.files import atomic_write, temporary_path
from wingctl.io import read_columns, read_provenance, read_time_series, write_columns
from wingctl.provenance import config_sha256, file_sha256

COLUMNS = ["t", "alpha", "alpha_hat", "theta", "theta_ref", "P", "P_cmd", "F_l"]


@pytest.fixture
def files(tmp_path):
    t = np.round(np.arange(0.0, 2.0 + 1e-9, 0.01), 2)
    good = tmp_path / "good.csv"
    good.write_text("t,alpha\n" + "".join(f"{float(x)!r},0.02\n" for x in t))
    (tmp_path / "wing.toml").write_text('name = "mine"\n[material]\nE_w = 1.2e5\n')
    (tmp_path / "exists.csv").write_text("precious\n")
    (tmp_path / "sub").mkdir()
    return {"good": good, "dir": tmp_path}


SIM = ["simulate", "--alpha", "{good}"]
REPORT = ["report"]
MC = ["montecarlo", "--n", "2", "--workers", "1", "--no-progress"]
PATH_CASES = {
    "simulate over its own input": (
        [*SIM, "-o", "{good}"],
        "is the input file of --alpha; refusing to overwrite an input",
    ),
    "simulate over its own input, forced": (
        [*SIM, "-o", "{good}", "--force"],
        "--force does not change this",
    ),
    "simulate over its input through another spelling": (
        [*SIM, "-o", "{dir}/sub/../good.csv", "--force"],
        "is the input file of --alpha",
    ),
    "simulate over its configuration": (
        [*SIM, "--config", "{dir}/wing.toml", "-o", "{dir}/wing.toml", "--force"],
        "is the input file of --config",
    ),
    "simulate over an existing file": (
        [*SIM, "-o", "{dir}/exists.csv"],
        "exists.csv exists; use --force to overwrite it",
    ),
    "simulate into a directory": ([*SIM, "-o", "{dir}/sub"], "sub is a directory"),
    "simulate into a missing folder": ([*SIM, "-o", "{dir}/none/o.csv"], "none does not exist"),
    "simulate below a file": ([*SIM, "-o", "{good}/o.csv"], "good.csv is not a directory"),
    "simulate into a device": ([*SIM, "-o", "/dev/null", "--force"], "is not a regular file"),
    "simulate to an empty path": ([*SIM, "-o", ""], "--output: empty path"),
    "report into a directory": ([*REPORT, "-o", "{dir}/sub"], "sub is a directory"),
    "report over an existing file": ([*REPORT, "-o", "{dir}/exists.csv"], "exists; use --force"),
    "report into a missing folder": ([*REPORT, "-o", "{dir}/none/r.pdf"], "does not exist"),
    "report over its configuration": (
        [*REPORT, "--config", "{dir}/wing.toml", "-o", "{dir}/wing.toml", "--force"],
        "is the input file of --config",
    ),
    "report PNG over the PDF": (
        [*REPORT, "-o", "{dir}/r.pdf", "--png", "{dir}/r.pdf"],
        "--png {dir}/r.pdf is also the output of --output",
    ),
    "report PNG over an existing file": (
        [*REPORT, "-o", "{dir}/r.pdf", "--png", "{dir}/exists.csv"],
        "--png {dir}/exists.csv exists",
    ),
    "montecarlo over its configuration": (
        [*MC, "--config", "{dir}/wing.toml", "-o", "{dir}/wing.toml", "--force"],
        "is the input file of --config",
    ),
    "montecarlo over an existing file": ([*MC, "-o", "{dir}/exists.csv"], "exists; use --force"),
    "montecarlo into a directory": ([*MC, "-o", "{dir}/sub"], "is a directory"),
    "config write over an existing file": (
        ["config", "--write", "{dir}/exists.csv"],
        "--write {dir}/exists.csv exists; use --force",
    ),
    "config write into a missing folder": (
        ["config", "--write", "{dir}/none/w.toml"],
        "does not exist",
    ),
    "config write into a directory": (["config", "--write", "{dir}/sub"], "is a directory"),
}


def _argv(template, files):
    return [a.format(dir=files["dir"], good=files["good"]) for a in template]


@pytest.fixture
def no_computation(monkeypatch):
    """Every command's computation fails the test if it is reached."""
    import wingctl.params
    import wingctl.report
    import wingctl.studies.montecarlo

    def computed(*args, **kwargs):
        raise AssertionError("the computation started before the output path was checked")

    monkeypatch.setattr(sys.modules["wingctl.sim"], "simulate", computed)
    monkeypatch.setattr(wingctl.report, "build_report", computed)
    monkeypatch.setattr(wingctl.studies.montecarlo, "montecarlo", computed)
    monkeypatch.setattr(wingctl.params.WingParams, "to_toml", computed)


@pytest.mark.parametrize("case", list(PATH_CASES))
def test_bad_output_path_exits_2_before_any_work(case, files, capsys, no_computation):
    template, fragment = PATH_CASES[case]
    before = {p: p.read_bytes() for p in files["dir"].rglob("*") if p.is_file()}
    assert main(_argv(template, files)) == 2
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("wingctl: error: ")
    assert fragment.format(dir=files["dir"]) in lines[0], lines[0]
    assert out == ""
    # nothing written, nothing changed, nothing left behind
    after = {p: p.read_bytes() for p in files["dir"].rglob("*") if p.is_file()}
    assert after == before


def test_force_replaces_an_output_and_nothing_else(files, capsys):
    out = files["dir"] / "exists.csv"
    argv = _argv([*SIM, "-o", str(out), "--seed", "1"], files)
    assert main(argv) == 2
    assert out.read_text() == "precious\n"
    assert main([*argv, "--force"]) == 0
    assert read_columns(out, COLUMNS)["t"].size == 201
    # the same policy on every command: config --write and report -o too
    toml = files["dir"] / "w.toml"
    assert main(["config", "--write", str(toml)]) == 0
    assert main(["config", "--write", str(toml)]) == 2
    assert main(["config", "--write", str(toml), "--force"]) == 0
    assert wingctl.WingParams.from_toml(toml) == wingctl.WingParams()
    assert sorted(p.name for p in files["dir"].iterdir()) == [
        "exists.csv",
        "good.csv",
        "sub",
        "w.toml",
        "wing.toml",
    ]  # no temporary or probe file left


def test_every_output_option_documents_the_policy():
    from wingctl.cli._main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        outputs = p.get_default("_outputs") or ()
        dirs = p.get_default("_output_dirs") or ()  # export --c DIR
        force = [a for a in p._actions if "--force" in a.option_strings]
        assert bool(outputs or dirs) == bool(force), name
        for dest, flag, _ in outputs:
            action = next(a for a in p._actions if a.dest == dest)
            assert "refused if it exists, unless --force" in action.help, (name, flag)
        for dest, flag in dirs:
            action = next(a for a in p._actions if a.dest == dest)
            assert "refused if it exists and is not empty, unless --force" in action.help, flag
        if force:
            assert "an input file is never overwritten" in force[0].help
    doc = sys.modules["wingctl.cli._main"].__doc__
    assert "never one of the command's input files" in doc and "--force" in doc


# -- atomic writes ---------------------------------------------------------------------
def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    out = tmp_path / "o.csv"
    out.write_text("old\n")
    import csv

    real_writer = csv.writer

    class Interrupting:
        def __init__(self, fh, **kw):
            self.w, self.rows = real_writer(fh, **kw), 0

        def writerow(self, row):
            self.rows += 1
            if self.rows == 3:
                raise KeyboardInterrupt  # Ctrl-C half way through the rows
            self.w.writerow(row)

    monkeypatch.setattr(csv, "writer", Interrupting)
    with pytest.raises(KeyboardInterrupt):
        write_columns(out, {"t": [0.0, 1.0, 2.0], "x": [1.0, 2.0, 3.0]})
    assert out.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["o.csv"]


def test_atomic_write_goes_through_links_and_refuses_an_empty_block(tmp_path):
    target = tmp_path / "real.csv"
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    with atomic_write(link) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".real.csv.wingctl-")
        tmp.write_text("new")
    assert link.is_symlink() and target.read_text() == "new"
    with pytest.raises(FileNotFoundError, match="nothing was written"), atomic_write(target):
        pass
    assert target.read_text() == "new"
    assert temporary_path(target, 123).name == ".real.csv.wingctl-123.tmp"


# -- provenance and units (simulate -o) ------------------------------------------------
def test_simulate_output_records_units_and_provenance(files, capsys):
    out = files["dir"] / "o.csv"
    cfg = files["dir"] / "wing.toml"
    argv = [*_argv(SIM, files), "--noise-std", "1e-3", "--config", str(cfg), "-o", str(out)]
    assert main(argv) == 0
    prov = read_provenance(out)
    mine = wingctl.WingParams.from_toml(cfg)
    assert prov["wingctl_version"] == wingctl.__version__
    assert prov["config"] == "mine" and prov["config_file"] == str(cfg)
    assert prov["config_sha256"] == config_sha256(mine) != config_sha256(wingctl.WingParams())
    assert prov["input_sha256"] == file_sha256(files["good"])
    assert prov["seed_generated"] is True and 0 <= prov["seed"] <= 2**32 - 1
    assert prov["lift_ref_N"] == mine.F_ref and prov["noise_std_rad"] == 1e-3
    assert prov["units"] == {
        "t": "s",
        "alpha": "rad",
        "alpha_hat": "rad",
        "theta": "rad",
        "theta_ref": "rad",
        "P": "Pa",
        "P_cmd": "Pa",
        "F_l": "N",
    }
    # wingctl's own readers read the output back (comments skipped) ...
    cols = read_columns(out, COLUMNS)
    assert read_columns(out, ["t", "alpha"], COLUMNS[2:])["t"].size == cols["t"].size == 201
    # ... and so does pandas, told about the comments
    df = pd.read_csv(out, comment="#")
    assert list(df.columns) == COLUMNS and len(df) == 201
    np.testing.assert_array_equal(df["alpha_hat"].to_numpy(), cols["alpha_hat"])


def test_a_run_without_seed_is_repeated_exactly_from_its_recorded_seed(files, capsys):
    a, b = files["dir"] / "a.csv", files["dir"] / "b.csv"
    base = [*_argv(SIM, files), "--noise-std", "1e-3"]
    assert main([*base, "-o", str(a)]) == 0
    seed = read_provenance(a)["seed"]
    assert main([*base, "--seed", str(seed), "-o", str(b)]) == 0
    assert read_provenance(b)["seed"] == seed and read_provenance(b)["seed_generated"] is False
    data = [[ln for ln in p.read_text().splitlines() if not ln.startswith("#")] for p in (a, b)]
    assert data[0] == data[1]  # the same noise, to the last digit
    # and the noise is really random without a seed: a third run differs
    c = files["dir"] / "c.csv"
    assert main([*base, "-o", str(c)]) == 0
    assert read_provenance(c)["seed"] != seed
    assert not np.array_equal(
        read_columns(c, COLUMNS)["alpha_hat"], read_columns(a, COLUMNS)["alpha_hat"]
    )


def test_comment_lines_keep_file_line_numbers_in_errors(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("# made by hand\n# t in s\nt,alpha\n0,0\n# a note\n1,0\n0.5,0\n")
    with pytest.raises(
        wingctl.errors.CSVFormatError, match=r"line 7: t = 0.5 s does not increase"
    ):
        read_time_series(path, "alpha")
    path.write_text("## title only\nt,alpha\n0,nan\n")
    with pytest.raises(wingctl.errors.CSVFormatError, match="line 3: alpha = 'nan'"):
        read_time_series(path, "alpha")
    assert read_provenance(path) == {}


def test_provenance_refuses_values_toml_cannot_hold():
    from wingctl.provenance import comment_block

    with pytest.raises(ValueError, match="not finite"):
        comment_block({"x": math.nan})
