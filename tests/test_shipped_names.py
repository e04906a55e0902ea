"""Shipped files by name from any folder (tuned files, kept models, rl-zoo3 configs), the console
scripts, and the names stored in the kept models' files (old ones still load, ``--update``
moves them)."""

from __future__ import annotations

import hashlib
import json
import shutil
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import cli
from hexapod_env.baselines import models as M
from hexapod_env.baselines import tuned as T
from hexapod_env.eval import policy_specs as S

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: pip's copy of tomli
    from pip._vendor import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


# --- tuned files ----------------------------------------------------------------------------------
def test_a_shipped_tuned_file_by_name_is_the_file_by_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # outside the checkout: its relative paths reach nothing
    names = T.tuned_names()
    assert names == sorted(p.stem for p in (ROOT / "baselines" / "tuned").glob("*.yaml"))
    assert "dynamic-readme" in names
    by_path = T.load_tuned(ROOT / "baselines" / "tuned" / "dynamic-readme.yaml")
    for spec in ("dynamic-readme", "dynamic-readme.yaml"):
        assert T.find_tuned(spec) == T.TUNED_DIR / "dynamic-readme.yaml"
        assert T.load_tuned(spec).to_dict() == by_path.to_dict()
    with pytest.raises(T.TunedBaselineError, match=r"no shipped one of that name.*paper-readme"):
        T.load_tuned("dynamic-nowhere")
    # a folder part is a path, never a shipped name
    with pytest.raises(T.TunedBaselineError, match="no tuned-baseline file"):
        T.load_tuned("elsewhere/dynamic-readme")


def test_an_existing_path_wins_over_a_shipped_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    import dataclasses

    own = dataclasses.replace(T.load_tuned("paper-readme"), name="mine")
    T.save_tuned(own, tmp_path / "dynamic-readme")  # a local file called like a shipped one
    assert T.find_tuned("dynamic-readme") == Path("dynamic-readme")
    assert T.load_tuned("dynamic-readme").name == "mine"
    assert S.resolve_policy_spec("tuned:dynamic-readme") == "tuned:dynamic-readme"


# --- kept models ----------------------------------------------------------------------------------
def test_kept_models_by_name():
    names = M.kept_model_names()
    folders = [p.parent.name for p in (ROOT / "baselines" / "trained").glob("*/model.zip")]
    assert names == sorted(folders) and "ppo_gains_s1" in names and "hexapod_gains_s0" in names
    assert M.find_kept_model("ppo_gains_s1") == M.TRAINED_DIR / "ppo_gains_s1" / "model.zip"
    with pytest.raises(M.ModelError, match=r"no kept model 'ppo_nothing'.*ppo_switch_s5"):
        M.find_kept_model("ppo_nothing")


def test_policy_specs_resolve_shipped_names_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = str(M.TRAINED_DIR / "ppo_gains_s1" / "model.zip")
    assert S.resolve_policy_spec("model:ppo_gains_s1") == model
    assert S.resolve_policy_spec("ppo_gains_s1") == model
    assert S.resolve_policy_spec("tuned:dynamic-readme") == (
        f"tuned:{T.TUNED_DIR / 'dynamic-readme.yaml'}"
    )
    for unchanged in ("paper", "builtin", "constant:0.5", "tuned:", "tuned:nowhere", "nowhere"):
        assert S.resolve_policy_spec(unchanged) == unchanged
    # a bare name that is an existing path stays the path
    (tmp_path / "ppo_gains_s1.zip").write_bytes(b"")
    assert S.resolve_policy_spec("ppo_gains_s1") == "ppo_gains_s1"
    assert S.resolve_policy_spec("model:ppo_gains_s1") == model
    assert S.policy_mode("model:ppo_switch_s1", None) == "switch"
    env = gym.make("HexapodLeg-v1")
    with pytest.raises(M.ModelError, match="no kept model 'nope'"):
        S.load_policy("model:nope", env)
    with pytest.raises(ValueError, match=r"model:<name>: hexapod_gains_s0"):
        S.load_policy("nowhere", env)
    env.close()


def test_evaluate_takes_tuned_files_and_kept_models_by_name(tmp_path, monkeypatch, capsys):
    from hexapod_env.eval.evaluate import main

    monkeypatch.chdir(tmp_path)
    common = ["--max-steps", "3", "--no-plots", "--no-progress"]
    by_name = main(["--policy", "tuned:dynamic-readme", "--policy", "model:ppo_gains_s1", *common])
    shipped = ROOT / "baselines"
    by_path = main(
        [
            "--policy",
            f"tuned:{shipped / 'tuned' / 'dynamic-readme.yaml'}",
            "--policy",
            str(shipped / "trained" / "ppo_gains_s1" / "model.zip"),
            *common,
        ]
    )
    assert list(by_name["policies"]) == ["dynamic-readme", "trained-ppo_gains_s1"]
    for label, summary in by_name["policies"].items():
        assert summary["return"] == by_path["policies"][label]["return"]
        assert summary["x"]["mean_mm"] == by_path["policies"][label]["x"]["mean_mm"]
    # a kept model by its bare name, without --env: the env its run.json names
    hexapod = main(["--policy", "hexapod_gains_s0", "--max-steps", "1", "--no-plots"])
    assert hexapod["env"] == "Hexapod-v0"
    assert "hexapod_gains_s0" in capsys.readouterr().err  # says what it was trained with


# --- rl-zoo3 configs ------------------------------------------------------------------------------
def test_config_path_prints_a_shipped_config(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    configs = ROOT / "train" / "configs"
    assert cli.config_names() == sorted(p.stem for p in configs.glob("*.yaml"))
    assert cli.config_path(["HexapodLeg-v1_gains_ppo"]) == 0
    printed = Path(capsys.readouterr().out.strip())
    assert printed.is_absolute()
    assert printed.read_bytes() == (configs / "HexapodLeg-v1_gains_ppo.yaml").read_bytes()
    assert cli.find_config("Hexapod-v0_gains_ppo.yaml").name == "Hexapod-v0_gains_ppo.yaml"
    assert cli.config_path(["--list"]) == 0
    assert capsys.readouterr().out.split() == cli.config_names()
    with pytest.raises(SystemExit) as exit_info:
        cli.config_path(["HexapodLeg-v9_gains_ppo"])
    assert exit_info.value.code == 2
    assert "HexapodLeg-v1_switch_td3" in capsys.readouterr().err


# --- console scripts ------------------------------------------------------------------------------
def test_console_scripts_run_the_commands_modules():
    import importlib.util

    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert set(scripts) == {*cli.COMMANDS, "hexapod-config-path"}
    for script, target in scripts.items():
        module, _, attr = target.partition(":")
        assert module == "hexapod_env.cli" and callable(getattr(cli, attr)), script
        if script in cli.COMMANDS:
            doc = f"``{script}``: ``python -m {cli.COMMANDS[script]}``."
            assert getattr(cli, attr).__doc__ == doc
            spec = importlib.util.find_spec(cli.COMMANDS[script])
            source = Path(spec.origin).read_text()
            assert "\ndef main(" in source and 'if __name__ == "__main__":' in source, script


def test_a_console_script_exits_0_when_main_returns_its_result(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    # main() returns the metrics (a dict): sys.exit(dict) would print it and exit 1
    argv = ["--max-steps", "1", "--no-plots", "--no-progress", "--out", "out"]
    assert cli.run_command("hexapod_env.eval.evaluate", argv) == 0
    assert json.loads((tmp_path / "out" / "metrics.json").read_text())["env"] == "HexapodLeg-v2"
    monkeypatch.setattr("sys.argv", ["hexapod-evaluate", "--episodes", "0"])
    with pytest.raises(SystemExit) as exit_info:
        cli.evaluate()
    assert exit_info.value.code == 2
    assert "hexapod-evaluate: error: --episodes must be >= 1" in capsys.readouterr().err


# --- names stored in the kept models' files -------------------------------------------------------
def _zip_data(path: Path) -> dict:
    with zipfile.ZipFile(path) as z:
        return json.loads(z.read("data"))


def test_kept_models_store_current_names_and_their_hashes():
    for name in M.kept_model_names():
        folder = M.TRAINED_DIR / name
        record = json.loads((folder / "run.json").read_text())
        callback = record["hyperparams"].get("callback")
        assert callback in (None, "hexapod_env.train.callbacks.ZeroInitCallback"), name
        log = _zip_data(folder / "model.zip")["tensorboard_log"]
        assert not Path(log).is_absolute(), (name, log)
        if "converted_from" in record:
            digest = hashlib.sha256((folder / "model.zip").read_bytes()).hexdigest()
            assert record["converted_from"]["model_sha256"] == digest, name


def test_a_kept_model_with_the_old_callback_name_loads_and_updates(tmp_path):
    from hexapod_env.train import train as TR
    from hexapod_env.train.convert_run import update_run

    folder = tmp_path / "ppo_gains_s1"
    shutil.copytree(M.TRAINED_DIR / "ppo_gains_s1", folder)
    record = json.loads((folder / "run.json").read_text())
    record["hyperparams"]["callback"] = "train.callbacks.ZeroInitCallback"  # as shipped before
    record["converted_from"]["model_sha256"] = "0" * 64
    (folder / "run.json").write_text(json.dumps(record, indent=2))
    env = gym.make("HexapodLeg-v1", **record["env_kwargs"])
    old = M.load_trained_policy(folder / "model.zip", env)
    shipped = M.load_trained_policy(M.TRAINED_DIR / "ppo_gains_s1" / "model.zip", env)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(old.predict(obs)[0], shipped.predict(obs)[0])
    env.close()
    # train.train (--resume of such a run) reads both names
    for name in (
        "train.callbacks.ZeroInitCallback",
        "hexapod_env.train.callbacks.ZeroInitCallback",
    ):
        (callback,) = TR._callbacks({"callback": name})
        assert type(callback).__name__ == "ZeroInitCallback"
    changed = update_run(folder)
    assert [c.split(":")[0] for c in changed] == [
        "hyperparams.callback",
        "converted_from.model_sha256 recomputed",
    ]
    assert (folder / "run.json").read_bytes() == (
        M.TRAINED_DIR / "ppo_gains_s1" / "run.json"
    ).read_bytes()
    assert update_run(folder) == []


def test_an_absolute_tensorboard_folder_in_a_model_file_becomes_relative(tmp_path):
    from hexapod_env.train.convert_run import relative_tensorboard_log, update_run

    folder = tmp_path / "run"
    shutil.copytree(M.TRAINED_DIR / "ppo_switch_s1", folder)
    source = (folder / "model.zip").read_bytes()
    with zipfile.ZipFile(folder / "model.zip") as z:
        entries = {i.filename: z.read(i) for i in z.infolist()}
    data = json.loads(entries["data"])
    data["tensorboard_log"] = str(folder / "tb")  # what an older train.train stored
    with zipfile.ZipFile(folder / "model.zip", "w") as z:
        for name, body in entries.items():
            z.writestr(name, json.dumps(data, indent=4) if name == "data" else body)
    assert relative_tensorboard_log(source, folder) == source  # relative already: unchanged
    assert update_run(folder) == [
        "model.zip: tensorboard_log relative to the run folder",
        "converted_from.model_sha256 recomputed",
    ]
    assert _zip_data(folder / "model.zip")["tensorboard_log"] == "tb"
    record = json.loads((folder / "run.json").read_text())
    digest = hashlib.sha256((folder / "model.zip").read_bytes()).hexdigest()
    assert record["converted_from"]["model_sha256"] == digest
    env = gym.make("HexapodLeg-v1", control_mode="switch")
    M.load_trained_policy(folder / "model.zip", env)  # the tensors were copied as they were
    with zipfile.ZipFile(folder / "model.zip") as z:
        assert {i.filename: z.read(i) for i in z.infolist() if i.filename != "data"} == {
            k: v for k, v in entries.items() if k != "data"
        }
    env.close()


# --- sweep files ----------------------------------------------------------------------------------
def test_a_shipped_sweep_file_by_name(tmp_path, monkeypatch):
    import dataclasses

    from hexapod_env.train.sweep_file import SWEEPS_DIR, SweepError, load_sweep

    monkeypatch.chdir(tmp_path)
    assert SWEEPS_DIR == ROOT / "train" / "sweeps"
    by_path = load_sweep(ROOT / "train" / "sweeps" / "smoke.yaml")
    for name in ("smoke", "smoke.yaml"):
        by_name = load_sweep(name)
        assert by_name.source == str(SWEEPS_DIR / "smoke.yaml")
        assert dataclasses.replace(by_name, source="") == dataclasses.replace(by_path, source="")
    with pytest.raises(SweepError, match=r"no sweep file nowhere.*'smoke.yaml'"):
        load_sweep("nowhere")


def test_the_law_study_takes_kept_models_by_name(tmp_path, monkeypatch, capsys):
    pytest.importorskip("rliable")
    from hexapod_env.eval.studies import law_study

    seen = {}

    def fake_study(scenarios, models, *args, **kwargs):
        seen["models"] = models
        return {}

    monkeypatch.setattr(law_study, "run_study", fake_study)
    monkeypatch.setattr(law_study, "_write", lambda out, report: None)
    out = str(tmp_path / "out")
    law_study.main(["--model", "model:ppo_gains_s1", "--model", "ppo_switch_s2", "--out", out])
    assert seen["models"] == [
        str(M.find_kept_model("ppo_gains_s1")),
        str(M.find_kept_model("ppo_switch_s2")),
    ]
    with pytest.raises(SystemExit) as exit_info:
        law_study.main(["--model", "model:no_such_model", "--out", out])
    assert exit_info.value.code == 2
    assert "no such file (nor a kept model's name)" in capsys.readouterr().err
