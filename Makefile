# The course's two everyday commands are `make lab` and `make test` (see README.md).
PYTHON ?= python3
VENV   ?= .venv
PORT   ?= 8888
PY     := $(VENV)/bin/python
# Quiet installs: pip's log goes to a file and is shown only if the install fails. No byte-compiling
# of every installed file up front (Python compiles what it imports, once): a shorter first start.
# ... which holds only where Python may write its bytecode cache: a machine that sets
# PYTHONDONTWRITEBYTECODE (some CI images and containers do) would compile scipy, pandas and matplotlib
# from source in every process - each test worker, each notebook's kernel - at ~8 s of CPU a time.
unexport PYTHONDONTWRITEBYTECODE
PIP    := PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore $(PY) -m pip install --no-compile -c constraints.txt
LOG    := $(VENV)/install.log
RUNTIME_STAMP := $(VENV)/.runtime-stamp
TEST_STAMP    := $(VENV)/.test-stamp
# The test command of the README and of CI: files spread over 2 workers, each file on one worker
# (nbval runs a notebook's cells in one kernel), in the suite's own order (tests/suite_plugin.py: the
# longest files first), and the slowest tests listed at the end.
PYTEST_ARGS ?= -n 2 --dist loadfile --no-loadscope-reorder --durations=15

.PHONY: lab test check venv runtime lock bench student report site demo hub wheel clean

$(PY):
	$(PYTHON) -m venv $(VENV)

# `make lab` needs only the runtime: the library and its `lab` extra (JupyterLab, ipykernel, ipywidgets).
runtime: $(RUNTIME_STAMP)
$(RUNTIME_STAMP): pyproject.toml constraints.txt | $(PY)
	@echo "Installing the course into $(VENV) (runtime and Lab only; pip log: $(LOG))"
	@$(PIP) -e '.[lab]' >$(LOG) 2>&1 || { cat $(LOG); exit 1; }
	@touch $@

# `make test` (and `make venv`) add the course tooling, the test tools, the site builder and Voila.
# (The runtime is part of it, so its stamp is renewed too.)
venv: $(TEST_STAMP)
$(TEST_STAMP): pyproject.toml constraints.txt | $(PY)
	@echo "Installing the course with its test, site and demo extras into $(VENV) (pip log: $(LOG))"
	@$(PIP) -e '.[test,site,demo]' >$(LOG) 2>&1 || { cat $(LOG); exit 1; }
	@touch $(RUNTIME_STAMP) $@

# Serve workspace/ (your copy of the notebooks, made on the first run) on localhost:$(PORT).
lab: runtime
	@$(PY) -m maneuverlib.course.lab --port $(PORT)

# The fuzz suite runs in a process of its own: two of its properties fail when it shares a worker
# with the other test files (they pass alone) - a leak of state between tests not yet found.
# The browser latency figures (marked bench) are a measurement: `make bench BENCH_ARGS=--browser` takes them.
test: venv
	$(PY) -m pytest $(PYTEST_ARGS) -m "not bench" --ignore=tests/test_fuzz.py
	$(PY) -m pytest -q tests/test_fuzz.py

# The quick tier (CONTRIBUTING, "Running tests"): the library's unit tests, lint, types and the short
# lesson 01 - everything not marked slow or browser - on 2 workers (lesson 01's kernel beside the rest),
# in about 30 s.
check: venv
	$(PY) -m pytest -m "not slow and not browser" -q -n 2 --durations=5

# Trials (with the ratio to the naive reference), explorers, spirals; BENCH_ARGS=--grading --site --profile --browser
# add nbgrader's autograde per student, the whole `make site`, a profile of the circle and the explorers' latency
# in Chromium under load (tests/test_browser_latency.py, about 2.5 min).
BENCH_ARGS ?=
bench: venv
	$(PY) benchmarks/bench.py $(BENCH_ARGS)

# The class dashboard: the five explorers served by Voila (optional extra `demo`) on 127.0.0.1, warm.
demo: venv
	$(PY) -m maneuverlib.course.demo demo/dashboard.ipynb --port 8866

student: venv
	$(PY) -m maneuverlib student --out build/student --force

# A JupyterHub for a class on 127.0.0.1:8000 (docs/instructor.md): students, an instructor, nbgrader's
# exchange; the proxy is installed from npm (hub/package.json) on first use. Ctrl-C stops it.
HUB_STUDENTS ?= student1,student2,student3
hub: venv
	$(PY) -m maneuverlib.course.hub --students $(HUB_STUDENTS)

# The library's wheel, in dist/ (ignored by git).
wheel: venv
	$(PY) -m pip wheel --no-deps --no-build-isolation --quiet --wheel-dir dist .
	@ls dist/maneuverlib-*.whl

report: venv
	$(PY) -m maneuverlib report --out build/report --force

# The course as a static website, executed, readable offline: build/site/_build/html/index.html.
site: venv
	$(PY) -m maneuverlib.course.site --out build/site

# Re-resolve the newest versions once and write both pin lists from that one venv: constraints.txt
# (everything) and binder/requirements.txt (the library's run-time closure, for Binder and a hub image).
# Then run `make test`.
lock:
	rm -rf build/lock-venv
	$(PYTHON) -m venv build/lock-venv
	build/lock-venv/bin/pip install --quiet --upgrade pip
	build/lock-venv/bin/pip install --quiet -e '.[test,site,demo]'
	build/lock-venv/bin/python scripts/lock.py
	rm -rf build/lock-venv

# Removes what `make lab`/`make test` installed (the venv holds the kernel and the Lab settings) and
# the builds; a course kernel that older versions registered in ~/.local for this venv goes too.
# Your workspace/ stays: it is your work.
OLD_KERNEL := $(HOME)/.local/share/jupyter/kernels/maneuverlib
clean:
	rm -rf $(VENV) build dist artifacts maneuverlib.egg-info .ruff_cache
	@if grep -qs "$(CURDIR)/$(VENV)/" "$(OLD_KERNEL)/kernel.json"; then rm -rf "$(OLD_KERNEL)"; echo "removed $(OLD_KERNEL)"; fi
