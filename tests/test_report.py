"""The PDF design report: verdict, content, provenance, reproducibility and a user's own wing."""

import math
import re
from pathlib import Path

import numpy as np
import pytest
from pypdf import PdfReader

import wingctl
from wingctl.analysis.break_sweep import ANALYSED_BREAKS
from wingctl.cli import main
from wingctl.params.spec import DesignSpec
from wingctl.report import Section, collect, config_hash, discover, render

ROOT = Path(__file__).resolve().parents[1]
P = wingctl.WingParams()

CHAPTERS = [
    "Executive summary",
    "The paper's numbers beside this design's",
    "Model",
    "The loop analysed",
    "Disturbance observer",
    "Gust rejection",
    "Margins and stability",
    "Frequency responses",
    "In water",
    "Will it work on the bench?",
    "Plant uncertainty",
    "Appendix: the specification",
    "Appendix: paper notes",
]


def _pages(path: Path) -> list[str]:
    return [" ".join(p.extract_text().split()) for p in PdfReader(path).pages]


@pytest.fixture(scope="module")
def pages(paper_report):
    return _pages(paper_report[2])


@pytest.fixture(scope="module")
def example_pages(example_report):
    return _pages(example_report[1])


def test_every_chapter_in_order(paper_report):
    outline = [
        e.title.split(" ", 1)[1]
        for e in PdfReader(paper_report[2]).outline
        if not isinstance(e, list)
    ]
    assert outline == CHAPTERS


def test_page_2_leads_with_the_verdict_and_the_binding_risk(pages, paper_report):
    data = paper_report[0]["summary"]
    p2 = pages[1]
    assert p2.startswith("wingctl design report") and "1 Executive summary FAIL" in p2
    # the binding risk of the paper's design: the e-skin break (paper-notes L4)
    assert "The binding risk is the e-skin measurement break (theta_meas)" in p2
    assert re.search(r"phase margin 2\.3 to 8\.2 deg", p2)
    assert re.search(r"delay margin 1[34]\.\d to [\d.]+ ms", p2)
    assert "[0.951, 2.17]" in p2  # fails below 0.95 of the sensor gain
    assert data["verdict"] == "FAIL" and data["binding_where"].startswith("the e-skin")


def test_the_spec_table_has_a_result_for_every_line(pages, paper_report):
    lines = paper_report[0]["summary"]["lines"]
    # twelve lines of the DesignSpec, two of the "In water" chapter, three of the bench
    assert len(lines) == 12 + 2 + 3 and {type(r["passed"]) for r in lines} == {bool}
    p2 = pages[1]
    results = re.findall(r"\b(pass|FAIL)\b", p2)
    assert len(results) >= len(lines)
    for r in lines:
        assert r["value"] in p2, r


def test_block_diagram_is_the_analysed_loop(paper_report):
    data, figures, _, _ = paper_report
    loop = wingctl.analysis.Analyser(P).loop
    texts = {t.get_text() for t in figures["loop-diagram"].axes[0].texts}
    assert {s.name for s in loop.syslist} <= texts
    assert data["loop"]["n_states"] == loop.nstates
    assert [b["name"] for b in data["loop"]["blocks"]] == [s.name for s in loop.syslist]


def test_frequency_and_time_domain_figures(paper_report):
    _, figures, _, _ = paper_report
    for name in (
        "frequency-gust",
        "frequency-sensitivity",
        "frequency-noise",
        "gusts-steps",
        "gusts-gusts",
        "montecarlo-histograms",
        "summary-margins",
        "margins-bode",
    ):
        assert name in figures, name
    # pressure and its rate in the step and gust figures, saturation shaded
    for name in ("gusts-steps", "gusts-gusts"):
        labels = [ax.get_ylabel() for ax in figures[name].axes]
        assert "P (kPa)" in labels and "dP/dt (kPa/s)" in labels


def test_time_domain_metrics_are_the_runs(pages, paper_report):
    from wingctl.studies import scenarios
    from wingctl.studies.transients import step_transients

    tr = step_transients(scenarios.steps(P), P, DesignSpec().settling_band)
    text = " ".join(pages)
    for r in tr:
        assert f"{r['settling_time']:.2f}" in text
        assert f"{1e3 * r['peak_error']:.1f}" in text
    assert "the command at a limit" in text


def test_monte_carlo_section(pages, paper_report):
    mc = paper_report[0]["montecarlo"]
    text = " ".join(pages)
    assert f"{mc['pass_pct']} % of the plants meet all these lines" in text
    assert f"{mc['n']} plants are drawn" in text
    assert float(mc["pass_pct"]) <= 100


def test_in_water_section_compares_the_three_configurations(pages, paper_report):
    """The chapter shows the water study's own numbers, its figures and its verdict, and
    judges the spec's margins at the pressure command in water."""
    from wingctl.studies.water import water_study

    d, figures = paper_report[0]["water"], paper_report[1]
    text = " ".join(pages)
    start = text.index("model is quasi-steady: the lift follows")
    chapter = text[start : text.index("Plant uncertainty", start)]
    st = water_study(P, lift_refs=(P.F_ref,), n_alpha=5)
    gm = {r["quantity"]: r for r in st.rows()}["P_cmd gain margin"]
    for name in ("quasi-steady", "unsteady", "unsteady_observer"):
        assert f"{gm[name]:.4g}" in chapter  # the table's numbers are the study's
    assert "Verdict." in chapter and d["verdict"].split(".")[0] in " ".join(chapter.split())
    for name in ("water-margins", "water-gusts", "water-envelope", "water-observer_sweep"):
        assert name in figures, name
    lines = {ln["name"]: ln for ln in paper_report[0]["summary"]["lines"]}
    ex = st.extremes()["unsteady"]
    assert lines["gain margin in water"]["value"] == f"{ex['P_cmd_gain_margin_db']:.1f}"
    assert lines["phase margin in water"]["value"] == f"{ex['P_cmd_phase_margin_deg']:.1f}"
    # 1.7 dB and 9 deg against the spec's 6 dB and 45 deg: the paper's design fails both
    assert not lines["gain margin in water"]["passed"]


def test_bench_section_judges_both_designs_on_the_sampled_loop(pages, paper_report):
    """'Will it work on the bench?': the paper's design beside the tuned one at the spec's
    100 Hz and 20 ms, their numbers the bench study's, the stability region, the budget, and
    three spec lines: the paper's design fails the e-skin's lower scale (static, L4) and
    the disk margin."""
    from wingctl.sampled import Sampling
    from wingctl.studies.bench import bench_design

    d, figures = paper_report[0]["bench"], paper_report[1]
    text = " ".join(pages)
    start = text.index("Will it work on the bench? The analysis so far")
    chapter = text[start : text.index("Plant uncertainty", start)]
    assert d["labels"] == ["paper's design", "tuned (wingctl tune)"]
    assert "bench-region" in figures
    b = bench_design("paper's design", P, Sampling(100.0, 0.02))
    assert f"[{b.scale_range[0]:.4g}, {b.scale_range[1]:.4g}]" in chapter
    assert b.scale_range[0] > 0.95  # the static limit, worse at the envelope's ends
    assert "Each mrad of bias moves the steady lift by" in chapter and "Verdict." in chapter
    assert "paper's design: fails stability over the spec's e-skin scale range" in chapter
    lines = {ln["name"]: ln for ln in paper_report[0]["summary"]["lines"]}
    assert not lines["lowest stable e-skin scale"]["passed"]
    assert not lines["disk margin at every break"]["passed"]
    assert lines["highest stable e-skin scale"]["passed"]


def test_calibrated_numbers_say_so_beside_the_number(pages):
    # the report's own chapters (the paper-notes appendix quotes the paper's printed values)
    text = " ".join(pages)
    text = text[: text.rindex("Appendix: paper notes")]
    text = re.sub(r"(\w)- (\w)", r"\1\2", text)  # undo hyphenation at line ends
    for number in ("0.0734", "0.1103", "0.665"):
        for m in re.finditer(re.escape(number), text):
            window = text[max(0, m.start() - 150) : m.end() + 150]
            assert "calibrated, not predicted" in window, window


def test_reproduce_labels_the_calibrated_rows(capsys):
    assert main(["reproduce"]) == 0
    out = capsys.readouterr().out
    rows = [ln for ln in out.splitlines() if ln.startswith("gusts:")]
    assert len(rows) == 2 and all("calibrated, not predicted" in ln for ln in rows)
    assert main(["reproduce", "--json"]) == 0
    import json

    by = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert by["gusts: controlled lift RMSE"]["provenance"].startswith("calibrated")
    assert by["k"]["provenance"] == "computed"


def test_readme_labels_the_calibrated_numbers():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for ln in text.splitlines():
        if "0.0734" in ln or "0.1103" in ln:
            assert "calibrated" in ln, ln


def test_the_papers_wing_is_validated_against_table_i(pages):
    text = " ".join(pages)
    assert "Table I of the paper" in text and "No validation data" not in text


def test_a_users_wing_gets_its_own_report(example_pages, example_report):
    example, _ = example_report
    stiff = wingctl.WingParams.from_toml(example)
    text = " ".join(example_pages)
    assert stiff.name in text and config_hash(stiff, DesignSpec.from_toml(example)) in text
    summary = example_pages[1]
    tp = wingctl.trim(stiff.F_ref, 0.0, stiff)
    assert f"{tp.P:.1f} Pa (this wing's trim pressure)" in summary
    assert "53582" not in summary and "53600" not in summary
    _, hi = wingctl.full_rejection_range(stiff.F_ref, stiff)
    assert f"{math.degrees(hi):.2f}" in summary


def test_a_users_wing_is_not_validated_against_the_papers_data(example_pages):
    text = " ".join(example_pages)
    assert "No validation data for this configuration." in text
    assert "changes E_w" in text
    assert "thin-airfoil refit" not in text  # no refit of the paper's data to this wing
    assert not re.search(r"-15\d\.\d %", text)


def test_a_users_spec_table_is_applied(example_pages, example_report):
    example, _ = example_report
    spec = DesignSpec.from_toml(example)
    assert spec != DesignSpec()  # the example carries a [spec] table
    text = " ".join(example_pages)
    changed = [f.name for f in spec.__dataclass_fields__.values()
               if getattr(spec, f.name) != getattr(DesignSpec(), f.name)]  # fmt: skip
    assert changed and f"This configuration changes {', '.join(changed)}" in text


def test_given_data_is_validated_and_large_refits_explained(tmp_path):
    # the model chapter alone, as collect() runs it (the whole report is built elsewhere)
    from wingctl.report.context import ReportContext
    from wingctl.report.sections.model import SECTION as MODEL

    stiff = wingctl.WingParams.from_toml(ROOT / "examples" / "stiff_tail.toml")
    ctx = ReportContext(
        stiff,
        validation_data=ROOT / "wingctl" / "data" / "table_i.csv",
        montecarlo_runs=4,
        sensitivity=_tiny_sensitivity(),
        sections=discover(),
    )
    v = MODEL.collect(ctx)[0]["validation"]
    assert v["available"] and v["label"] == "table_i.csv"
    large = [r["name"] for r in v["fits"] if r["large"]]
    assert large == ["tau_theta", "tau_alpha"]  # -152 % and -150 %: the stiffer tail
    assert "more than 10 %" in v["explanation"] and "stiffness" in v["explanation"]


def _tiny_sensitivity():
    return {
        "amplitude": np.radians([5.0, 10.0]),
        "duration": np.array([2.0, 4.0]),
        "rmse_controlled": np.ones((2, 2)),
        "rmse_uncontrolled": 2 * np.ones((2, 2)),
        "ratio": 0.5 * np.ones((2, 2)),
    }


def test_bad_validation_data_fails_before_any_study(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("theta,alpha\n0.3,nope\n")
    assert main(["report", "--validation-data", str(bad), "-o", str(tmp_path / "r.pdf")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wingctl: error:") and "bad.csv" in err[0]
    assert not (tmp_path / "r.pdf").exists()


def test_sections_are_discovered_in_order():
    sections = discover()
    assert [s.order for s in sections] == sorted(s.order for s in sections)
    names = [s.name for s in sections]
    for name in names:
        assert (ROOT / "reports" / "templates" / "sections" / f"{name}.typ").is_file()
    assert names[0] == "summary"


def test_a_section_is_added_by_adding_its_files(tmp_path, monkeypatch, paper_report):
    """A new chapter (e.g. 'Will it work on the bench?') needs its module and template only."""
    import shutil

    import wingctl.report.content as content
    from wingctl.studies.compliance import SpecLine

    templates = tmp_path / "templates"
    shutil.copytree(ROOT / "reports" / "templates", templates)
    (templates / "sections" / "demo.typ").write_text(
        '#import "/lib.typ": *\n= A demonstration chapter\n#data.demo.text\n'
    )
    monkeypatch.setenv("WINGCTL_TEMPLATES", str(templates))
    demo = Section(
        "demo",
        66,
        lambda ctx: ({"text": f"{len(ctx.compliance.lines)} lines judged"}, {}),
        spec_lines=lambda ctx: [SpecLine("demo", "a demo line", "demo", 1, 2, "<=", "", "1")],
    )
    monkeypatch.setattr(content, "discover", lambda: [*discover(), demo])
    data, figures = collect(P, montecarlo_runs=4, sensitivity=_tiny_sensitivity())
    assert data["sections"].index("demo") == data["sections"].index("water") + 1
    # its spec line joins the verdict (12 of the DesignSpec, 2 of "In water", 3 of the bench)
    assert len(data["summary"]["lines"]) == 12 + 2 + 3 + 1
    out = tmp_path / "r.pdf"
    out.write_bytes(render(data, figures))
    assert "A demonstration chapter" in " ".join(_pages(out))


def test_fonts_are_embedded(paper_report):
    reader = PdfReader(paper_report[2])
    fonts = set()
    for page in reader.pages:
        for f in page["/Resources"].get("/Font", {}).values():
            desc = f.get_object()["/DescendantFonts"][0].get_object()["/FontDescriptor"]
            fonts.add(
                any(k in desc.get_object() for k in ("/FontFile", "/FontFile2", "/FontFile3"))
            )
    assert fonts == {True}


def test_rebuild_is_byte_identical(paper_report):
    data, figures = collect(P)
    assert render(data, figures) == paper_report[2].read_bytes()


def test_margins_at_every_analysed_break(paper_report):
    rows = paper_report[0]["margins"]["breaks"]
    assert [r["at"] for r in rows] == list(ANALYSED_BREAKS)
    m = wingctl.analysis.analyse(0.2, 0.0).margins_P
    assert rows[0]["pm"] == f"{m.phase_margin_deg:.1f}"


def test_config_write_refuses_to_overwrite(tmp_path, capsys):
    path = tmp_path / "w.toml"
    assert main(["config", "--write", str(path)]) == 0
    assert wingctl.WingParams.from_toml(path) == wingctl.WingParams()
    assert main(["config", "--write", str(path)]) == 2
    assert "exists; use --force" in capsys.readouterr().err
    assert main(["config", "--write", str(path), "--force"]) == 0


def test_the_readmes_first_image_is_the_executive_summary():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    first = re.search(r'<img src="([^"]+)"', readme).group(1)
    make = (ROOT / "Makefile").read_text(encoding="utf-8")
    target = make[make.index("readme-images:") :]
    # written by `make readme-images` from page 2 (the executive summary, tested above)
    assert re.search(rf"--png {re.escape(first)} --png-page 2\b", target), target[:300]
    from PIL import Image

    with Image.open(ROOT / first) as im:
        w, h = im.size
    assert abs(h / w - 297 / 210) < 0.01  # an A4 page
