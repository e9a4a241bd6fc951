import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from sb3_ais import AISPPO, GRUPPO, NonFiniteLossError
from tests.conftest import FAST
from tests.helpers import NaNRewardEnv, SpaceEnv


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(ais_lambda=1.5), "ais_lambda"),
        (dict(ais_lambda=-0.1), "ais_lambda"),
        (dict(learning_rate=0.0), "learning_rate"),
        (dict(ais_learning_rate=-1e-3), "ais_learning_rate"),
        (dict(ais_learning_rate=lambda _: 0.0), "ais_learning_rate"),
        (dict(ais_learning_rate="lin_0.001"), "ais_learning_rate must be a float or a schedule"),
        (dict(ais_ipm="wasserstein"), "ais_ipm"),
        (dict(ais_ipm="mmd_gaussian", ais_kernel_bandwidth=0.0), "ais_kernel_bandwidth must be"),
        (dict(ais_ipm="mmd_laplace", ais_kernel_bandwidth=float("inf")), "ais_kernel_bandwidth must be"),
        (dict(ais_ipm="mmd_laplace", ais_kernel_bandwidth=True), "ais_kernel_bandwidth must be"),
        (dict(ais_ipm="mmd_gaussian", ais_mmd_samples=1), "ais_mmd_samples must be"),
        (dict(ais_ipm="mmd_gaussian", ais_mmd_samples=2.5), "ais_mmd_samples must be an int"),
        (dict(ais_ipm="kl_mixture", ais_mixture_components=0), "ais_mixture_components must be"),
        (dict(ais_mixture_components=3), "ais_mixture_components is read only by ais_ipm kl_mixture, not by 'mmd_energy'"),
        (dict(ais_mmd_samples=4), "ais_mmd_samples is read only by ais_ipm mmd_gaussian or mmd_laplace"),
        (dict(ais_lambda="0.3"), "ais_lambda must be a float"),
        (dict(ais_next_state_target="latent", ais_target_tau=None), "ais_target_tau must be a float"),
        (dict(ais_batch_size=0), "ais_batch_size must be an int >= 1 or None, got 0"),
        (dict(n_epochs=0), "n_epochs must be an int >= 1, got 0"),
        (dict(batch_size=16.0), "batch_size must be an int"),
        (dict(ais_target_tau=0.1), "ais_target_tau is read only with ais_next_state_target='latent'"),
        (dict(use_ais_loss=False, ais_lambda=0.5, ais_n_epochs=3), r"\['ais_n_epochs', 'ais_lambda'\] have no effect"),
        (dict(sequence_length=0), "sequence_length"),
        (dict(batch_size=4, sequence_length=8), "batch_size"),
        (dict(ais_batch_size=4, sequence_length=8), "ais_batch_size"),
        (dict(ais_ipm="mmd_gaussian", ais_kernel_bandwidth="mean"), "ais_kernel_bandwidth must be"),
        (dict(ais_max_grad_norm=0.0), "ais_max_grad_norm"),
        (dict(ais_n_epochs=0), "ais_n_epochs"),
        (dict(sequence_start_states="fresh"), "sequence_start_states"),
        (dict(policy_kwargs=dict(actor_critic_input="observation")), "actor_critic_input"),
        (dict(batch_size=128, n_steps=64), "batch_size"),
        (dict(policy_kwargs=dict(transition_head="mean")), "set by AISPPO"),
        (dict(policy_kwargs=dict(gru_hidden_size=0)), "gru_hidden_size"),
        (dict(policy_kwargs=dict(detach_critic=True)), "detach_ais=True already does: set detach_ais=False"),
        (dict(policy_kwargs=dict(share_features_extractor=False)), "share_features_extractor"),
        (dict(use_ais_loss=False, policy_kwargs=dict(detach_ais=True)), "untrained"),
        (dict(policy_kwargs=dict(next_state_indices=[0, 3])), r"next_state_indices \[3\] are outside .* size 3"),
        (dict(policy_kwargs=dict(next_state_indices=[1, 1])), "repeated"),
        (dict(policy_kwargs=dict(next_state_indices=[])), "at least one"),
        (dict(policy_kwargs=dict(next_state_indices=[0.9, 2.7])), r"must be integers .* got \[0.9, 2.7\]"),
        (dict(policy_kwargs=dict(next_state_indices=[True])), "must be integers"),
        (dict(sequence_length=65), r"sequence_length \(65\) is longer than a rollout \(n_steps=64\)"),
        (dict(batch_size=1, sequence_length=1), "batch_size must be > 1 with normalize_advantage=True"),
        (dict(use_ais_loss="no"), "use_ais_loss must be True or False, got 'no'"),
        (dict(policy_kwargs=dict(detach_ais="False")), "detach_ais must be True or False, got 'False'"),
        (dict(policy_kwargs=dict(detach_ais=False, detach_critic=1)), "detach_critic must be True or False, got 1"),
        (dict(policy_kwargs=dict(gru_hidden_size=8.0)), r"gru_hidden_size must be an int >= 1, got 8.0"),
        (dict(policy_kwargs=dict(gru_hidden_size=True)), r"gru_hidden_size must be an int >= 1, got True"),
    ],
)
def test_bad_parameters_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AISPPO("AISGRUPolicy", "Pendulum-v1", **{**FAST, **kwargs})


def test_numpy_numbers_are_numbers():
    # A value read from a numpy array (e.g. a sweep's grid) is as good as a Python float or int.
    model = AISPPO(
        "AISGRUPolicy",
        "Pendulum-v1",
        **{**FAST, "n_epochs": np.int64(2)},
        learning_rate=np.float32(3e-4),
        ais_lambda=np.float64(0.5),
        ais_ipm="mmd_gaussian",
        ais_kernel_bandwidth=np.float32(2.0),
    )
    assert model.ais_lambda == 0.5 and model.n_epochs == 2
    # numpy's ints and bools for the policy too, built and saved as Python's.
    policy_kwargs = dict(gru_hidden_size=np.int64(8), detach_ais=np.bool_(False), detach_critic=np.bool_(True))
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", **{**FAST, "policy_kwargs": policy_kwargs})
    assert type(model.policy.gru_hidden_size) is int and model.policy.gru.hidden_size == 8
    assert model.policy.detach_ais is False and model.policy.detach_critic is True


@pytest.mark.parametrize(
    "policy_kwargs, message",
    [
        (dict(detach_ais="False"), "detach_ais must be True or False"),
        (dict(gru_hidden_size=8.0), "gru_hidden_size must be an int"),
        (dict(detach_critic=True), "detach_ais=True already does"),
    ],
)
def test_policy_arguments_are_checked_before_the_env_is_built(policy_kwargs, message):
    # The env id does not exist: an error about the policy's arguments comes before gymnasium's about the env.
    with pytest.raises(ValueError, match=message):
        AISPPO("AISGRUPolicy", "NoSuchEnv-v0", **{**FAST, "policy_kwargs": policy_kwargs})
    with pytest.raises(ValueError, match=message):  # the image policy takes them from its base class's defaults
        AISPPO("CnnAISGRUPolicy", "NoSuchEnv-v0", **{**FAST, "policy_kwargs": policy_kwargs})


def test_an_unknown_policy_name_lists_the_ones_there_are():
    with pytest.raises(ValueError, match=r"'MlpPolicy' unknown to AISPPO: use one of \['AISGRUPolicy'"):
        AISPPO("MlpPolicy", "Pendulum-v1", **FAST)


def test_gru_ppo_refuses_the_ais_loss_and_its_parameters():
    with pytest.raises(ValueError, match="for the AIS loss use AISPPO"):
        GRUPPO("AISGRUPolicy", "Pendulum-v1", use_ais_loss=True, **FAST)
    with pytest.raises(ValueError, match=r"\['ais_learning_rate'\] have no effect without the AIS loss"):
        GRUPPO("AISGRUPolicy", "Pendulum-v1", ais_learning_rate=1e-3, **FAST)


def test_unsupported_spaces_raise_value_error():
    box = spaces.Box(-1, 1, (2,), np.float32)
    tuple_actions = SpaceEnv(box, spaces.Tuple([spaces.Discrete(2), spaces.Discrete(2)]))
    with pytest.raises(ValueError, match="action_space"):
        AISPPO("AISGRUPolicy", tuple_actions, **FAST)
    dict_obs = SpaceEnv(spaces.Dict({"a": box}), spaces.Discrete(2))
    with pytest.raises(ValueError, match="MultiInputAISGRUPolicy"):
        AISPPO("AISGRUPolicy", dict_obs, **FAST)
    with pytest.raises(ValueError, match="Dict observation space"):
        AISPPO("MultiInputAISGRUPolicy", SpaceEnv(box, spaces.Discrete(2)), **FAST)


def test_nan_in_ais_loss_names_the_loss():
    # NaN rewards poison the returns (PPO loss, checked first) and the AIS reward loss: the error names which.
    model = AISPPO("AISGRUPolicy", NaNRewardEnv(), seed=0, **FAST)
    with pytest.raises(NonFiniteLossError, match=r"(AIS|PPO) loss is nan"):
        model.learn(FAST["n_steps"])


def test_nan_in_ais_loss_only():
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST)
    original = model.ais_losses

    def poisoned(ais, batch):
        loss, reward, transition = original(ais, batch)
        return loss * float("nan"), reward, transition

    model.ais_losses = poisoned
    with pytest.raises(NonFiniteLossError, match="AIS loss is nan"):
        model.learn(FAST["n_steps"])


def test_sequence_length_follows_a_small_batch_size_unless_given():
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", n_steps=64, batch_size=16)
    assert model.sequence_length is None and model.resolved_sequence_length == model.training_sequence_length == 16
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", n_steps=64, batch_size=16, ais_batch_size=64)
    assert model.resolved_sequence_length == 32
    with pytest.raises(ValueError, match="sequence_length"):
        AISPPO("AISGRUPolicy", "Pendulum-v1", n_steps=64, batch_size=16, sequence_length=32)


@pytest.mark.parametrize(
    "algorithm, kwargs, message",
    [
        (AISPPO, dict(sequence_length=0), "sequence_length must be >= 1"),
        (AISPPO, dict(sequence_length="epsiode"), "sequence_length must be an int >= 1 or 'episode'"),
        (AISPPO, dict(ais_batch_size=4), r"AIS minibatch size \(4"),
        (AISPPO, dict(ais_kernel_bandwidth=0.5), "ais_kernel_bandwidth is read only by ais_ipm"),
        (GRUPPO, dict(ais_lambda=0.5), r"\['ais_lambda'\] have no effect without the AIS loss"),
        (GRUPPO, dict(ais_ipm="kl_gaussian"), r"\['ais_ipm'\] have no effect"),
    ],
)
def test_load_checks_its_keyword_arguments_as_the_constructor_does(tmp_path, algorithm, kwargs, message):
    # SB3's load sets its keyword arguments on the model without the constructor: they must fail as there.
    algorithm("AISGRUPolicy", "Pendulum-v1", **FAST).save(tmp_path / "model")
    env = gym.make("Pendulum-v1")
    algorithm.load(tmp_path / "model", env=env)  # as saved: loads
    with pytest.raises(ValueError, match=message):
        algorithm.load(tmp_path / "model", env=env, **kwargs)


def test_parameters_with_the_ais_optimizer_are_refused_by_a_model_without_the_ais_loss(tmp_path):
    AISPPO("AISGRUPolicy", "Pendulum-v1", **FAST).save(tmp_path / "ais")
    gru_ppo = GRUPPO("AISGRUPolicy", "Pendulum-v1", **FAST)
    with pytest.raises(ValueError, match=r"hold policy.ais_optimizer .* this GRUPPO has no AIS loss"):
        gru_ppo.set_parameters(str(tmp_path / "ais.zip"), exact_match=False)
    # An AISPPO without the AIS loss: the error names the setting, not another class to load them into.
    without = AISPPO("AISGRUPolicy", "Pendulum-v1", use_ais_loss=False, **FAST)
    message = r"this AISPPO has no AIS loss \(use_ais_loss=False\): load them into a model with use_ais_loss=True"
    with pytest.raises(ValueError, match=message):
        without.set_parameters(str(tmp_path / "ais.zip"), exact_match=False)


def test_learn_refuses_minibatches_larger_than_the_rollout_of_the_env_a_model_was_loaded_with(tmp_path):
    AISPPO("AISGRUPolicy", "Pendulum-v1", **FAST).save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model", env=gym.make("Pendulum-v1"), batch_size=10**6)  # loads: it may only act
    loaded.predict(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match=r"batch_size \(1000000\) must be <= n_steps \* n_envs \(64 \* 1\)"):
        loaded.learn(64)
