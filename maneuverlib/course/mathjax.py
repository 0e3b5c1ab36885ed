"""A local copy of MathJax 3 for the course's HTML (report, website): equations render with no network.

MathJax is fetched once with ``npm pack`` (the npm registry is a package registry, like PyPI) into
``build/cache/`` of the checkout and unpacked next to the HTML that uses it.
"""
import os
import shutil
import subprocess
import tarfile
import tempfile
from pathlib import Path

from .paths import repository_root

MATHJAX_VERSION = "3.2.2"
ENTRY = "tex-mml-chtml.js"
# The combined TeX/MathML-to-HTML component and what it loads at run time (fonts, menu, a11y);
# the SVG output and the speech rule engine are not needed (4 MB instead of 20 MB).
KEEP = (ENTRY, "input/", "output/chtml.js", "output/chtml/", "a11y/", "ui/", "adaptors/")


def cache_dir():
    """Return the folder that keeps the downloaded MathJax package (build/cache of the checkout)."""
    return repository_root() / "build" / "cache"


def mathjax_tarball(cache=None):
    """Return the path of the MathJax npm package, fetching it with `npm pack` the first time."""
    cache = Path(cache) if cache else cache_dir()
    target = cache / f"mathjax-{MATHJAX_VERSION}.tgz"
    if target.exists():
        return target
    npm = shutil.which("npm")
    if npm is None:
        raise FileNotFoundError("npm is needed once to fetch MathJax for offline math "
                                "(Debian: apt-get install npm; or put mathjax-3.2.2.tgz into build/cache/)")
    cache.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=cache) as scratch:
        # Two builds at once (parallel tests) each fetch into their own folder; the rename is atomic.
        subprocess.run([npm, "pack", f"mathjax@{MATHJAX_VERSION}", "--silent"], cwd=scratch, check=True,
                       capture_output=True, timeout=300)
        os.replace(Path(scratch) / f"mathjax-{MATHJAX_VERSION}.tgz", target)
    return target


def install_mathjax(dest, cache=None):
    """Unpack the browser build of MathJax 3 into dest; return the path of its entry script."""
    dest = Path(dest)
    entry = dest / ENTRY
    if entry.exists():
        return entry
    prefix = "package/es5/"
    with tarfile.open(mathjax_tarball(cache)) as archive:
        members = []
        for member in archive.getmembers():
            name = member.name[len(prefix):] if member.name.startswith(prefix) else None
            if member.name == "package/LICENSE":
                name = "LICENSE"
            if name and member.isfile() and (name == "LICENSE" or name.startswith(KEEP)):
                member.name = name
                members.append(member)
        archive.extractall(dest, members=members, filter="data")
    return entry
