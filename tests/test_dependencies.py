"""The physics installs with numpy, scipy, pandas and matplotlib; Jupyter is an extra."""
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
JUPYTER = ("IPython", "ipykernel", "ipywidgets", "jupyter", "jupyterlab", "jupyter_client", "jupyter_core",
           "nbformat", "nbclient", "nbconvert", "voila", "traitlets", "tornado", "zmq")

# Run in a fresh interpreter where every Jupyter package fails to import, as on a machine without them.
BLOCKED_RUN = f"""
import importlib, importlib.abc, pkgutil, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {JUPYTER!r}:
            raise ImportError("blocked: " + name)
sys.meta_path.insert(0, Block())
import matplotlib
matplotlib.use("Agg")
import maneuverlib
from maneuverlib import circle_test, cli, plots, records
for info in pkgutil.walk_packages(maneuverlib.__path__, "maneuverlib."):
    if not info.name.startswith(("maneuverlib.teach", "maneuverlib.course", "maneuverlib.__main__")):
        importlib.import_module(info.name)
result = circle_test(rudder_deg=35, duration_s=900)
assert plots.track(result.series).lines
assert cli.main(["drop"]) == 0
loaded = sorted(m for m in sys.modules if m.split(".")[0] in {JUPYTER!r})
assert not loaded, loaded
print("ok", round(result.metrics["tactical_diameter_m"]))
"""


def test_the_physics_depends_on_four_packages_only():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = sorted(d.split(">")[0].split("=")[0].split("<")[0].strip() for d in project["dependencies"])
    assert names == ["matplotlib", "numpy", "pandas", "scipy"]
    lab = project["optional-dependencies"]["lab"]
    assert {d.split(">")[0] for d in lab} == {"jupyterlab", "ipykernel", "ipywidgets"}


def test_the_physics_imports_and_runs_without_jupyter():
    run = subprocess.run([sys.executable, "-c", BLOCKED_RUN], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.splitlines()[-1].startswith("ok ")


def test_make_lab_installs_the_lab_extra():
    makefile = (ROOT / "Makefile").read_text()
    assert "-e '.[lab]'" in makefile
