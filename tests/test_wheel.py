"""The package installs anywhere: a wheel carries the data, and runs away from the checkout.

The wheel is built from the checkout, installed into a scratch folder (pip --target, no
dependencies: they are this venv's) and used from another folder with PYTHONPATH pointing at it, so
nothing can come from the source tree.
"""
import json
import os
import re
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import pytest

from maneuverlib import circle_test

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def pip(*args, cwd):
    env = dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_ROOT_USER_ACTION="ignore")
    run = subprocess.run([sys.executable, "-m", "pip", *args], cwd=cwd, env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """Return (wheel, install folder, an empty working folder) of the course's wheel installed by pip."""
    scratch = tmp_path_factory.mktemp("wheel")
    pip("wheel", "--no-deps", "--no-build-isolation", "--quiet", "--wheel-dir", str(scratch / "dist"), str(ROOT),
        cwd=scratch)
    wheel = next((scratch / "dist").glob("maneuverlib-*.whl"))
    pip("install", "--no-deps", "--quiet", "--target", str(scratch / "site"), str(wheel), cwd=scratch)
    (scratch / "elsewhere").mkdir()
    return wheel, scratch / "site", scratch / "elsewhere"


def run_installed(installed, *args):
    _, site, elsewhere = installed
    env = dict(os.environ, PYTHONPATH=str(site))
    env.pop("MPLBACKEND", None)
    return subprocess.run([sys.executable, *args], cwd=elsewhere, env=env, capture_output=True, text=True,
                          timeout=300)


def test_the_wheel_holds_every_module_and_every_data_file(installed):
    wheel, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    for path in (ROOT / "maneuverlib").rglob("*.py"):
        assert path.relative_to(ROOT).as_posix() in names
    for path in (ROOT / "data").rglob("*"):
        if path.is_file() and path.suffix in (".toml", ".csv"):
            assert f"maneuverlib/data/{path.relative_to(ROOT / 'data').as_posix()}" in names


def test_installed_package_runs_the_circle_from_another_folder(installed):
    out = run_installed(installed, "-m", "maneuverlib", "circle", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["advance_m"] == pytest.approx(circle_test().metrics["advance_m"], rel=1e-9)


def test_a_notebook_runs_against_the_installed_package(installed):
    _, site, elsewhere = installed
    notebook = elsewhere / "01_free_fall.ipynb"   # reads data/balls.toml through data_dir()
    nb = nbformat.read(ROOT / "notebooks" / notebook.name, as_version=4)
    nb.cells.insert(0, nbformat.v4.new_code_cell(  # the kernel too must use the installed copy
        "import os, maneuverlib\n"
        "assert maneuverlib.__file__.startswith(os.environ['PYTHONPATH']), maneuverlib.__file__"))
    nbformat.write(nb, notebook)
    script = ("import maneuverlib, sys; assert maneuverlib.__file__.startswith(sys.argv[2]), maneuverlib.__file__\n"
              "from maneuverlib.datafiles import data_path; print(data_path('vlcc.toml'))\n"
              "from nbclient import NotebookClient; import nbformat\n"
              "nb = nbformat.read(sys.argv[1], as_version=4)\n"
              "NotebookClient(nb, timeout=120, kernel_name='python3', shutdown_kernel='immediate').execute(cwd='.')\n"
              "print('ran', len(nb.cells))")
    out = run_installed(installed, "-c", script, str(notebook), str(site))
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    data_file, ran = out.stdout.splitlines()[-2:]
    assert Path(data_file).is_relative_to(site) and Path(data_file).is_file()   # the wheel's own copy
    assert ran.startswith("ran")


def test_course_tooling_outside_a_checkout_fails_with_one_clear_line(installed):
    out = run_installed(installed, "-m", "maneuverlib", "student", "--out", "student")
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1 and "source checkout" in out.stderr


def test_the_installed_wheel_knows_its_version(installed):
    from maneuverlib._version import __version__
    wheel, site, _ = installed
    assert wheel.name == f"maneuverlib-{__version__}-py3-none-any.whl"
    out = run_installed(installed, "-c", "import maneuverlib; print(maneuverlib.__version__, maneuverlib.__file__)")
    version, where = out.stdout.split()
    assert version == __version__ and Path(where).is_relative_to(site)


def test_help_points_to_no_file_a_wheel_lacks(installed):
    script = ("import maneuverlib; print(maneuverlib.__doc__)\n"   # what help(maneuverlib) opens with
              "from maneuverlib.cli import build_parser\n"
              "parser = build_parser(); print(parser.format_help())\n"
              "for action in parser._subparsers._group_actions:\n"
              "    for sub in action.choices.values(): print(sub.format_help())")
    out = run_installed(installed, "-c", script)
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "data/vlcc.toml" not in text and "data/trials" not in text        # the wheel's data have no data/ folder
    for mention in re.finditer(r"docs/model\.md", text):                   # only as the repository's file
        assert "repository" in text[max(0, mention.start() - 200): mention.end() + 200]


def test_the_readmes_command_line_examples_run_from_the_wheel(installed):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split("## The library and the command line", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    commands = [shlex.split(line.split("#")[0]) for line in block.splitlines() if line.strip()]
    assert len(commands) >= 5 and any("evaluate" in c for c in commands)
    for command in commands:
        assert command[:3] == [".venv/bin/python", "-m", "maneuverlib"], command
        out = run_installed(installed, *command[1:])
        assert out.returncode == 0, (command, out.stderr[-1000:])


def test_make_wheel_writes_to_dist_which_git_ignores():
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    wheel_rule = makefile.split("\nwheel:", 1)[1].split("\n\n", 1)[0]
    assert "--wheel-dir dist" in wheel_rule
    assert "dist/" in (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()
