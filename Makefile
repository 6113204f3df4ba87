# The README's two set-up commands:  `make demo`  and  `make test`.
# Both create .venv (if missing), install what they need into it, and run.
PY ?= python3
VENV ?= .venv
PIP := $(VENV)/bin/pip install --progress-bar off -c constraints.txt

.PHONY: demo test lint bench paper clean

$(VENV)/bin/python:
	$(PY) -m venv $(VENV)

demo: $(VENV)/bin/python
	$(PIP) -q -e '.[plot]'
	$(VENV)/bin/dualrotor-gym demo --out out

test: $(VENV)/bin/python
	$(PIP) -q -e '.[dev,plot,rl,ray]'
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy
	$(VENV)/bin/python -m pytest

bench: $(VENV)/bin/python
	$(PIP) -q -e '.[dev,plot]'
	$(VENV)/bin/python experiments/bench_modal.py
	$(VENV)/bin/python experiments/bench_integrator.py

paper: $(VENV)/bin/python
	$(PIP) -q -e '.[plot]'
	$(VENV)/bin/python experiments/paper/run_all.py

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
