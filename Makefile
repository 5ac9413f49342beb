# hri_bench — every target installs what it needs into ./.venv first.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
PORT    ?= 5000
# Figures (analysis/): each figure's sweep (sweeps/) at SCALE, the ones the store lacks, then the six
# figures into figures/ (PNG + PDF), each also logged to its sweep's MLflow parent run.
SCALE     ?= smoke
# Extra Hydra overrides for every sweep, e.g. OVERRIDES="hydra.launcher.n_jobs=8" or "learner=oracle".
OVERRIDES ?=

.PHONY: install demo figures test test-fast test-compiled test-cluster bench lint ui clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	# CPU build first (a plain `torch` requirement would pull a multi-GB CUDA build)
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e '.[dev]'
	touch $(STAMP)

# The demo: figure s0's two smoke sweeps (s0: ToM and the black-box learners at 0 and 50 samples, one seed;
# s0_ppo: PPO at two budgets) and the figure.
demo: install
	$(BIN)/python -m analysis --scale smoke --figures s0 -- $(OVERRIDES)
	@echo "Figure in $(CURDIR)/figures/s0.png; runs in $(CURDIR)/mlflow.db: 'make ui' to browse them."

figures: install
	$(BIN)/python -m analysis --scale $(SCALE) -- $(OVERRIDES)

test: install
	$(BIN)/python -m pytest -q -n 2 --dist loadfile --durations=25   # two workers, one test file each at a time; the 25 slowest listed

# The inner loop: everything but whole trials, sweeps and command lines (tests marked `e2e`).
test-fast: install
	$(BIN)/python -m pytest -q -n 2 --dist loadfile -m "not e2e and not slow and not cluster and not compiled"

# The compiled planner kernels against the eager ones (tests marked `compiled`): from a clean kernel cache each
# of ~11 kernels compiles once (~1-2 CPU-min each), which does not fit in `make test`'s 10 minutes. CI runs both.
test-compiled: install
	$(BIN)/python -m pytest -q -n 2 --dist loadfile -m compiled --durations=10

# Sweeps on a real Slurm cluster: a single-node one on this machine (root; Debian's slurm-wlm, munge, slurmdbd
# and MariaDB, installed if missing), then tests/test_cluster.py, then down again (KEEP_CLUSTER=1 keeps it up).
test-cluster: install
	scripts/slurm_cluster.sh up || { scripts/slurm_cluster.sh logs; scripts/slurm_cluster.sh status; \
	  scripts/slurm_cluster.sh down; exit 1; }
	$(BIN)/python -m pytest -q -m cluster tests/test_cluster.py; rc=$$?; \
	  if [ $$rc -ne 0 ]; then scripts/slurm_cluster.sh logs; scripts/slurm_cluster.sh status; fi; \
	  if [ -z "$(KEEP_CLUSTER)" ]; then scripts/slurm_cluster.sh down; fi; exit $$rc

bench: install
	$(BIN)/python benchmarks/bench_planner.py
	$(BIN)/python benchmarks/bench_inner.py --kernel-cache $(CURDIR)/.hri_cache/kernels
	$(BIN)/python benchmarks/bench_starts.py --kernel-cache $(CURDIR)/.hri_cache/kernels
	$(BIN)/python benchmarks/bench_trials.py
	$(BIN)/python benchmarks/bench_env.py
	$(BIN)/python benchmarks/bench_irl.py
	$(BIN)/python benchmarks/irl_recovery.py
	$(BIN)/python benchmarks/bench_blackbox.py --cache $(CURDIR)/.hri_cache --out benchmarks/results/blackbox.json
	$(BIN)/python -m pytest -q -m slow -s

lint: install
	$(BIN)/ruff check .

# MLflow 3.18's UI opens an experiment on its GenAI view (no runs there): the printed link opens the runs.
ui: install
	@$(BIN)/python -c "from hri_bench.tracking import runs_url; print('Runs:', runs_url('sqlite:///$(CURDIR)/mlflow.db', \
	  'hri_bench', 'http://127.0.0.1:$(PORT)'), '(the UI takes 20-50 s to start)')"
	$(BIN)/mlflow ui --backend-store-uri sqlite:///$(CURDIR)/mlflow.db --host 127.0.0.1 --port $(PORT)

clean:
	rm -rf outputs multirun .pytest_cache
