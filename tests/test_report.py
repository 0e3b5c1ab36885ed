"""Assignment M3: `make report` builds a standalone HTML report without code cells."""
from maneuverlib.course.report import build_report


def test_report_builds_html_without_code(tmp_path):
    html = build_report(tmp_path).read_text(encoding="utf-8")
    assert "Executive summary" in html and "All criteria are met" in html
    assert "turning: tactical diameter" in html         # the IMO table is in it
    assert "import math" not in html and "def " not in html and "display(" not in html
