"""The dashboard's kernel manager: Voila's culler, with a pre-heated kernel's idle time counted from
the moment a page took it out of the pool.

Voila keeps a pool of kernels that have already run the dashboard. When a page asks for one, the
kernel leaves the pool, and the page connects to it a few seconds later (longer on a loaded machine).
Its last activity was the end of its pre-heat run, possibly minutes ago, so a stock culler that
happens to look in those seconds sees an idle kernel with no connection and shuts it down: the page
then never shows its explorers. Imported only by the Voila process that `make demo` starts.
"""
from jupyter_server._tz import utcnow
from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager


class PageKernelManager(AsyncMappingKernelManager):
    """AsyncMappingKernelManager whose culler restarts a kernel's idle clock the first time it sees it.

    Voila's pool manager (built on this class) answers the culler itself for kernels still in the
    pool and passes only the others on: the first time a kernel reaches this method is, within one
    cull interval, the moment a page took it. From then on the stock rule applies."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._seen = set()

    async def cull_kernel_if_idle(self, kernel_id):
        """Touch a kernel seen for the first time outside the pool; otherwise cull it if idle."""
        kernel = self._kernels.get(kernel_id)
        if kernel is not None and kernel_id not in self._seen:
            self._seen.add(kernel_id)
            kernel.last_activity = max(kernel.last_activity, utcnow())
            return
        await super().cull_kernel_if_idle(kernel_id)
