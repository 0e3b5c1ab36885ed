# The course's two everyday commands are `make lab` and `make test` (see README.md).
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root,)

.PHONY: lab test venv lock bench student report demo clean

venv: $(STAMP)

# The venv is rebuilt when the dependency list or the pinned versions change.
$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test]'
	@touch $@

lab: venv
	$(PY) -m ipykernel install --user --name maneuverlib --display-name "Python (maneuverlib course)" >/dev/null
	$(PY) -m jupyterlab --ServerApp.root_dir=notebooks $(ROOT_FLAG)

test: venv
	$(PY) -m pytest

bench: venv
	$(PY) benchmarks/bench.py

# The class dashboard: the four explorers served by Voila (optional extra `demo`) on 127.0.0.1.
DEMO_STAMP := $(VENV)/.demo-stamp
$(DEMO_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[demo]'
	@touch $@

demo: $(DEMO_STAMP)
	$(PY) -m maneuverlib.teach.demo demo/dashboard.ipynb --port 8866

student: venv
	$(PY) -m maneuverlib student --out build/student --force

report: venv
	$(PY) -m maneuverlib report --out build/report

# Re-resolve the newest versions and write them to constraints.txt (then run `make test`).
lock:
	rm -rf build/lock-venv
	$(PYTHON) -m venv build/lock-venv
	build/lock-venv/bin/pip install --quiet --upgrade pip
	build/lock-venv/bin/pip install --quiet -e '.[test]'
	{ echo "# Exact versions CI and \`make lab\` install (pip install -c constraints.txt)."; \
	  echo "# Refresh with \`make lock\` (see README, 'Keeping the course reproducible')."; \
	  build/lock-venv/bin/pip freeze --exclude-editable | grep -v '^maneuverlib'; } > constraints.txt
	rm -rf build/lock-venv

clean:
	rm -rf $(VENV) build artifacts
