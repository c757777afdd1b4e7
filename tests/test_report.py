"""`quatcurve paper` end to end on the quick setting; every linked file exists."""

import csv
import os
import re

import pytest

from quatcurve.cli import main
from quatcurve import report


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["paper", "--out", str(out), "--quick", "--trials", "3"]) == 0
    return out


def test_index_links_exist(quick_report):
    page = (quick_report / "index.html").read_text(encoding="utf-8")
    links = set(re.findall(r'(?:href|src)="([^"#][^"]*)"', page))
    assert len(links) >= 15
    for name in links:
        assert (quick_report / name).is_file(), name
        assert os.path.getsize(quick_report / name) > 0, name
    for fig in ("fig2_bernstein_cumulative.png", "fig3_hermite.png", "fig4_bspline_basis.png",
                "fig5_bspline_cumulative.png", "fig6_bspline_local.png", "multi_revolution_hermite.png"):
        assert fig in links
    assert 'class="fail"' not in page
    # no f-string placeholder left unformatted in the prose ({name} or {obj.attr})
    assert not re.findall(r"\{[A-Za-z_][\w.]*\}", page)
    # the paper's claims are stated against the numbers
    assert "Within ±5% for small variations" in page and "Much better when the variations are large" in page


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_continuity_verdicts_in_report(quick_report):
    rows = {r["curve"]: r["verdict"] for r in _rows(quick_report / "continuity.csv")}
    assert rows["ours: C² cubic B-spline through keyframes"] == "C2"
    assert rows["ours: piecewise slerp"] == "C0"
    assert rows["squad"] == "C1" and rows["Shoemake spline (slerp de Casteljau)"] == "C1"


def test_torque_tables_are_consistent(quick_report):
    trials = _rows(quick_report / "torque_bezier_trials.csv")
    assert len(trials) == 2 * 3   # two step sizes in --quick, three trials each
    summary = _rows(quick_report / "torque_bezier_summary.csv")
    small = [float(r["ours_E_alpha"]) / float(r["shoemake_E_alpha"]) for r in trials if r["step"] == "small"]
    row = [r for r in summary if r["step"] == "small" and r["measure"] == "∫|Ω̇|²dt"][0]
    assert float(row["median ours÷Shoemake"]) == pytest.approx(sorted(small)[1], rel=1e-9)
    local = _rows(quick_report / "fig6_local_control.csv")[0]
    assert float(local["max |Δq| outside support"]) == 0.0
    assert float(local["support start"]) <= float(local["first changed t"])
    assert float(local["last changed t"]) <= float(local["support end"])


def test_a_registered_section_appears(tmp_path):
    @report.section("A test section", order=99)
    def extra(ctx):
        with open(ctx.path("extra.txt"), "w") as f:
            f.write("x")
        return report.Section("<p>extra body</p>", ["extra.txt"])

    try:
        names = [e.title for e in report.registered()]
        assert names[-1] == "A test section"
    finally:
        report._REGISTRY.pop(f"{extra.__module__}.{extra.__name__}")


def test_bad_trials_is_a_usage_error(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path), "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err


# ---------- the minimum-torque section (issue 17, item 5) ----------

MT_TITLE = "Minimum-torque curves (the paper's open problem)"


def test_minimum_torque_section_is_in_the_report(quick_report):
    page = (quick_report / "index.html").read_text(encoding="utf-8")
    start = page.index(f">{MT_TITLE}</h2>".replace("'", "&#x27;"))
    body = page[start:page.index("<h2", start)]
    for name in ("minimum_torque_trials.csv", "minimum_torque_summary.csv", "minimum_torque_refinement.csv",
                 "minimum_torque_slew.csv", "minimum_torque_slew.png"):
        assert name in body
        assert os.path.getsize(quick_report / name) > 0
    assert 'class="fail"' not in body


def test_minimum_energy_rows_are_lowest_on_every_trial(quick_report):
    rows = _rows(quick_report / "minimum_torque_trials.csv")
    seeds = {r["seed"] for r in rows}
    methods = {r["method"] for r in rows}
    assert len(seeds) >= 4 and {"interpolate", "Shoemake", "squad", "scipy"} <= methods
    for s in seeds:
        by = {r["method"]: r for r in rows if r["seed"] == s}
        acc = float(by["min-acceleration"]["E_alpha"])
        tor = float(by["min-torque"]["E_tau"])
        for m, r in by.items():
            assert acc <= float(r["E_alpha"]) * (1 + 1e-9), (s, m)
            assert tor <= float(r["E_tau"]) * (1 + 1e-9), (s, m)
        # our B-splines are C²: no jump of Ω or Ω̇ at the keyframes; squad's Ω̇ jumps
        for m in ("min-acceleration", "min-torque"):
            assert float(by[m]["jump_omega"]) < 1e-9 and float(by[m]["jump_alpha"]) < 1e-9
        assert float(by["squad"]["jump_alpha"]) > 1e-3
    summary = _rows(quick_report / "minimum_torque_summary.csv")
    frac = "fraction of trials not below either optimum"
    assert all(float(r[frac]) == 1.0 for r in summary)


def test_refinement_column_is_monotone(quick_report):
    rows = _rows(quick_report / "minimum_torque_refinement.csv")
    assert rows[0]["knots_per_interval"] == "interpolate"
    assert [r["knots_per_interval"] for r in rows[1:]] == ["1", "2", "4", "8", "16"]
    for col in ("∫|Ω̇|² of min-acceleration (rad²/s³)", "∫|τ|² of min-torque ((N·m)²·s)"):
        e = [float(r[col]) for r in rows]
        # interpolate's curve lies in the kpi = 1 space; each space contains the previous one
        assert all(b <= a * (1 + 1e-9) for a, b in zip(e, e[1:])), (col, e)
        assert e[-1] < e[1]   # refining does lower it here (not a flat column)


def test_slew_table_meets_the_ends_and_min_torque_is_lowest(quick_report):
    rows = _rows(quick_report / "minimum_torque_slew.csv")
    slews = {r["slew"] for r in rows}
    assert {"direct", "two waypoints"} < slews
    for s in slews:
        by = {r["method"]: r for r in rows if r["slew"] == s}
        assert set(by) == {"min-torque", "min-acceleration", "Hermite", "Shoemake", "squad"}
        best = float(by["min-torque"]["∫|τ|² ((N·m)²·s)"])
        for m, r in by.items():
            assert float(r["end-rate miss (rad/s)"]) <= 1e-9 and float(r["attitude miss (rad)"]) <= 1e-9, (s, m)
            if m != "min-torque" and not s.startswith("long"):   # the long slew's optimum is local: tests/test_slew.py
                assert best < float(r["∫|τ|² ((N·m)²·s)"]), (s, m)
