"""The dashboard's culler: a kernel a page has just taken from the pre-heated pool is not shut down
under the page that is still connecting, and a kernel left without a page still is."""
import asyncio
import concurrent.futures
from datetime import timedelta
from types import SimpleNamespace

import pytest

pytest.importorskip("jupyter_server", reason="the demo extra is not installed (pip install -e '.[demo]')")
from jupyter_server._tz import utcnow  # noqa: E402

from maneuverlib.course.voila_kernels import PageKernelManager  # noqa: E402


def _cull(manager, kernel_id):
    """Run the culler's check once, on an event loop of its own in a thread (this worker's thread may
    already have one running, left by an earlier test)."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        pool.submit(asyncio.run, manager.cull_kernel_if_idle(kernel_id)).result()


def _manager_with_kernel(idle_s):
    manager = PageKernelManager(cull_idle_timeout=20)
    shut = []

    async def shutdown_kernel(kernel_id, *args, **kwargs):
        shut.append(kernel_id)
    manager.shutdown_kernel = shutdown_kernel
    kernel = SimpleNamespace(last_activity=utcnow() - timedelta(seconds=idle_s), execution_state="idle",
                             kernel_name="python3", kernel_spec=SimpleNamespace(metadata={}))
    manager._kernels["k"] = kernel
    return manager, kernel, shut


def test_a_kernel_just_taken_from_the_pool_is_not_culled_before_its_page_connects():
    manager, kernel, shut = _manager_with_kernel(idle_s=300)   # pre-heated five minutes ago
    _cull(manager, "k")
    assert shut == []
    assert utcnow() - kernel.last_activity < timedelta(seconds=5)


def test_a_kernel_left_without_a_page_is_culled_once_idle():
    manager, kernel, shut = _manager_with_kernel(idle_s=300)
    _cull(manager, "k")               # first sight: the clock restarts
    kernel.last_activity = utcnow() - timedelta(seconds=25)     # then no page, no message for 25 s
    _cull(manager, "k")
    assert shut == ["k"]


def test_the_dashboard_server_uses_this_kernel_manager(tmp_path):
    from maneuverlib.course import demo
    argv, _ = demo.voila_command("demo/dashboard.ipynb", 8866, tmp_path)
    assert ("--VoilaConfiguration.multi_kernel_manager_class="
            "maneuverlib.course.voila_kernels.PageKernelManager") in argv
