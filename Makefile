# Set-up on a fresh machine: a .venv with the pinned CPU torch wheel first (a plain `torch` requirement would pull
# a multi-GB CUDA build), then the project with its extras.
VENV ?= .venv
PY := $(VENV)/bin/python
TORCH_PIN ?= torch==2.13.0
STAMP := $(VENV)/.installed

.PHONY: install demo test test-slow lint format benchmark-throughput benchmark-learning benchmark-factors benchmark-mujoco benchmark-walker2d-seeds benchmark-memory benchmark-memory-selection benchmark-memory-probes benchmark-memory-rerun benchmark-memory-default benchmark-memory-test benchmark-mujoco-fresh report four-state clean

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

# The committed study: memory tasks and MuJoCo at 100k steps, MuJoCo at 300k, the ablations on Hopper, the
# VecNormalize and gradient-path variants (resumable: finished jobs are skipped). On MuJoCo the GRU methods ran in the
# paper's configuration (*_paper.yml); the shipped defaults' MuJoCo runs are in benchmark-factors.
# The same evaluation for every job.
LEARNING_EVAL := --eval-freq 10000 --eval-episodes 5
benchmark-learning: $(STAMP)
	$(PY) benchmarks/learning.py --envs CartPoleNoVel-v1 PendulumNoVel-v1 --budget 100000 $(LEARNING_EVAL)
	$(PY) benchmarks/learning.py --algos ppo ppo_lstm gru_ppo_paper ais_ppo_paper --envs Hopper-v5 HalfCheetah-v5 \
		--budget 100000 $(LEARNING_EVAL)
	$(PY) benchmarks/learning.py --algos ppo ppo_lstm gru_ppo_paper ais_ppo_paper --envs Hopper-v5 HalfCheetah-v5 \
		--budget 300000 $(LEARNING_EVAL) --results benchmarks/results/learning_300k
	$(PY) benchmarks/learning.py --algos ais_ppo_mmd_gaussian ais_ppo_mmd_laplace ais_ppo_kl_gaussian --envs Hopper-v5 \
		--budget 100000 $(LEARNING_EVAL)
	$(PY) benchmarks/learning.py --algos ais_ppo_normalize gru_ppo_normalize --envs HalfCheetah-v5 \
		--budget 100000 $(LEARNING_EVAL)
	$(PY) benchmarks/learning.py --algos ais_ppo_normalize gru_ppo_normalize ais_ppo_undetached \
		--envs CartPoleNoVel-v1 --budget 100000 $(LEARNING_EVAL)
	$(PY) benchmarks/learning.py --algos ais_ppo_constant_lr gru_ppo_constant_lr --envs CartPoleNoVel-v1 --seeds 0 \
		--budget 100000 $(LEARNING_EVAL)
	$(PY) benchmarks/learning.py --algos ais_ppo_no_normalize gru_ppo_no_normalize --envs PendulumNoVel-v1 \
		--budget 100000 $(LEARNING_EVAL)

# The factor study (benchmarks/RESULTS.md, "Factor study"): the shipped MuJoCo defaults at 300k steps (whose jobs are
# AISPPO's 300k rows) and, at 100k on Hopper-v5, the IPMs with the median kernel bandwidth and the training-path
# fixes undone one at a time. Resumable like the learning study.
FACTORS := --budget 300000 $(LEARNING_EVAL) --results benchmarks/results/factors_300k
ABLATIONS := --budget 100000 $(LEARNING_EVAL) --results benchmarks/results/ablations_100k
benchmark-factors: $(STAMP)
	$(PY) benchmarks/learning.py --algos combo_norm_net --envs HalfCheetah-v5 --seeds 0 1 2 $(FACTORS)
	$(PY) benchmarks/learning.py --algos combo_norm_net_rollout_features --envs Hopper-v5 --seeds 0 1 2 $(FACTORS)
	$(PY) benchmarks/learning.py --algos ais_ppo_paper ais_ppo_mmd_gaussian ais_ppo_mmd_laplace paper_stored_states \
		paper_ais_clip --envs Hopper-v5 --seeds 0 1 $(ABLATIONS)

# The six-task MuJoCo study (benchmarks/RESULTS.md, main table at 300k): PPO, GRU-PPO, AISPPO (shipped defaults;
# its HalfCheetah and Hopper rows are the factor study's jobs), AISPPO in the paper's configuration, and RecurrentPPO
# (one shared LSTM of 256) on three tasks; seeds 0-2. Resumable like the learning study. Two controls: on Ant-v5, which
# has no tuned PPO, feed-forward PPO with AISPPO's own settings (tells its memory apart from its settings); on
# Swimmer-v5, AISPPO with tuned PPO's discount (benchmarks/learning.py says when the shipped entry takes it). Probes
# (some now the shipped entries): on Humanoid-v5, AISPPO with PPO's gradients reaching the GRU (detach_ais=False), with
# the next-state head on qpos and qvel only, with the AIS optimiser at PPO's learning rate; on Walker2d-v5, with tuned
# PPO's rollout and optimiser values, and with its initial log-std (0).
MUJOCO_TASKS := HalfCheetah-v5 Hopper-v5 Walker2d-v5 Ant-v5 Humanoid-v5 Swimmer-v5
MUJOCO_300K := --budget 300000 $(LEARNING_EVAL) --results benchmarks/results/learning_300k
benchmark-mujoco: $(STAMP)
	$(PY) benchmarks/learning.py --algos ppo gru_ppo ais_ppo_paper --envs $(MUJOCO_TASKS) $(MUJOCO_300K)
	# The AISPPO rows of Swimmer-v5, Walker2d-v5 and Humanoid-v5 are their adopted probes' jobs
	# (ais_ppo_tuned_ppo_settings, ais_ppo_log_std_0, ais_ppo_state_target, below; learning.py ADOPTED_PROBES).
	$(PY) benchmarks/learning.py --algos ais_ppo --envs Ant-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos combo_norm_net --envs HalfCheetah-v5 $(FACTORS)
	$(PY) benchmarks/learning.py --algos combo_norm_net_rollout_features --envs Hopper-v5 $(FACTORS)
	$(PY) benchmarks/learning.py --algos ppo_lstm --envs HalfCheetah-v5 Hopper-v5 Walker2d-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos ppo_ais_settings --envs Ant-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos ais_ppo_mujoco_default ais_ppo_tuned_discount ais_ppo_tuned_ppo_settings \
		--envs Swimmer-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos ais_ppo_mujoco_default --envs Walker2d-v5 Humanoid-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos gru_ppo_mujoco_default --envs Walker2d-v5 $(MUJOCO_300K) --seeds 0
	$(PY) benchmarks/learning.py --algos ais_ppo_tuned_discount_log_std_0 --envs Swimmer-v5 $(MUJOCO_300K) --seeds 0 1
	$(PY) benchmarks/learning.py --algos ais_ppo_undetached_mujoco --envs Humanoid-v5 Walker2d-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos ais_ppo_log_std_0 --envs Walker2d-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos ais_ppo_tuned_rollout --envs Walker2d-v5 $(MUJOCO_300K) --seeds 0 1
	$(PY) benchmarks/learning.py --algos ais_ppo_state_target --envs Humanoid-v5 $(MUJOCO_300K)
	$(PY) benchmarks/learning.py --algos ais_ppo_matched_lr --envs Humanoid-v5 $(MUJOCO_300K)

# Walker2d-v5, AISPPO (the shipped entry, whose seeds 0-2 are the ais_ppo_log_std_0 jobs) against GRU-PPO on two more
# seeds (3, 4), in a folder of their own so that the six-task table stays on seeds 0-2 (RESULTS.md, "Walker2d-v5 on
# five seeds"; the reading's rule is at report.py's WALKER2D_SEEDS, written before these jobs ran).
benchmark-walker2d-seeds: $(STAMP)
	$(PY) benchmarks/learning.py --algos ais_ppo_log_std_0 gru_ppo --envs Walker2d-v5 --seeds 3 4 --budget 300000 \
		$(LEARNING_EVAL) --results benchmarks/results/walker2d_seeds_300k

# The memory study (benchmarks/RESULTS.md, "Memory tasks"): POPGym at 500k steps and the two rl-zoo NoVel tasks at
# their 100k budget, every row with the same rollout settings (the shared POPGym entry of each config file).
# Resumable like the learning study.
POPGYM_ENVS := popgym-RepeatPreviousEasy-v0 popgym-CountRecallEasy-v0 popgym-AutoencodeEasy-v0 \
	popgym-PositionOnlyCartPoleEasy-v0 popgym-NoisyPositionOnlyPendulumEasy-v0 popgym-BattleshipEasy-v0
# Frame-stack sizes of the PPO baseline (make benchmark-memory FRAME_STACKS="4 8 16" adds a row; report.py shows it).
FRAME_STACKS := 4 16
MEMORY_ALGOS := ppo $(addprefix ppo_frame_stack_,$(FRAME_STACKS)) ppo_lstm gru_ppo ais_ppo
benchmark-memory: $(STAMP)
	$(PY) benchmarks/learning.py --algos $(MEMORY_ALGOS) --envs $(POPGYM_ENVS) --budget 500000 --eval-freq 10000 \
		--eval-episodes 10 --results benchmarks/results/memory_500k
	$(PY) benchmarks/reference_policies.py --episodes 1000
	$(PY) benchmarks/learning.py --algos $(MEMORY_ALGOS) --envs CartPoleNoVel-v1 PendulumNoVel-v1 --budget 100000 \
		$(LEARNING_EVAL)

# What chose the shared POPGym entry of ais_ppo.yml / gru_ppo.yml (RESULTS.md, "POPGym selection"): AISPPO's entry
# against one change at a time, three tasks, two seeds, 200k steps. Its ais_ppo jobs ran at commit e351f44 (entry with
# λ 0.3, before the choice); from a later commit ais_ppo is the chosen entry (λ 0.7).
POPGYM_SELECTION_ENVS := popgym-RepeatPreviousEasy-v0 popgym-PositionOnlyCartPoleEasy-v0 \
	popgym-NoisyPositionOnlyPendulumEasy-v0
benchmark-memory-selection: $(STAMP)
	# The pilot before it (RESULTS.md, "POPGym pilot"; its jobs ran at commit e77f576, with the first POPGym entry).
	$(PY) benchmarks/learning.py --algos ppo ais_ppo --envs popgym-RepeatPreviousEasy-v0 popgym-CountRecallEasy-v0 \
		--seeds 0 --budget 100000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/pilot_memory_100k
	$(PY) benchmarks/learning.py --algos ais_ppo popgym_ais_and_features popgym_lambda_07 popgym_sequence_64 \
		--envs $(POPGYM_SELECTION_ENVS) --seeds 0 1 --budget 200000 --eval-freq 10000 --eval-episodes 10 \
		--results benchmarks/results/select_memory_200k
	# Round 2: PPO's gradients into the GRU as well (the CountRecall probe's change) against round 1's choice.
	$(PY) benchmarks/learning.py --algos popgym_undetached --envs $(POPGYM_SELECTION_ENVS) --seeds 0 1 --budget 200000 \
		--eval-freq 10000 --eval-episodes 10 --results benchmarks/results/select_memory_200k

# Probes of a memory-study result (RESULTS.md, "POPGym probes"): AISPPO with PPO's gradients into the GRU too, first
# on CountRecallEasy, where GRU-PPO beats AISPPO, and on AutoencodeEasy, where AISPPO is last of the rows
# with memory (MMER -0.49 against GRU-PPO's -0.43); then on the other four tasks, so that a user told to try
# detach_ais=False on recall tasks sees what it does on the rest of the suite (a description, not a selection: the
# shipped entry was chosen by the selection's round 2). Seeds 0-2.
benchmark-memory-probes: $(STAMP)
	$(PY) benchmarks/learning.py --algos popgym_undetached --envs popgym-CountRecallEasy-v0 --budget 500000 \
		--eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	$(PY) benchmarks/learning.py --algos popgym_undetached --envs popgym-AutoencodeEasy-v0 --budget 500000 \
		--eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	$(PY) benchmarks/learning.py --algos popgym_undetached --envs popgym-BattleshipEasy-v0 \
		popgym-NoisyPositionOnlyPendulumEasy-v0 popgym-PositionOnlyCartPoleEasy-v0 popgym-RepeatPreviousEasy-v0 \
		--budget 500000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	$(PY) benchmarks/learning.py --algos popgym_sequence_64 --envs popgym-BattleshipEasy-v0 --budget 500000 \
		--eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	# Did the unclipped AIS optimiser make detach_ais=False collapse on NoisyPositionOnlyPendulum seed 0?
	$(PY) benchmarks/learning.py --algos popgym_undetached_clipped --envs popgym-NoisyPositionOnlyPendulumEasy-v0 \
		--budget 500000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	# Does the clip keep detach_ais=False's gain where it helped (CountRecall; RepeatPrevious's final return)?
	$(PY) benchmarks/learning.py --algos popgym_undetached_clipped --envs popgym-CountRecallEasy-v0 \
		--budget 500000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	$(PY) benchmarks/learning.py --algos popgym_undetached_clipped --envs popgym-RepeatPreviousEasy-v0 \
		--budget 500000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	# RecurrentPPO's LSTM trains on up to 128 steps, the GRU methods' on 32: is that its lead on CountRecall (51 steps)?
	$(PY) benchmarks/learning.py --algos gru_ppo_sequence_64 popgym_sequence_64 --envs popgym-CountRecallEasy-v0 \
		--budget 500000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k
	# The longer cut lifted the detached entry there: does it add to detach_ais=False's gain?
	$(PY) benchmarks/learning.py --algos popgym_undetached_sequence_64 --envs popgym-CountRecallEasy-v0 \
		--budget 500000 --eval-freq 10000 --eval-episodes 10 --results benchmarks/results/memory_probes_500k

# The six RepeatPreviousEasy seed-0 jobs of the memory study run again on one later day (2026-12-17, when jobs ran
# 2.4-3.5x faster than the day before): do they give the same returns, and how did each row's wall time change?
# (docs/findings.md, "Wall times depend on the day").
benchmark-memory-rerun: $(STAMP)
	$(PY) benchmarks/learning.py --algos ppo_lstm ais_ppo gru_ppo ppo ppo_frame_stack_4 ppo_frame_stack_16 \
		--envs popgym-RepeatPreviousEasy-v0 --seeds 0 --budget 500000 --eval-freq 10000 --eval-episodes 10 \
		--results benchmarks/results/memory_500k_rerun

# Studies declared as data (benchmarks/studies/<name>.yml: rows, tasks, seeds, budgets, evaluation, folder, rule and
# outcome; docs/benchmarks.md). Resumable; --shard K/N splits one over machines.
# AISPPO's memory default: one factor at a time from the shipped POPGym entry (a selection: seeds 0-1).
benchmark-memory-default: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_selection
# The memory test table: every row on tasks and seeds that chose nothing.
benchmark-memory-test: $(STAMP)
	$(PY) benchmarks/learning.py --study memory_test
# The six MuJoCo tasks on fresh seeds 3-5 (the shipped entries were chosen on seeds 0-2).
benchmark-mujoco-fresh: $(STAMP)
	$(PY) benchmarks/learning.py --study mujoco_fresh

report: $(STAMP)
	$(PY) benchmarks/report.py

four-state: $(STAMP)
	$(PY) -m sb3_ais.experiments.four_state

clean:
	rm -rf demo_output logs .pytest_cache
