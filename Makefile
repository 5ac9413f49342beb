# hri_bench — every target installs what it needs into ./.venv first.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
PORT    ?= 5000
# The demo: a small oracle-vs-baseline sweep (2 trials, 8 test episodes each) in parallel; ~6-7 min on 2 cores.
# (Neither learner uses data and the test episodes are fixed, so a second seed would repeat the numbers.)
DEMO    ?= learner=oracle,constant_velocity n_test_episodes=8

.PHONY: install demo test bench lint ui clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	# CPU build first (a plain `torch` requirement would pull a multi-GB CUDA build)
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e '.[dev]'
	touch $(STAMP)

demo: install
	$(BIN)/python -m hri_bench -m $(DEMO)
	@echo "Runs are in $(CURDIR)/mlflow.db: 'make ui' to browse them."

test: install
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/python benchmarks/bench_planner.py
	$(BIN)/python -m pytest -q -m slow -s

lint: install
	$(BIN)/ruff check .

ui: install
	$(BIN)/mlflow ui --backend-store-uri sqlite:///$(CURDIR)/mlflow.db --host 127.0.0.1 --port $(PORT)

clean:
	rm -rf outputs multirun .pytest_cache
