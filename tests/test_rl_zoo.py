"""rl-zoo3 itself loads the shipped hyperparameter files unmodified, trains and replays."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium
import pytest

from hexapod_env.train.train import CONFIG_DIR

# rl_zoo3 (the dev extra's `clients`) is not imported here: importing it patches gymnasium for
# the whole process (the fixture below), and every xdist worker collects this module

# where rl_zoo3.gym_patches puts its PatchedTimeLimit (gym.make wraps in gymnasium.wrappers')
_TIME_LIMIT_HOMES = (gymnasium.wrappers, gymnasium.wrappers.common, gymnasium.envs.registration)
_MISSING = object()


@pytest.fixture
def rl_zoo3_patched(monkeypatch):
    """rl_zoo3 imported, with its gymnasium patch in force for this test only.

    ``import rl_zoo3`` runs ``rl_zoo3.gym_patches``, which replaces gymnasium's ``TimeLimit``
    by its ``PatchedTimeLimit`` for good. Left in place, every later ``gym.make(...,
    max_episode_steps=...)`` of the process wraps in that class, which
    :func:`hexapod_env.fixed_episode.not_covered` rightly refuses (a TimeLimit subclass with a
    ``step`` of its own), so the fast path silently steps (tests/test_fixed_episode.py). Here
    the patch is undone at teardown."""
    import numpy as np

    homes = [(home, "TimeLimit") for home in _TIME_LIMIT_HOMES] + [(np, "bool8")]
    saved = {(home, name): vars(home).get(name, _MISSING) for home, name in homes}
    import rl_zoo3.gym_patches  # patches on its first import only

    patch = {"TimeLimit": rl_zoo3.gym_patches.PatchedTimeLimit, "bool8": np.bool_}
    for (home, name), original in saved.items():
        if original is _MISSING:  # undo the import's own patch, then patch again, undoably
            vars(home).pop(name, None)
        else:
            setattr(home, name, original)
        monkeypatch.setattr(home, name, patch[name], raising=False)


def _zoo(tmp_path: Path, *argv: str) -> str:
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        [sys.executable, "-m", *argv],
        cwd=tmp_path,  # rl-zoo3 writes only into the tmp folder
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout


@pytest.mark.slow
def test_rl_zoo3_trains_from_the_shipped_file_and_enjoys_the_result(tmp_path):
    config = CONFIG_DIR / "HexapodLeg-v1_gains_ppo.yaml"
    common = ["--algo", "ppo", "--env", "HexapodLeg-v1", "--gym-packages", "hexapod_env"]
    common += ["-f", "logs", "--num-threads", "1", "--env-kwargs", "n_steps:1"]
    out = _zoo(
        tmp_path,
        "rl_zoo3.train",
        *common,
        "-conf",
        str(config),
        "-n",
        "3000",
        "--seed",
        "0",
        "--eval-freq",
        "-1",
        "--log-interval",
        "-1",
        # smaller rollouts and a frozen policy keep it short and show the zero start ran
        "-params",
        "n_steps:1024",
        "learning_rate:0.0",
    )
    assert "Saving to logs/ppo/HexapodLeg-v1_1" in out
    run = tmp_path / "logs" / "ppo" / "HexapodLeg-v1_1"
    from stable_baselines3 import PPO

    model = PPO.load(run / "HexapodLeg-v1.zip", device="cpu")  # our own file: trusted
    assert model.num_timesteps >= 3000
    assert float(model.policy.action_net.weight.detach().abs().max()) == 0.0  # ZeroInitCallback ran
    assert (run / "HexapodLeg-v1" / "vecnormalize.pkl").exists()  # normalize was honoured
    replay = _zoo(
        tmp_path,
        "rl_zoo3.enjoy",
        *common,
        "--exp-id",
        "1",
        "-n",
        "460",
        "--no-render",
        "--deterministic",
    )
    assert "Episode Length 450" in replay  # one full (9 s, n_steps=1) episode replayed


@pytest.mark.parametrize("path", sorted(CONFIG_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_rl_zoo3_builds_the_model_of_every_shipped_file(tmp_path, path, rl_zoo3_patched):
    import argparse

    from rl_zoo3.exp_manager import ExperimentManager

    import hexapod_env  # noqa: F401  (what --gym-packages does)

    env_id, mode, algo = path.stem.rsplit("_", 2)
    manager = ExperimentManager(
        argparse.Namespace(),
        algo,
        env_id,
        str(tmp_path),
        config=str(path),
        eval_freq=-1,
        device="cpu",
        verbose=0,
    )
    model, _ = manager.setup_experiment()
    assert type(model).__name__.lower() == algo
    assert model.get_env().get_attr("control_mode") == [mode]
    assert manager.normalize  # VecNormalize, as hexapod_env.train.train uses
    zero = [type(c).__name__ for c in manager.callbacks] == ["ZeroInitCallback"]
    assert zero == (mode in ("gains", "residual"))
    model.get_env().close()
