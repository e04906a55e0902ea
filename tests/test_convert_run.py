"""hexapod_env.train.convert_run: an older run's pickled statistics into the pickle-free form."""

import json

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import hexapod_env  # noqa: F401
from hexapod_env.baselines.models import load_trained_policy
from hexapod_env.train.convert_run import ConversionError, convert_run
from hexapod_env.train.train import CONFIG_DIR


def _old_run(folder, **config_changes):
    """A run folder as the earlier hexapod_env.train.train wrote it (pickled VecNormalize, old
    run.json)."""
    entry = yaml.safe_load((CONFIG_DIR / "HexapodLeg-v1_gains_ppo.yaml").read_text())
    entry = entry["HexapodLeg-v1"]
    config = {
        k: v
        for k, v in entry.items()
        if k not in ("env_kwargs", "n_timesteps", "policy_kwargs", "normalize", "callback")
    }
    config |= {
        "policy_kwargs": {"net_arch": [64, 64], "activation_fn": "Tanh", "log_std_init": -1.5},
        "normalize": True,
        "zero_init": True,
        **config_changes,
    }
    env_kwargs = {"control_mode": "gains"}
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("HexapodLeg-v1", **env_kwargs)]))
    venv.reset()
    for _ in range(5):
        venv.step(np.zeros((1, 9), np.float32))
    import torch

    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=64,
        batch_size=32,
        policy_kwargs={"net_arch": [64, 64], "activation_fn": torch.nn.Tanh, "log_std_init": -1.5},
        device="cpu",
    )
    (folder / "best").mkdir(parents=True)
    model.save(folder / "best" / "model.zip")
    venv.save(str(folder / "best" / "vecnormalize.pkl"))
    record = {
        "env_id": "HexapodLeg-v1",
        "algo": "ppo",
        "seed": 1,
        "n_envs": 1,
        "timesteps": 64,
        "env_kwargs": env_kwargs,
        "config": config,
    }
    (folder / "run.json").write_text(json.dumps(record))
    return model, venv


def test_converted_model_acts_like_the_original(tmp_path):
    model, venv = _old_run(tmp_path / "old")
    with pytest.raises(ConversionError, match="trust-pickle"):
        convert_run(tmp_path / "old" / "best", tmp_path / "new", trust_pickle=False)
    out = convert_run(tmp_path / "old" / "best", tmp_path / "new", trust_pickle=True)
    assert sorted(p.name for p in out.iterdir()) == ["model.zip", "run.json", "vecnormalize.json"]
    env = gym.make("HexapodLeg-v1", control_mode="gains")
    policy = load_trained_policy(out / "model.zip", env)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        mine, _ = policy.predict(obs)
        theirs, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
        np.testing.assert_allclose(mine, theirs, rtol=1e-6, atol=1e-7)
        obs, *_ = env.step(mine)
    env.close()


def test_other_hyperparameters_are_refused(tmp_path):
    _old_run(tmp_path / "old", n_steps=4096)
    with pytest.raises(ConversionError, match="n_steps"):
        convert_run(tmp_path / "old" / "best", tmp_path / "new", trust_pickle=True)
