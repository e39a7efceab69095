# vitruvian — the two commands a newcomer needs:  make demo   and   make test
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
TASK ?= examples/tasks/seated_dashboard_reach.yaml

.PHONY: demo test bench serve install system-deps clean lock

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# The pinned set (requirements.lock), the package in editable mode, then the system tools the
# tests use: Debian's chromium (browser tests of the viewer) and the Khronos glTF validator.
$(STAMP): $(VENV)/bin/python pyproject.toml requirements.lock tools/gltf-validator/package-lock.json
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps -e .
	@$(MAKE) --no-print-directory system-deps
	touch $(STAMP)

system-deps:
	@if ! command -v chromium >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "installing Debian's chromium for the browser tests"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	  else echo "note: 'sudo apt-get install chromium' enables the viewer's browser tests"; fi; \
	fi
	@if command -v npm >/dev/null 2>&1; then \
	  (cd tools/gltf-validator && npm ci --no-audit --no-fund --silent); \
	else echo "note: npm not found; the glTF validator test will be skipped"; fi

install: $(STAMP)

demo: $(STAMP)
	$(PY) -m vitruvian.demo
	@if [ -d tools/gltf-validator/node_modules ]; then \
	  node tools/gltf-validator/validate.js out/cockpit.glb > out/cockpit.glb.validation.json \
	  && echo "Khronos glTF validator: out/cockpit.glb has no errors (out/cockpit.glb.validation.json)"; \
	fi

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	@for script in benchmarks/bench_*.py; do echo "== $$script"; $(PY) $$script || exit 1; done

# The interactive viewer on the cockpit task: open http://127.0.0.1:8080
serve: $(STAMP)
	$(PY) -m vitruvian.cli serve $(TASK)

# Regenerate the pinned set from pyproject.toml (maintainers only).
lock:
	rm -rf /tmp/vitruvian-lock && $(PYTHON) -m venv /tmp/vitruvian-lock && \
	/tmp/vitruvian-lock/bin/pip install --quiet ".[all]" && \
	/tmp/vitruvian-lock/bin/pip freeze --exclude vitruvian > requirements.lock

clean:
	rm -rf $(VENV) out .pytest_cache tools/gltf-validator/node_modules
