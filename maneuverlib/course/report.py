"""Assignment M3: run the report notebook and export it to standalone HTML without code cells."""
from pathlib import Path

import nbformat

from .paths import notebooks_dir


def build_report(out_dir, notebook=None, timeout_s=300):
    """Execute the report notebook and write it as HTML without input cells; return the HTML path."""
    from nbclient import NotebookClient
    from nbconvert import HTMLExporter

    notebook = Path(notebook) if notebook else notebooks_dir() / "m3_report.ipynb"
    nb = nbformat.read(notebook, as_version=4)
    NotebookClient(nb, timeout=timeout_s, kernel_name="python3",
                   resources={"metadata": {"path": str(notebook.parent)}}).execute()
    exporter = HTMLExporter(exclude_input=True, exclude_input_prompt=True, exclude_output_prompt=True)
    body, _ = exporter.from_notebook_node(nb)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / (notebook.stem + ".html")
    target.write_text(body, encoding="utf-8")
    return target
