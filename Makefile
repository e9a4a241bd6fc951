# Set-up on a fresh machine: a .venv with the pinned CPU torch wheel first (a plain `torch` requirement would pull
# a multi-GB CUDA build), then the project with its extras.
VENV ?= .venv
PY := $(VENV)/bin/python
TORCH_PIN ?= torch==2.13.0
STAMP := $(VENV)/.installed

.PHONY: install demo test test-slow lint format benchmark-throughput benchmark-learning benchmark-factors benchmark-mujoco benchmark-walker2d-seeds benchmark-memory benchmark-memory-selection benchmark-memory-probes benchmark-memory-rerun benchmark-memory-default benchmark-memory-test benchmark-memory-time benchmark-mujoco-fresh benchmark-mujoco-recurrent benchmark-mujoco-1m benchmark-memory-equal benchmark-ais-weight benchmark-mujoco-entries-fresh benchmark-pomdp report four-state clean

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet $(TORCH_PIN)
	$(PY) -m pip install --quiet -e ".[zoo,bench,tests,memory]"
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

# Every benchmark-* target below runs studies declared in benchmarks/studies/<name>.yml (rows, tasks, seeds,
# budgets, evaluation, results folder and, for a selection or probe, its rule and outcome; docs/benchmarks.md).
# Resumable: one file per job, finished jobs are skipped; --shard K/N splits a study over machines, whose folders
# merge by copying. STUDY_ARGS passes more arguments to every run (e.g. STUDY_ARGS="--jobs 4" or "--shard 1/2").
STUDY_ARGS ?=

# The learning study: the NoVel memory tasks and MuJoCo at 100k steps with its one-change variants, MuJoCo at 300k.
benchmark-learning: $(STAMP)
	$(PY) benchmarks/learning.py --study learning_100k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study learning_300k $(STUDY_ARGS)

# The factor study (the shipped MuJoCo defaults at 300k, whose jobs are AISPPO's HalfCheetah and Hopper rows) and
# the IPM and training-path ablation at 100k on Hopper-v5.
benchmark-factors: $(STAMP)
	$(PY) benchmarks/learning.py --study factors_300k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study ablations_100k $(STUDY_ARGS)

# The six-task MuJoCo study at 300k (seeds 0-2), the factor-study and probe jobs that are its AISPPO rows, and the
# probes on Swimmer-v5, Walker2d-v5 and Humanoid-v5 (each with its rule and outcome in mujoco_probes_300k.yml).
benchmark-mujoco: $(STAMP)
	$(PY) benchmarks/learning.py --study mujoco_300k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study factors_300k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study mujoco_probes_300k $(STUDY_ARGS)

# Walker2d-v5, AISPPO against GRU-PPO on seeds 3 and 4 (with the six-task study's 0-2: five seeds; the reading's rule
# is in walker2d_seeds_300k.yml, written before these jobs ran).
benchmark-walker2d-seeds: $(STAMP)
	$(PY) benchmarks/learning.py --study walker2d_seeds_300k $(STUDY_ARGS)

# The memory study: POPGym at 500k and the NoVel tasks at 100k, every row on the shared POPGym entry, and the
# returns of policies that learn nothing. A frame-stack row (ppo_frame_stack_<k>) is one line in memory_500k.yml.
benchmark-memory: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_500k $(STUDY_ARGS)
	$(PY) benchmarks/reference_policies.py --episodes 1000

# What chose the shared POPGym entry (200k; its ais_ppo jobs ran at commit e351f44, `git checkout e351f44` reruns it
# as it ran) and the pilot before it (its jobs ran at commit e77f576).
benchmark-memory-selection: $(STAMP)
	$(PY) benchmarks/learning.py --study pilot_memory_100k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study popgym_selection_200k $(STUDY_ARGS)

# Probes of memory-study results, one change to an entry at a time (descriptions; one row with a rule).
benchmark-memory-probes: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_probes_500k $(STUDY_ARGS)

# The six RepeatPreviousEasy seed-0 jobs of the memory study run again on one later day (docs/findings.md, "Wall
# times depend on the day").
benchmark-memory-rerun: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_rerun_500k $(STUDY_ARGS)

# AISPPO's memory default: one factor at a time from the shipped POPGym entry (a selection: seeds 0-1).
# Rounds 2-5 (their declarations say why): the policy loss's gradient alone; memory entry on NoVel; reward scale; both.
benchmark-memory-default: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_selection $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study memory_selection_2 $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study memory_selection_3 $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study memory_selection_4 $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study memory_selection_5 $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study memory_selection_6 $(STUDY_ARGS)
# The memory test table: every row on tasks and seeds that chose nothing.
benchmark-memory-test: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_test $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study concentration_probe_500k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study repeat_previous_probe_500k $(STUDY_ARGS)
# Time to result: two test tasks, every row, seed 10 again, all on one day (run it in one sitting, both cores).
benchmark-memory-time: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_time_500k $(STUDY_ARGS)
# The six MuJoCo tasks on fresh seeds 3-5 (the shipped entries were chosen on seeds 0-2), and the default entry there.
benchmark-mujoco-fresh: $(STAMP)
	$(PY) benchmarks/learning.py --study mujoco_fresh $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study mujoco_default_fresh $(STUDY_ARGS)
# RecurrentPPO with AISPPO's shipped MuJoCo settings, seeds 0-2 and 3-5 (the six-task table's rows ran the paper's).
benchmark-mujoco-recurrent: $(STAMP)
	$(PY) benchmarks/learning.py --study mujoco_recurrent_300k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study mujoco_recurrent_fresh $(STUDY_ARGS)
# Hopper-v5 and HalfCheetah-v5 at rl-zoo's 1M steps, fresh seeds 3-5 (at 300k Hopper's tuned rows all stand still).
benchmark-mujoco-1m: $(STAMP)
	$(PY) benchmarks/learning.py --study mujoco_1m $(STUDY_ARGS)

# The memory test table on five fresh seeds, every row on one settings block, POPGym's MMER, one code per row.
# Its RecurrentPPO jobs are the longest (~1 h each here): run them first on one core (STUDY_ARGS="--algos ppo_lstm_equal").
benchmark-memory-equal: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_equal_500k $(STUDY_ARGS)
# The AIS-weight curve: the coupled mode at weights 0 (GRU-PPO) to 3 and the detached mode, on the selection tasks.
benchmark-ais-weight: $(STAMP)
	$(PY) benchmarks/learning.py --study ais_weight $(STUDY_ARGS)
# The Ant-v5 and Humanoid-v5 entries that the AIS-weight study chose, against GRU-PPO on fresh seeds 3-5.
benchmark-mujoco-entries-fresh: $(STAMP)
	$(PY) benchmarks/learning.py --study mujoco_entries_fresh $(STUDY_ARGS)
# Partially observed MuJoCo (-P: positions only, -V: velocities only): the selection, then the test table, whose
# RecurrentPPO jobs are the longest (run them first: STUDY_ARGS="--algos ppo_lstm_ais_settings").
benchmark-pomdp: $(STAMP)
	$(PY) benchmarks/learning.py --study pomdp_selection_300k $(STUDY_ARGS)
	$(PY) benchmarks/learning.py --study pomdp_test_300k $(STUDY_ARGS)

report: $(STAMP)
	$(PY) benchmarks/report.py --readme README.md

four-state: $(STAMP)
	$(PY) -m sb3_ais.experiments.four_state --output benchmarks/results/four_state.json

clean:
	rm -rf demo_output logs .pytest_cache
