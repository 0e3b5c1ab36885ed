"""Assignment M3: `make report` writes an HTML report without code that needs no network, and its PDF.

The report is built from the notebook's executed copy of this test run (tests/executed.py): the
notebook test runs m3 anyway, and the report's own work is the conversion."""
import copy
import re

import pytest
from executed import executed_notebook
from offline_browser import CHROMIUM, offline_page, rendered, require_browser

from maneuverlib.cli import main
from maneuverlib.course import report
from maneuverlib.course.report import build_report


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The report built once for the whole file, from the run's executed m3 notebook."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(report, "execute", lambda path, timeout_s=300: copy.deepcopy(executed_notebook(path)))
        return build_report(tmp_path_factory.mktemp("report"), pdf=CHROMIUM is not None)


@pytest.fixture(scope="module")
def html(built):
    return built.html.read_text(encoding="utf-8")


@pytest.mark.slow
def test_report_builds_html_without_code(html):
    assert "Executive summary" in html and "All criteria are met" in html
    assert "turning: tactical diameter" in html         # the IMO table is in it
    assert "import math" not in html and "def " not in html and "display(" not in html


@pytest.mark.slow
def test_report_tables_have_plain_headers_with_units(html):
    for header in ("tactical diameter [m]", "time to 90° [s]", "drag along the path [% of R]", "Limit", "Unit"):
        assert header in html
    for python_name in ("advance_m", "tactical_diameter_m", "delta_X_pct_R", "path_drag_kN", "beta_deg"):
        assert python_name not in html


@pytest.mark.slow
def test_report_html_loads_no_script_from_the_network(built, html):
    assert re.findall(r'(?:src|href)="https?://[^"]*"', html) == []
    assert 'src="mathjax/tex-mml-chtml.js"' in html
    assert (built.html.parent / "mathjax" / "tex-mml-chtml.js").is_file()


@pytest.mark.slow
def test_report_math_renders_offline_with_no_raw_dollar(built):
    with offline_page() as (page, blocked):
        equations, text, images = rendered(page, built.html.resolve().as_uri())
    assert blocked == []
    assert equations >= 5          # v' = v/u, r' = rL/u, N_r, ... typeset by the local MathJax
    assert "$" not in text         # no TeX left as text
    assert images >= 1             # the trial figure


@pytest.mark.slow
def test_report_pdf_has_pages(built):
    require_browser()
    data = built.pdf.read_bytes()
    assert data.startswith(b"%PDF")
    assert len(re.findall(rb"/Type\s*/Page[^s]", data)) >= 2


def test_report_pdf_is_a4_with_page_numbers_and_captions(built, html):
    require_browser()
    boxes = re.findall(rb"/MediaBox\s*\[\s*0 0 ([\d.]+) ([\d.]+)\s*\]", built.pdf.read_bytes())
    assert boxes and all(abs(float(w) - 595.28) < 1 and abs(float(h) - 841.89) < 1 for w, h in boxes)  # A4 in pt
    assert "size: A4" in html and "counter(page)" in html
    assert "Figure 1." in html and "Table 1." in html and "Table 3." in html


def test_report_has_no_tooling_note_and_says_which_side(html):
    assert "make report" not in html and "Course map" not in html
    assert "turning: advance, starboard" in html and "turning: advance, port" in html
    assert "followed only until u -&gt; 0 (the model&#x27;s limit)" in html or "the model's limit)" in html
    assert "<th>Criterion (side)</th>" in html or ">Criterion (side)<" in html   # row labels in the one header row


def test_out_that_is_a_file_fails_before_the_notebook_runs(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(report, "execute", lambda *a, **k: pytest.fail("the notebook ran"))
    existing = tmp_path / "report.html"
    existing.write_text("mine")
    assert main(["report", "--out", str(existing)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "is an existing file" in err
    assert existing.read_text() == "mine"


def test_report_refuses_to_overwrite_without_force(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(report, "execute", lambda *a, **k: pytest.fail("the notebook ran"))
    (tmp_path / "m3_report.html").write_text("handed in")
    assert main(["report", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--force" in err
    assert (tmp_path / "m3_report.html").read_text() == "handed in"
