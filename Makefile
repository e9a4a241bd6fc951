# Set-up on a fresh machine: a .venv with the pinned CPU torch wheel first (a plain `torch` requirement would pull
# a multi-GB CUDA build), then the project with its extras.
VENV ?= .venv
PY := $(VENV)/bin/python
TORCH_PIN ?= torch==2.13.0
STAMP := $(VENV)/.installed

.PHONY: install demo test test-slow lint format benchmark-throughput benchmark-learning report four-state clean

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet $(TORCH_PIN)
	$(PY) -m pip install --quiet -e ".[zoo,bench,tests]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(PY) examples/demo.py

test: $(STAMP)
	$(PY) -m pytest -q

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

benchmark-throughput: $(STAMP)
	$(PY) benchmarks/throughput.py

benchmark-learning: $(STAMP)
	$(PY) benchmarks/learning.py --jobs 2

report: $(STAMP)
	$(PY) benchmarks/report.py

four-state: $(STAMP)
	$(PY) -m sb3_ais.experiments.four_state

clean:
	rm -rf demo_output logs .pytest_cache
