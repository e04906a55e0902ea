"""The line each third-party client needs (docs/clients.md) makes a working env in that client.

Every line of the client table is run here as written (it must appear verbatim in
``docs/clients.md``): Stable-Baselines3's ``make_vec_env`` with ``DummyVecEnv`` and
``SubprocVecEnv``, Gymnasium's ``make_vec`` (sync and async) and skrl (a short PPO run). The
prefixed id ``hexapod_env:HexapodLeg-v1`` makes Gymnasium import the package, which registers the
env, in whatever process builds it; the bare id needs ``import hexapod_env`` in that process.
rl-zoo3 is tested with the shipped config files by its own test module; CleanRL ships scripts, not a
package, and is not tested.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import hexapod_env  # noqa: F401  (registers the bare id in this process)

ROOT = Path(__file__).resolve().parents[1]
PREFIXED_ID = "hexapod_env:HexapodLeg-v1"
_SINGLE = gym.make("HexapodLeg-v1")
OBS_SHAPE, ACTION_SHAPE = _SINGLE.observation_space.shape, _SINGLE.action_space.shape

# the client table of docs/clients.md, verbatim
SB3_DUMMY = 'make_vec_env("hexapod_env:HexapodLeg-v1", n_envs=2, vec_env_cls=DummyVecEnv)'
SB3_SUBPROC = 'make_vec_env("hexapod_env:HexapodLeg-v1", n_envs=2, vec_env_cls=SubprocVecEnv)'
SB3_SUBPROC_SPEC = (
    'make_vec_env(gym.spec("HexapodLeg-v1").make, n_envs=2, vec_env_cls=SubprocVecEnv)'
)
GYM_SYNC = 'gym.make_vec("hexapod_env:HexapodLeg-v1", num_envs=2, vectorization_mode="sync")'
GYM_ASYNC = 'gym.make_vec("hexapod_env:HexapodLeg-v1", num_envs=2, vectorization_mode="async")'
SKRL = 'wrap_env(gym.make("hexapod_env:HexapodLeg-v1"), wrapper="gymnasium")'
SKRL_VECTOR = (
    'wrap_env(gym.make_vec("hexapod_env:HexapodLeg-v1", num_envs=2, vectorization_mode="sync"), '
    'wrapper="gymnasium")'
)
RL_ZOO3 = "python -m rl_zoo3.train --algo ppo --env HexapodLeg-v1 --gym-packages hexapod_env"
CLEANRL = (
    "OMP_NUM_THREADS=1 python cleanrl/ppo_continuous_action.py --env-id hexapod_env:HexapodLeg-v1"
)
DOCUMENTED_LINES = (
    SB3_DUMMY,
    SB3_SUBPROC,
    SB3_SUBPROC_SPEC,
    GYM_SYNC,
    GYM_ASYNC,
    SKRL,
    SKRL_VECTOR,
    RL_ZOO3,
    CLEANRL,
)

NAMESPACE = {
    "gym": gym,
    "make_vec_env": make_vec_env,
    "DummyVecEnv": DummyVecEnv,
    "SubprocVecEnv": SubprocVecEnv,
}


def _bare(line: str) -> str:
    return line.replace(PREFIXED_ID, "HexapodLeg-v1")


def _run_sb3(line: str) -> np.ndarray:
    """Observations of a reset and two zero-action steps of the VecEnv the line makes."""
    venv = eval(line, dict(NAMESPACE))
    try:
        venv.seed(3)
        obs = [venv.reset()]
        for _ in range(2):
            obs.append(venv.step(np.zeros((venv.num_envs, *venv.action_space.shape)))[0])
    finally:
        venv.close()
    return np.array(obs)


def _run_gym_vector(line: str) -> np.ndarray:
    envs = eval(line, dict(NAMESPACE))
    try:
        obs = [envs.reset(seed=3)[0]]
        for _ in range(2):
            obs.append(envs.step(np.zeros(envs.action_space.shape, np.float32))[0])
    finally:
        envs.close()
    return np.array(obs)


def test_every_client_line_is_documented_verbatim():
    doc = (ROOT / "docs" / "clients.md").read_text()
    missing = [line for line in DOCUMENTED_LINES if line not in doc]
    assert not missing, missing


def test_gymnasium_has_no_plugin_entry_points():
    # why the prefix: Gymnasium 0.x loaded "gymnasium.envs" entry points of installed packages
    # on import, 1.x does not, so nothing registers the env in a process that did not import it
    import gymnasium.envs.registration as registration

    assert not hasattr(registration, "load_plugin_envs")
    assert not hasattr(registration, "load_env_plugins")


@pytest.mark.parametrize("spelling", ["prefixed", "bare"])
def test_sb3_dummy_vec_env(spelling):
    line = SB3_DUMMY if spelling == "prefixed" else _bare(SB3_DUMMY)
    obs = _run_sb3(line)
    assert obs.shape == (3, 2, *OBS_SHAPE)
    assert np.all(np.isfinite(obs))


@pytest.mark.slow
def test_sb3_subproc_vec_env_with_the_prefixed_id_or_the_spec():
    dummy = _run_sb3(SB3_DUMMY)
    np.testing.assert_array_equal(_run_sb3(SB3_SUBPROC), dummy)
    np.testing.assert_array_equal(_run_sb3(SB3_SUBPROC_SPEC), dummy)


@pytest.mark.slow
def test_sb3_subproc_vec_env_with_the_bare_id_fails_in_the_workers():
    # the documented failure, in a fresh interpreter whose __main__ (here `-c`) the forkserver
    # cannot re-import: the parent imported hexapod_env, the workers did not
    script = textwrap.dedent(
        f"""
        import gymnasium as gym
        import hexapod_env
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
        {_bare(SB3_SUBPROC)}
        """
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert result.returncode != 0
    assert "NameNotFound" in result.stderr
    assert "Environment `HexapodLeg` doesn't exist" in result.stderr


@pytest.mark.parametrize("spelling", ["prefixed", "bare"])
def test_gymnasium_make_vec_sync(spelling):
    line = GYM_SYNC if spelling == "prefixed" else _bare(GYM_SYNC)
    obs = _run_gym_vector(line)
    assert obs.shape == (3, 2, *OBS_SHAPE)
    assert np.all(np.isfinite(obs))


@pytest.mark.slow
def test_gymnasium_make_vec_async_matches_sync():
    sync = _run_gym_vector(GYM_SYNC)
    np.testing.assert_array_equal(_run_gym_vector(GYM_ASYNC), sync)
    # the bare id works too, also with forkserver workers: make_vec sends them the EnvSpec, whose
    # entry point imports the package
    forkserver = 'vectorization_mode="async", vector_kwargs={"context": "forkserver"}'
    bare_forkserver = _bare(GYM_ASYNC).replace('vectorization_mode="async"', forkserver)
    np.testing.assert_array_equal(_run_gym_vector(bare_forkserver), sync)


def _skrl_ppo(env, timesteps: int, rollouts: int):
    """A PPO agent of skrl's own API on a wrapped env, trained for ``timesteps``."""
    import torch
    from skrl.agents.torch.ppo import PPO, PPO_CFG
    from skrl.memories.torch import RandomMemory
    from skrl.models.torch import DeterministicMixin, GaussianMixin, Model
    from skrl.trainers.torch import SequentialTrainer

    class Policy(GaussianMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(
                self, observation_space=observation_space, action_space=action_space, device=device
            )
            GaussianMixin.__init__(self, clip_actions=True)
            self.net = torch.nn.Sequential(
                torch.nn.Linear(self.num_observations, 32),
                torch.nn.Tanh(),
                torch.nn.Linear(32, self.num_actions),
            )
            self.log_std = torch.nn.Parameter(torch.zeros(self.num_actions))

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {"log_std": self.log_std}

    class Value(DeterministicMixin, Model):
        def __init__(self, observation_space, action_space, device):
            Model.__init__(
                self, observation_space=observation_space, action_space=action_space, device=device
            )
            DeterministicMixin.__init__(self)
            self.net = torch.nn.Sequential(
                torch.nn.Linear(self.num_observations, 32), torch.nn.Tanh(), torch.nn.Linear(32, 1)
            )

        def compute(self, inputs, role=""):
            return self.net(inputs["observations"]), {}

    spaces = dict(observation_space=env.observation_space, action_space=env.action_space)
    models = {
        "policy": Policy(device=env.device, **spaces),
        "value": Value(device=env.device, **spaces),
    }
    cfg = PPO_CFG(rollouts=rollouts, learning_epochs=2, mini_batches=2)
    cfg.experiment.write_interval = 0  # no TensorBoard files, no checkpoints
    cfg.experiment.checkpoint_interval = 0
    memory = RandomMemory(memory_size=rollouts, num_envs=env.num_envs, device=env.device)
    agent = PPO(models=models, memory=memory, cfg=cfg, device=env.device, **spaces)
    before = [p.detach().clone() for p in models["policy"].parameters()]
    trainer_cfg = {"timesteps": timesteps, "headless": True, "disable_progressbar": True}
    trainer_cfg["close_environment_at_exit"] = False
    SequentialTrainer(env=env, agents=agent, cfg=trainer_cfg).train()
    return before, list(models["policy"].parameters())


@pytest.mark.slow
@pytest.mark.parametrize("line", [SKRL, SKRL_VECTOR], ids=["single", "vector"])
def test_skrl_ppo_trains_a_few_hundred_steps(line):
    pytest.importorskip(
        "skrl", reason="skrl is in the 'clients' extra: pip install -e '.[clients]'"
    )
    import torch
    from skrl.envs.wrappers.torch import wrap_env

    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # docs/clients.md, Threads: default threads are slower on 2 cores
    try:
        env = eval(line, {"gym": gym, "wrap_env": wrap_env})
        assert env.observation_space.shape == OBS_SHAPE
        assert env.action_space.shape == ACTION_SHAPE
        before, after = _skrl_ppo(env, timesteps=300, rollouts=64)
        env.close()
    finally:
        torch.set_num_threads(threads)
    assert all(torch.isfinite(p).all() for p in after)
    assert any(not torch.equal(b, a.detach()) for b, a in zip(before, after, strict=True))
