"""Assignment M3: run the report notebook and export it without code cells, as HTML and as PDF.

The HTML needs no network: MathJax 3 is copied next to it (``mathjax/``) and no script comes from a
CDN. The PDF is printed from that HTML by a headless Chromium, after MathJax has typeset the page.
"""
import dataclasses
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..validate import InputError
from .mathjax import install_mathjax
from .paths import notebooks_dir
from .run import execute

# The lab template without its CDN scripts (require.js and mermaid are not used by the report) and
# with MathJax 3 configured for the $...$ and $$...$$ of the notebooks' markdown.
TEMPLATE = r"""{%- extends 'index.html.j2' -%}
{%- block html_head_js_requirejs -%}{%- endblock html_head_js_requirejs -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_js_mathjax -%}
<script>
window.MathJax = {
  tex: {inlineMath: [["$", "$"], ["\\(", "\\)"]], displayMath: [["$$", "$$"], ["\\[", "\\]"]],
        processEscapes: true, processEnvironments: true, tags: "ams"},
  options: {ignoreHtmlClass: "tex2jax_ignore", processHtmlClass: "tex2jax_process"}
};
</script>
<script src="{{ resources.mathjax_url }}"></script>
{%- endblock html_head_js_mathjax -%}
{%- block extra_css -%}
{{ super() }}
<style>
/* A document to hand in: A4, page numbers, tables that wrap instead of cutting, captions under figures. */
@page { size: A4; margin: 16mm 15mm 18mm 15mm;
        @bottom-center { content: "page " counter(page) " of " counter(pages); font-size: 9pt; color: #444; } }
@media print {
  body { font-size: 10.5pt; }
  .jp-OutputArea-output table { font-size: 9pt; }
  .jp-OutputArea-output img { max-width: 100%; height: auto; }
  .jp-Cell { break-inside: avoid; }
  h2, h3 { break-after: avoid; }
}
.jp-OutputArea-output table td, .jp-OutputArea-output table th { white-space: normal; max-width: 32em; }
.jp-RenderedMarkdown p em:only-child { display: block; }
</style>
{%- endblock extra_css -%}
"""
# Cells tagged so are for the student (how to build the report), not for its reader.
REMOVE_TAG = "remove-cell"
PDF_BUDGET_MS = 20000  # virtual time for MathJax to typeset before printing; costs no real time


@dataclasses.dataclass(frozen=True)
class ReportFiles:
    """The report as written: the HTML page and the PDF (None where no Chromium was found)."""

    html: Path
    pdf: Path | None


def find_chromium():
    """Return the path of a Chromium/Chrome executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def check_out_dir(out_dir, names, force=False):
    """Raise InputError if out_dir is a file or would overwrite one of names without force; return out_dir."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"--out {out_dir} is an existing file; give a folder for the report")
    if not force:
        existing = [str(out_dir / name) for name in names if (out_dir / name).exists()]
        if existing:
            raise InputError(f"{', '.join(existing)} exists; pass --force to overwrite")
    return out_dir


def to_html(nb, out_dir, stem):
    """Write the executed notebook nb as out_dir/stem.html without code, MathJax beside it; return the path."""
    import jinja2
    from nbconvert import HTMLExporter
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    entry = install_mathjax(out_dir / "mathjax")
    from nbconvert.preprocessors import TagRemovePreprocessor
    exporter = HTMLExporter(exclude_input=True, exclude_input_prompt=True, exclude_output_prompt=True,
                            extra_loaders=[jinja2.DictLoader({"report.html.j2": TEMPLATE})],
                            template_file="report.html.j2",
                            mathjax_url=entry.relative_to(out_dir).as_posix())
    exporter.register_preprocessor(TagRemovePreprocessor(remove_cell_tags={REMOVE_TAG}, enabled=True), enabled=True)
    body, _ = exporter.from_notebook_node(nb, resources={"metadata": {"name": stem}})
    target = out_dir / f"{stem}.html"
    target.write_text(body, encoding="utf-8")
    return target


def print_pdf(html, pdf, chromium=None, timeout_s=120):
    """Print the HTML page to pdf with headless Chromium once MathJax is done; return pdf's path."""
    chromium = chromium or find_chromium()
    if chromium is None:
        raise FileNotFoundError("no Chromium to print the PDF (Debian: apt-get install chromium)")
    html, pdf = Path(html).resolve(), Path(pdf).resolve()
    with tempfile.TemporaryDirectory() as profile:  # its own profile: several prints may run at once
        subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync",
                        f"--user-data-dir={profile}", "--no-pdf-header-footer",
                        f"--virtual-time-budget={PDF_BUDGET_MS}", f"--print-to-pdf={pdf}", html.as_uri()],
                       check=True, capture_output=True, timeout=timeout_s)
    if not pdf.exists() or pdf.stat().st_size == 0:
        raise RuntimeError(f"Chromium wrote no PDF at {pdf}")
    return pdf


def build_report(out_dir, notebook=None, timeout_s=300, force=False, pdf=True):
    """Execute the report notebook and write it as HTML (and PDF) without input cells; return ReportFiles."""
    notebook = Path(notebook) if notebook else notebooks_dir() / "m3_report.ipynb"
    names = [f"{notebook.stem}.html"] + ([f"{notebook.stem}.pdf"] if pdf else [])
    out_dir = check_out_dir(out_dir, names, force)  # before the notebook runs: fail fast
    html = to_html(execute(notebook, timeout_s), out_dir, notebook.stem)
    printed = None
    if pdf and find_chromium():
        printed = print_pdf(html, out_dir / f"{notebook.stem}.pdf")
    return ReportFiles(html, printed)
