"""Running a course notebook top to bottom in a fresh kernel of this environment."""
import asyncio
from pathlib import Path

import nbformat


def execute(notebook, timeout_s=300, prelude=None):
    """Return the notebook at path, executed in a fresh python3 kernel with the notebook's folder as cwd.

    prelude: source run in the kernel before the first cell (not part of the returned notebook).
    """
    from nbclient import NotebookClient
    from traitlets.config import Config
    notebook = Path(notebook)
    nb = nbformat.read(notebook, as_version=4)
    if prelude:
        nb.cells.insert(0, nbformat.v4.new_code_cell(prelude))
    # Curve-encrypted channels where the kernel offers them: no plain-TCP warning from the kernel.
    config = Config({"KernelManager": {"transport_encryption": "auto"}})
    # startup_timeout: a kernel can take over a minute to start on a machine loaded far beyond its cores.
    # shutdown: the run is over and its outputs are in nb, so the kernel is stopped at once; a graceful
    # shutdown waits about 0.5 s for each kernel to exit (a fifth of a short notebook's run).
    client = NotebookClient(nb, config=config, timeout=timeout_s, startup_timeout=180, kernel_name="python3",
                            shutdown_kernel="immediate", resources={"metadata": {"path": str(notebook.parent)}})
    # An event loop of our own, closed at the end (also when run in a worker thread).
    asyncio.run(client.async_execute())
    if prelude:
        del nb.cells[0]
    return nb
