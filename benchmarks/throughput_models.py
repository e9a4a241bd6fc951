"""
The models ``benchmarks/throughput.py`` times: the paper's MuJoCo configuration (``make_model``) and the memory
benchmark's shared POPGym entries (``make_memory_model``, ``--setting memory``); the rows are named in its docstring.
"""

from pathlib import Path
from typing import Any

from sb3_contrib import RecurrentPPO
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO, GRUPPO

ALGORITHMS = (
    "PPO", "RecurrentPPO", "RecurrentPPO-two-LSTMs", "GRU-PPO", "AISPPO", "AISPPO-stored", "AISPPO-exact", "AISPPO-undetached",
    "AISPPO-state-target", "AISPPO-episode", "AISPPO-detached", "AISPPO-latent", "AISPPO-two-passes", "AISPPO-autograd",
    "GRU-PPO-autograd",
)  # fmt: skip
COMMON = dict(n_steps=2048, batch_size=512, n_epochs=12, gamma=0.99, ent_coef=0.0, clip_range=0.2)
MEMORY_ALGORITHMS = (
    "PPO", "RecurrentPPO", "GRU-PPO", "AISPPO", "AISPPO-two-passes", "AISPPO-episode", "AISPPO-detached", "AISPPO-latent",
)  # fmt: skip
MEMORY_ONLY = ("AISPPO-two-passes", "AISPPO-episode", "AISPPO-detached", "AISPPO-latent")
# rl-zoo-only keys of a config entry (the rest are constructor arguments).
_ZOO_KEYS = ("policy", "n_timesteps", "normalize", "n_envs", "env_wrapper", "frame_stack")


def memory_entry(config: str) -> dict[str, Any]:
    """
    The constructor arguments of a config file's shared POPGym entry (``popgym``), policy_kwargs evaluated.

    :param config: ``ppo``, ``ppo_lstm``, ``gru_ppo`` or ``ais_ppo``
    :return: keyword arguments for the algorithm
    """
    import yaml
    from torch import nn

    folder = (
        Path(__file__).parent / "hyperparams"
        if config.startswith("ppo")
        else Path(__file__).parents[1] / "sb3_ais" / "hyperparams"
    )
    entry = dict(yaml.safe_load((folder / f"{config}.yml").read_text())["popgym"])
    if isinstance(entry.get("policy_kwargs"), str):
        entry["policy_kwargs"] = eval(entry["policy_kwargs"], {"dict": dict, "nn": nn})
    return {key: value for key, value in entry.items() if key not in _ZOO_KEYS}


def make_memory_model(name: str, env: Any, seed: int):
    """A model of the memory benchmark's configuration (the shared POPGym entries), for ``--setting memory``."""
    if name == "PPO":
        return PPO("MlpPolicy", env, seed=seed, **memory_entry("ppo"))
    if name == "RecurrentPPO":
        return RecurrentPPO("MlpLstmPolicy", env, seed=seed, **memory_entry("ppo_lstm"))
    if name == "GRU-PPO":
        return GRUPPO("AISGRUPolicy", env, seed=seed, **memory_entry("gru_ppo"))
    kwargs = memory_entry("ais_ppo")
    changes = {
        "AISPPO": {},
        "AISPPO-two-passes": {},
        "AISPPO-episode": {"sequence_length": "episode"},
        "AISPPO-detached": {
            "policy_kwargs": {**kwargs["policy_kwargs"], "detach_ais": True},
            "ais_coef": None,  # the coupled update's weight: refused with the AIS detached
            "ais_learning_rate": 1e-3,
            "ais_standardize_rewards": False,
        },
        "AISPPO-latent": {"ais_next_state_target": "latent"},
    }
    if name not in changes:
        raise ValueError(f"--setting memory has no {name!r} (one of {', '.join(MEMORY_ALGORITHMS)})")
    # AISPPO-two-passes: autograd backpropagates the GRU once per loss.
    taped = name != "AISPPO-two-passes"
    return AISPPO("AISGRUPolicy", env, seed=seed, taped_gru_gradients=taped, **{**kwargs, **changes[name]})


def make_memory_env(env_id: str, seed: int) -> Any:
    """The POPGym task as the shared entry makes it: 8 envs, its observation encoding."""
    import popgym  # noqa: F401  (registers the ids)

    from sb3_ais.common.wrappers import popgym_observation

    return make_vec_env(env_id, n_envs=8, seed=seed, wrapper_class=popgym_observation)


def make_model(name: str, env: Any, n_envs: int, seed: int):
    if name in MEMORY_ONLY:
        raise ValueError(f"{name} is a --setting memory row")
    n_steps = max(COMMON["n_steps"] // n_envs, 64)
    kwargs = {**COMMON, "n_steps": n_steps, "seed": seed}
    if name == "PPO":
        return PPO("MlpPolicy", env, **kwargs)
    if name == "RecurrentPPO":
        lstm = dict(lstm_hidden_size=256, shared_lstm=True, enable_critic_lstm=False)
        return RecurrentPPO("MlpLstmPolicy", env, policy_kwargs=lstm, **kwargs)
    if name == "RecurrentPPO-two-LSTMs":
        return RecurrentPPO("MlpLstmPolicy", env, policy_kwargs=dict(lstm_hidden_size=256), **kwargs)
    if name in ("GRU-PPO", "GRU-PPO-autograd", "AISPPO", "AISPPO-autograd"):
        # -autograd: autograd's backward pass through the GRU instead of the hand-written recurrence over a taped pass.
        taped = not name.endswith("-autograd")
        return (GRUPPO if name.startswith("GRU") else AISPPO)("AISGRUPolicy", env, taped_gru_gradients=taped, **kwargs)
    if name in ("AISPPO-stored", "AISPPO-exact"):
        # The other sequence-start state strategies (AISPPO's default is "chained"): the cost of the refresh.
        return AISPPO("AISGRUPolicy", env, sequence_start_states=name.split("-")[1], **kwargs)
    if name == "AISPPO-undetached":
        # PPO's gradients into the GRU as well (Humanoid-v5's entry, the setting for recall tasks): one shared pass.
        return AISPPO("AISGRUPolicy", env, policy_kwargs=dict(detach_ais=False), **kwargs)
    if name == "AISPPO-state-target":
        # Humanoid-v5's entry: undetached, the next-state head on the simulator's state entries only.
        indices = list(range(mujoco_state_size(env)))
        return AISPPO("AISGRUPolicy", env, policy_kwargs=dict(detach_ais=False, next_state_indices=indices), **kwargs)
    raise ValueError(f"unknown algorithm {name!r}")


def mujoco_state_size(env: Any) -> int:
    """
    How many leading entries of a MuJoCo env's observation are its state (qpos without the excluded root position,
    then qvel), checked on the observation after a reset.

    :param env: a VecEnv of a gymnasium MuJoCo env
    :return: the number of state entries
    """
    if not env.has_attr("data"):
        raise ValueError("the env has no MuJoCo `data` attribute: not a gymnasium MuJoCo env")
    observation = env.reset()[0]
    data = env.get_attr("data")[0]
    for excluded in (0, 1, 2):
        state = [*data.qpos[excluded:], *data.qvel]
        if len(state) <= len(observation) and all(abs(a - b) < 1e-9 for a, b in zip(observation, state)):
            return len(state)
    raise ValueError("the observation does not start with qpos (less up to 2 root coordinates) and qvel")
