"""`make site`: the course as a static Jupyter Book that renders its equations and figures offline.

The test builds the site with every notebook as a page (so every page's markdown goes through the
builder) but executes only the lesson it opens, 06 (math, tables, figures and an explorer), to keep
the suite short - and takes that lesson's executed copy from tests/executed.py, the run the notebook
test made (or makes) anyway; `make site` executes them all. A local HTTP server serves the HTML and a Chromium
that may load only local addresses opens the front page and the lesson.
"""
import copy
import functools
import html
import http.server
import re
import threading
from pathlib import Path

import pytest
from executed import executed_notebook
from offline_browser import offline_page, rendered

from maneuverlib.course.site import LIVE_NOTE, build_site, course_notebooks

pytestmark = pytest.mark.slow
LESSON = "06_circle_test"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    lesson = next(p for p in course_notebooks() if p.stem == LESSON)
    return build_site(tmp_path_factory.mktemp("site"), executed={LESSON: copy.deepcopy(executed_notebook(lesson))},
                      run_only={LESSON})


@pytest.fixture(scope="module")
def server(site):
    """Yield the base URL of a loopback HTTP server for the site's HTML."""
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=site.html_dir))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


def test_every_notebook_is_a_page_in_course_order(site):
    stems = [p.stem for p in course_notebooks()]
    toc = (site.html_dir.parents[1] / "src" / "_toc.yml").read_text()
    assert re.findall(r"file: notebooks/(\w+)", toc) == [s for s in stems if s != "00_course"]
    for stem in stems:
        assert (site.html_dir / "notebooks" / f"{stem}.html").is_file(), stem
    assert site.front_page.is_file()


def test_the_api_reference_page_lists_the_public_api_from_the_docstrings(site):
    page = (site.html_dir / "docs" / "api.html").read_text(encoding="utf-8")
    for name in ("circle_test", "zigzag_test", "spiral_test", "steady_turn_curve", "evaluate", "InputError"):
        assert f'id="maneuverlib.{name}"' in page, name
    # numpydoc sections rendered (napoleon), with units and ranges from the docstring
    assert "Parameters" in page and "Returns" in page and "0.5 to 30 kn" in page


def test_the_api_page_covers_everything_the_package_exports():
    import maneuverlib  # noqa: PLC0415 - only this test needs the package itself
    source = (Path(__file__).resolve().parent.parent / "docs" / "site" / "api.md").read_text(encoding="utf-8")
    assert {n for n in maneuverlib.__all__ if f"maneuverlib.{n}\n" not in source} == set()


def test_no_page_loads_a_script_or_style_from_the_network(site):
    for page in site.html_dir.rglob("*.html"):
        text = page.read_text(encoding="utf-8")
        assert re.findall(r'<(?:script|link)[^>]*(?:src|href)="(?:https?:)?//[^"]*"', text) == [], page.name
        assert "widget-state+json" not in text and "embed-amd" not in text, page.name
    assert (site.html_dir / "mathjax3" / "tex-mml-chtml.js").is_file()


def test_the_explorer_is_its_static_figure_with_a_note(site):
    text = (site.html_dir / "notebooks" / f"{LESSON}.html").read_text(encoding="utf-8")
    note = text.find("explorer-note")
    assert note > 0 and "live in JupyterLab" in LIVE_NOTE
    assert "<img" in text[text.rfind("<img", 0, note) - 10:note]  # the explorer's figure precedes its note
    assert "explorer-table" in text                                # and its metrics


def test_front_page_and_a_lesson_render_equations_and_figures_offline(site, server):
    with offline_page() as (page, blocked):
        page.goto(f"{server}/{site.front_page.relative_to(site.html_dir).as_posix()}", wait_until="load")
        assert "Ship maneuverability" in page.title()
        assert page.locator(f"a[href*='{LESSON}']").count() >= 1          # the course map links the lessons
        equations, text, images = rendered(page, f"{server}/notebooks/{LESSON}.html")
        row = page.locator("tr", has_text="once the turn is steady")
        cells, in_table, row_text = row.locator("td").count(), row.locator("mjx-container").count(), row.inner_text()
    assert blocked == []
    assert equations >= 10 and images >= 3
    assert "$" not in text
    # The absolute value inside a table cell's math: the row keeps its two cells and the math renders.
    assert cells == 2 and in_table == 1 and "$" not in row_text


def test_every_page_carries_the_course_favicon(site):
    for page in (site.front_page, site.html_dir / "notebooks" / f"{LESSON}.html"):
        link = re.search(r'<link rel="icon" href="([^"]+)"', page.read_text(encoding="utf-8"))
        assert link, f"{page.name} has no favicon link"
        assert (page.parent / link.group(1)).resolve().is_file(), link.group(1)



COLUMN_PX = 688   # the book theme's text column at a 1280 px wide window
DISPLAY_MATH = re.compile(r'<div class="math notranslate nohighlight">(.*?)</div>', re.S)
# Typesets each display equation as a block of the page's own text; returns [the block's width, [widths]].
TYPESET_IN_COLUMN = """async (sources) => {
    const column = document.querySelector('div.math').parentElement;   // a section of the page's text
    const blocks = sources.map(tex => {
        const div = document.createElement('div');
        div.className = 'math notranslate nohighlight';
        div.textContent = tex;
        column.appendChild(div);
        return div;
    });
    await MathJax.typesetPromise(blocks);
    return [blocks[0].getBoundingClientRect().width,
            blocks.map(b => b.querySelector('mjx-math').getBoundingClientRect().width)];
}"""


@pytest.mark.browser
def test_every_display_equation_fits_the_text_column(site, server):
    """Every display equation of every page, typeset in one page's text column (one page load, not one per page)."""
    from offline_browser import WAIT_FOR_MATHJAX
    pages = sorted((site.html_dir / "notebooks").glob("*.html")) + [site.html_dir / "docs" / "model.html"]
    equations = [(path.name, html.unescape(tex).strip())
                 for path in pages for tex in DISPLAY_MATH.findall(path.read_text(encoding="utf-8"))]
    assert len(equations) >= 50, f"only {len(equations)} display equations found in the pages"
    with offline_page() as (page, _):
        page.set_viewport_size({"width": 1280, "height": 720})
        page.goto(f"{server}/docs/model.html", wait_until="load")
        page.evaluate(WAIT_FOR_MATHJAX)
        column, widths = page.evaluate(TYPESET_IN_COLUMN, [tex for _, tex in equations])
    assert column == pytest.approx(COLUMN_PX, abs=1)
    too_wide = [f"{name}: {width:.0f} px: {' '.join(tex.split())[:80]}"
                for (name, tex), width in zip(equations, widths) if width > COLUMN_PX]
    assert too_wide == [], "\n".join(too_wide)
