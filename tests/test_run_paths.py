"""A run folder's files name no folder of the machine: the TensorBoard folder SB3 stores in every
saved model (the zip's ``data`` entry) is relative to the run folder, whether ``--out`` was given
absolute or relative; training still logs into ``<out>/tb``, resumed runs included."""

from __future__ import annotations

import json
import zipfile

import pytest
import yaml

import hexapod_env  # noqa: F401
from hexapod_env.train import train as T


def _argv(tmp_path, out, steps, *extra):
    entry = {
        "n_timesteps": 1000,
        "normalize": True,
        "n_steps": 64,
        "batch_size": 32,
        "n_epochs": 1,
        "policy_kwargs": "dict(net_arch=[16])",
        "callback": "hexapod_env.train.callbacks.ZeroInitCallback",
    }
    section = {"eval_freq": 100, "eval_episodes": 1, "checkpoint_freq": 100}
    config = tmp_path / "ppo.yaml"
    config.write_text(yaml.safe_dump({"HexapodLeg-v1": entry, T.TRAIN_SECTION: section}))
    return [
        *("--algo", "ppo", "--control-mode", "gains", "--timesteps", str(steps)),
        *("--out", str(out), "--config", str(config), "--no-progress"),
        *("--env-kwarg", "n_steps=1", "--test-episodes", "1"),
        *extra,
    ]


def _logs(out) -> dict[str, str]:
    logs = {}
    for path in sorted(out.rglob("model.zip")):
        with zipfile.ZipFile(path) as z:
            logs[path.relative_to(out).as_posix()] = json.loads(z.read("data"))["tensorboard_log"]
    return logs


@pytest.mark.slow
def test_saved_models_name_the_tensorboard_folder_relative_to_the_run(tmp_path, monkeypatch):
    out = tmp_path / "abs_run"  # an absolute --out
    T.main(_argv(tmp_path, out, 130))
    logs = _logs(out)
    assert {"best/model.zip", "final/model.zip"} <= set(logs)
    assert any(name.startswith("checkpoints/") for name in logs)
    assert set(logs.values()) == {"tb"}, logs
    first = sorted((out / "tb").rglob("events.*"))
    assert first  # SB3 logged where the run is, not in the working directory
    T.main(_argv(tmp_path, out, 260, "--resume"))  # the model's own folder was restored
    assert set(_logs(out).values()) == {"tb"}
    assert len(sorted((out / "tb").rglob("events.*"))) > len(first)
    assert not (tmp_path / "tb").exists()

    monkeypatch.chdir(tmp_path)  # a relative --out
    T.main(_argv(tmp_path, "runs/rel_run", 130))
    assert set(_logs(tmp_path / "runs" / "rel_run").values()) == {"tb"}
    assert any((tmp_path / "runs" / "rel_run" / "tb").rglob("events.*"))
    assert str(tmp_path) not in (tmp_path / "runs" / "rel_run" / "run.json").read_text()
