"""The Binder files: repo2docker reads binder/, and exactly those files build an environment that runs the course.

repo2docker renders its Dockerfile without Docker (`--no-build --debug`): it must take Python 3.11 from
runtime.txt, install binder/requirements.txt and run binder/postBuild. The same two files, applied to a
fresh venv as the Dockerfile applies them, must give an environment that runs notebook 01 and opens
the Lab on the course map. The runtime list is the closure of the library's dependencies and agrees
pin for pin with constraints.txt (both are written by `make lock` from one resolve).
"""
import hashlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
BINDER = ROOT / "binder"
PIN = re.compile(r"^([A-Za-z0-9_.\-]+)==(\S+)$")


def pins(path):
    """Return {canonical name: version} of a pin list (comments and blank lines skipped)."""
    out = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            match = PIN.match(line)
            assert match, f"{path.name}: not an exact pin: {line!r}"
            out[re.sub(r"[-_.]+", "-", match.group(1)).lower()] = match.group(2)
    return out


def lock_module():
    spec = importlib.util.spec_from_file_location("lock", ROOT / "scripts" / "lock.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_runtime_pin_equals_the_constraints_pin():
    runtime, full = pins(BINDER / "requirements.txt"), pins(ROOT / "constraints.txt")
    assert "jupyterlab" in runtime and "ipywidgets" in runtime and "numpy" in runtime
    assert "maneuverlib" not in runtime              # postBuild installs the library itself
    differ = {name: (version, full.get(name)) for name, version in runtime.items() if full.get(name) != version}
    assert not differ, f"binder/requirements.txt and constraints.txt disagree (run make lock): {differ}"


def test_the_runtime_list_is_the_librarys_dependencies_and_nothing_of_the_test_or_grading_stack():
    runtime = set(pins(BINDER / "requirements.txt"))
    assert runtime == lock_module().runtime_closure(), "pyproject's dependencies changed: run make lock"
    assert not runtime & {"pytest", "nbgrader", "playwright", "jupyter-book", "voila", "ruff", "sphinx", "jupyterhub"}
    assert len(runtime) < len(pins(ROOT / "constraints.txt")) * 0.7


def test_repo2docker_reads_runtime_requirements_and_postbuild(tmp_path):
    exe = Path(sys.executable).parent / "repo2docker"
    if not exe.exists():
        if os.environ.get("CI"):
            pytest.fail("repo2docker is missing on CI (the test extra installs jupyter-repo2docker)")
        pytest.skip("repo2docker is not installed: pip install -c constraints.txt -e '.[test]'")
    done = subprocess.run([str(exe), "--no-build", "--debug", str(ROOT)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    log, dockerfile = done.stderr, done.stdout + done.stderr
    assert "Building conda environment for python=3.11" in log      # from binder/runtime.txt
    assert 'pip install --no-cache-dir -r "binder/requirements.txt"' in dockerfile
    assert "./binder/postBuild" in dockerfile
    assert "apt-get install" not in dockerfile.split("EXPOSE")[1]    # the Lab needs no system package
    assert "pyproject" not in dockerfile and "setup" + ".py" not in dockerfile   # binder/ alone decides


def test_postbuild_installs_the_library_without_resolving_and_opens_the_course_map():
    script = (BINDER / "postBuild").read_text(encoding="utf-8")
    assert os.access(BINDER / "postBuild", os.X_OK)
    assert "pip install --no-deps" in script
    assert '"default_url": "/lab/tree/notebooks/00_course.ipynb"' in script
    assert (ROOT / "notebooks" / "00_course.ipynb").is_file()
    assert (BINDER / "runtime.txt").read_text(encoding="utf-8").strip() == "python-3.11"


@pytest.fixture(scope="module")
def binder_venv():
    """Return a venv with exactly binder/requirements.txt installed (kept in build/cache by its hash)."""
    requirements = BINDER / "requirements.txt"
    key = hashlib.sha256(requirements.read_bytes() + sys.version.encode()).hexdigest()[:12]
    venv = ROOT / "build" / "cache" / f"binder-venv-{key}"
    python = venv / "bin" / "python"
    if not (venv / ".complete").exists():
        shutil.rmtree(venv, ignore_errors=True)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
        env = dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_ROOT_USER_ACTION="ignore")
        done = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--no-compile", "-r", str(requirements)],
                              env=env, capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
        (venv / ".complete").touch()
    return venv


@pytest.mark.slow
def test_the_binder_files_alone_build_an_environment_that_runs_notebook_01(binder_venv, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MPLBACKEND", "VIRTUAL_ENV")}
    env.update(PATH=f"{binder_venv / 'bin'}{os.pathsep}{env['PATH']}", PIP_DISABLE_PIP_VERSION_CHECK="1",
               PIP_ROOT_USER_ACTION="ignore")
    # repo2docker copies the repository and runs postBuild from its root: so does this test.
    repo = tmp_path / "repo"
    local = {".venv", "build", ".git", "workspace", "course", "dist"}     # a clone has none of these
    shutil.copytree(ROOT, repo, ignore=lambda folder, names: [n for n in names if n == "__pycache__" or n.endswith(
        ".egg-info") or (Path(folder) == ROOT and n in local)])
    done = subprocess.run(["./binder/postBuild"], cwd=repo, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    config = binder_venv / "etc" / "jupyter" / "jupyter_server_config.d" / "maneuverlib-course.json"
    assert json.loads(config.read_text())["ServerApp"]["default_url"] == "/lab/tree/notebooks/00_course.ipynb"

    notebook = repo / "notebooks" / "01_free_fall.ipynb"
    done = subprocess.run([str(binder_venv / "bin" / "jupyter"), "nbconvert", "--to", "notebook", "--execute",
                           "--output", str(tmp_path / "ran.ipynb"), str(notebook)],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    ran = nbformat.read(tmp_path / "ran.ipynb", as_version=4)
    outputs = [o for c in ran.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    where = subprocess.run([str(binder_venv / "bin" / "python"), "-c",
                            "import maneuverlib; print(maneuverlib.__file__)"], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=60)
    assert where.stdout.startswith(str(binder_venv)), where.stdout + where.stderr   # the installed copy, not the repo
