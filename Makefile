# vitruvian — the two commands a newcomer needs:  make demo   and   make test
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench install clean lock

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip >/dev/null

# Install the pinned set (requirements.lock), then the package itself in editable mode.
$(STAMP): $(VENV)/bin/python pyproject.toml requirements.lock
	$(PY) -m pip install -r requirements.lock
	$(PY) -m pip install --no-deps -e .
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(PY) -m vitruvian.demo

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	@for script in benchmarks/bench_*.py; do echo "== $$script"; $(PY) $$script || exit 1; done

# Regenerate the pinned set from pyproject.toml (maintainers only).
lock:
	$(PYTHON) -m venv /tmp/vitruvian-lock && /tmp/vitruvian-lock/bin/pip install -q ".[cli,plot,dev]" && \
	/tmp/vitruvian-lock/bin/pip freeze --exclude vitruvian > requirements.lock

clean:
	rm -rf $(VENV) out .pytest_cache
