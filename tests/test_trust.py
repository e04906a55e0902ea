"""Files that cannot run code: what the project writes is read back without pickle, crafted
files of each kind are refused or read as data, manifest names stay inside the run folder."""

from __future__ import annotations

import base64
import json
import pathlib
import pickle
import random
import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

import hexapod_env  # noqa: F401
from hexapod_env.baselines import models as M
from hexapod_env.eval import evaluate
from hexapod_env.train import train as T

HYPER = {"n_timesteps": 100, "n_steps": 64, "batch_size": 32, "policy_kwargs": "dict(net_arch=[8])"}


class _Payload:
    """Unpickling this creates ``path``: proof that a file ran code when it was opened."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (pathlib.Path.touch, (pathlib.Path(self.path),))


def _model_folder(tmp_path, normalize=True):
    """A model folder as hexapod_env.train.train writes it (run.json, model.zip,
    vecnormalize.json)."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    folder = tmp_path / "run" / "best"
    folder.mkdir(parents=True)
    hyper = {**HYPER, "normalize": normalize}
    venv = DummyVecEnv([lambda: gym.make("HexapodLeg-v1", n_steps=1)])
    if normalize:
        venv = M.make_vecnormalize(venv, **M.normalize_kwargs(hyper))
        venv.obs_rms.mean = np.linspace(-1, 1, venv.observation_space.shape[0])
        venv.obs_rms.var = np.linspace(0.5, 2, venv.observation_space.shape[0])
        M.save_normalization(venv, folder / M.NORMALIZATION_FILE)
    model = M.build_model("ppo", venv, hyper, seed=0)
    model.save(folder / "model.zip")
    record = {
        "algo": "ppo",
        "hyperparams": hyper,
        "env_id": "HexapodLeg-v1",
        "env_kwargs": {"control_mode": "gains"},
    }
    (tmp_path / "run" / "run.json").write_text(json.dumps(record))
    return folder, model, venv


def _inject(zip_path, marker):
    """Replace a serialized entry of an SB3 zip's pickled ``data`` by a payload."""
    with zipfile.ZipFile(zip_path) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    data = json.loads(entries["data"])
    blob = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
    data["observation_space"] = {":type:": "<class 'x'>", ":serialized:": blob}
    entries["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(zip_path, "w") as zf:
        for name, content in entries.items():
            zf.writestr(name, content)


def test_model_zip_is_loaded_without_unpickling_its_data(tmp_path):
    folder, model, _ = _model_folder(tmp_path)
    marker = tmp_path / "ran"
    _inject(folder / "model.zip", marker)
    env = gym.make("HexapodLeg-v1", n_steps=1)
    policy = M.load_trained_policy(folder / "model.zip", env)
    assert not marker.exists()  # our loader never read the pickled part
    obs, _ = env.reset(seed=0)
    normalized = np.clip((obs - policy.obs_rms.mean) / np.sqrt(policy.obs_rms.var + 1e-8), -10, 10)
    expected, _ = model.predict(normalized.astype(np.float32), deterministic=True)
    np.testing.assert_allclose(policy.predict(obs)[0], expected, rtol=1e-6)
    # the payload is live: SB3's own loader runs it (what the README's Trust note warns about)
    with pytest.raises(Exception):  # noqa: B017 - whatever SB3 makes of the fake space
        M.ALGORITHMS["ppo"].load(folder / "model.zip")
    assert marker.exists()


def test_pickled_normalisation_statistics_are_refused_not_opened(tmp_path, capsys):
    folder, _, _ = _model_folder(tmp_path)
    (folder / M.NORMALIZATION_FILE).unlink()
    marker = tmp_path / "ran"
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    argv = ["--policy", str(folder / "model.zip"), "--max-steps", "3", "--no-progress"]
    with pytest.raises(SystemExit) as exc:
        evaluate.main(argv)
    assert exc.value.code == 2 and "is a pickle" in capsys.readouterr().err
    assert not marker.exists()


def test_normalisation_statistics_round_trip_through_json(tmp_path):
    _, _, venv = _model_folder(tmp_path)
    venv.ret_rms.var = np.float64(3.25)
    M.save_normalization(venv, tmp_path / "s.json")
    state = M.load_normalization(tmp_path / "s.json", venv.observation_space.shape)
    again = M.make_vecnormalize(venv.venv, state)
    obs = np.random.default_rng(0).normal(size=(4, venv.observation_space.shape[0]))
    np.testing.assert_array_equal(again.normalize_obs(obs), venv.normalize_obs(obs))
    assert again.ret_rms.var == 3.25 and again.gamma == venv.gamma
    for key in ("clip_obs", "clip_reward", "epsilon", "norm_obs", "norm_reward"):
        assert getattr(again, key) == getattr(venv, key)
    bad = json.loads((tmp_path / "s.json").read_text())
    bad["obs_rms"]["var"][0] = -1.0
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(M.ModelError, match="var >= 0"):
        M.load_normalization(tmp_path / "bad.json")
    with pytest.raises(M.ModelError, match="shape"):
        M.load_normalization(tmp_path / "s.json", (3,))


def test_hyperparameter_strings_are_parsed_not_evaluated(tmp_path):
    value = M.parse_expression("dict(activation_fn=nn.Tanh, net_arch=[64, 64], log_std_init=-1.5)")
    assert value == {"activation_fn": torch.nn.Tanh, "net_arch": [64, 64], "log_std_init": -1.5}
    assert M.parse_expression("{'norm_obs': True, 'norm_reward': False}")["norm_reward"] is False
    marker = tmp_path / "ran"
    for hostile in (
        f"__import__('pathlib').Path('{marker}').touch()",
        "dict(a=nn.Module.__subclasses__())",
        "dict(a=os.system)",
        "[x for x in ()]",
    ):
        with pytest.raises(M.ModelError):
            M.parse_expression(hostile)
    assert not marker.exists()


def _tiny_run(tmp_path, steps=130):
    config = tmp_path / "c.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "HexapodLeg-v1": {**HYPER, "normalize": True},
                T.TRAIN_SECTION: {"eval_freq": 1000, "eval_episodes": 1, "checkpoint_freq": 64},
            }
        )
    )
    argv = ["--timesteps", str(steps), "--out", str(tmp_path / "run"), "--config", str(config)]
    argv += ["--no-progress", "--env-kwarg", "n_steps=1", "--test-episodes", "1"]
    T.main(argv)
    return argv, tmp_path / "run"


@pytest.mark.slow
def test_run_folder_is_pickle_free_and_manifest_names_stay_inside(tmp_path, capsys):
    argv, out = _tiny_run(tmp_path)
    assert not list(out.rglob("*.pkl"))
    latest = out / "checkpoints" / "latest.json"
    state_path = out / "checkpoints" / json.loads(latest.read_text())["checkpoint"] / "state.json"
    state = json.loads(state_path.read_text())
    assert set(state["rng"]) == {"python", "numpy", "torch", "action_space"}
    resume = [*argv[:1], "200", *argv[2:], "--resume"]
    latest.write_text(json.dumps({"checkpoint": "../../elsewhere", "timesteps": 0}))
    with pytest.raises(SystemExit) as exc:
        T.main(resume)
    assert exc.value.code == 2 and "inside the run folder" in capsys.readouterr().err
    # a hostile name inside a checkpoint makes it not intact: never followed, the older one used
    latest.write_text(json.dumps({"checkpoint": state_path.parent.name, "timesteps": 192}))
    state["files"]["model"] = "../../../model.zip"
    state_path.write_text(json.dumps(state))
    T.main(resume)
    printed = capsys.readouterr().out
    assert "inside the run folder" in printed and "resuming from step_128" in printed


def test_rng_state_round_trips_through_json():
    class _Model:
        action_space = gym.spaces.Box(-1, 1, (3,))

    model = _Model()
    model.action_space.seed(5)
    state = json.loads(json.dumps(T._rng_state(model)))

    def draw():  # SB3 draws from the legacy global numpy generator
        legacy = np.random.rand()  # noqa: NPY002
        return random.random(), legacy, torch.rand(1).item(), model.action_space.sample()

    first = draw()
    T._set_rng_state(model, state)
    again = draw()
    assert first[:3] == again[:3]
    np.testing.assert_array_equal(first[3], again[3])
