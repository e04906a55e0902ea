"""Errors instead of tracebacks, and run records that cannot size the machine (issue 22, items 6
and 10): each case of the audit is an argparse-style error with exit 2 before any work, or a
corrupted checkpoint skipped for the newest intact one; a ``run.json`` cannot make the loader
allocate a giant network, nor its weights file set anything the architecture does not declare.

"Unwritable" is made real for root (the tests run as root, so ``chmod`` would not stop them): an
existing file as the folder, a folder under a file, or a folder under ``/proc``. One tiny run is
trained per module (as in tests/test_hardening_files.py) and copied for each resume case.
"""

from __future__ import annotations

import json
import shutil
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

import hexapod_env  # noqa: F401
from hexapod_env.baselines import models as M
from hexapod_env.eval import evaluate
from hexapod_env.train import train as T
from hexapod_env.train.run_folder import find_checkpoint

HYPER = {"n_timesteps": 130, "n_steps": 64, "batch_size": 32, "policy_kwargs": "dict(net_arch=[8])"}
KEPT = sorted(Path(__file__).resolve().parents[1].glob("baselines/trained/*/model.zip"))


def _config(tmp_path: Path) -> Path:
    config = tmp_path / "tiny.yaml"
    if not config.exists():
        config.write_text(
            yaml.safe_dump(
                {
                    "HexapodLeg-v1": {**HYPER, "normalize": True},
                    T.TRAIN_SECTION: {"eval_freq": 1000, "eval_episodes": 1, "checkpoint_freq": 64},
                }
            )
        )
    return config


def _argv(tmp_path: Path, out: Path | str, *extra: str) -> list[str]:
    argv = ["--timesteps", "130", "--out", str(out), "--config", str(_config(tmp_path))]
    return [*argv, "--no-progress", "--env-kwarg", "n_steps=1", "--test-episodes", "1", *extra]


def _exit(main, argv, capsys) -> tuple[int, str]:
    """(exit code, stderr) of a command that must stop with a message, not a traceback."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return exc.value.code, captured.err


@pytest.fixture
def a_file(tmp_path) -> Path:
    path = tmp_path / "file"
    path.write_text("not a folder")
    return path


# an output folder that cannot be written, even by root: (how, path under tmp_path, message)
UNWRITABLE = {
    "an existing file": ("file", "exists and is not a folder"),
    "a parent that is a file": ("file/out", "is a file, not a folder"),
    "a folder under /proc": ("/proc/hexapod_env_out/run", "not writable"),
}


def _unwritable(tmp_path: Path, a_file: Path, how: str) -> tuple[Path, str]:
    name, message = UNWRITABLE[how]
    return (Path(name) if name.startswith("/") else tmp_path / name), message


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if any work starts (an env made, a model built, a study or sweep run)."""

    def refuse(*args, **kwargs):
        raise AssertionError("work started before the command checked its arguments")

    monkeypatch.setattr(gym, "make", refuse)
    monkeypatch.setattr(T, "load_config", refuse)
    import hexapod_env.eval.studies.law_study as law
    import hexapod_env.train.sweep as sweep

    monkeypatch.setattr(law, "run_study", refuse)
    monkeypatch.setattr(sweep, "run_sweep", refuse)
    return refuse


# --- item 6: hexapod_env.train.train --------------------------------------------------------------
@pytest.mark.parametrize("how", list(UNWRITABLE))
def test_train_out_that_cannot_be_written_is_an_error_before_training(
    tmp_path, a_file, capsys, no_work, how
):
    out, message = _unwritable(tmp_path, a_file, how)
    code, err = _exit(T.main, _argv(tmp_path, out), capsys)
    assert code == 2 and "--out" in err and message in err
    assert a_file.read_text() == "not a folder"


@pytest.mark.parametrize(
    ("flag", "value"),
    [("--seed", -1), ("--seed", 2**70), ("--test-seed", -5), ("--test-seed", 2**32)],
)
def test_train_seeds_out_of_range_are_errors_before_training(
    tmp_path, capsys, no_work, flag, value
):
    code, err = _exit(T.main, _argv(tmp_path, tmp_path / "run", flag, str(value)), capsys)
    assert code == 2 and f"{flag} {value}" in err and "[0, 4294967295]" in err
    assert not (tmp_path / "run").exists()


# --- item 6: the other commands ------------------------------------------------------------------
@pytest.mark.parametrize(("seed", "episodes"), [(-1, 1), (2**32 - 1, 2)])
def test_evaluate_seeds_out_of_range_are_errors(capsys, no_work, seed, episodes):
    argv = ["--seed", str(seed), "--episodes", str(episodes), "--no-plots", "--no-progress"]
    code, err = _exit(evaluate.main, argv, capsys)
    assert code == 2 and f"--seed {seed}" in err and "2**32 - 1" in err


def test_render_walk_fps_zero_is_an_error(tmp_path, capsys, no_work):
    from hexapod_env.eval.studies import render_walk

    argv = ["--fps", "0", "--out", str(tmp_path / "pics"), "--no-video"]
    code, err = _exit(render_walk.main, argv, capsys)
    assert code == 2 and "--fps must be >= 1" in err
    with pytest.raises(ValueError, match="fps must be an integer >= 1"):
        render_walk.render_walk(tmp_path / "pics", fps=0, video=False)


@pytest.mark.parametrize("how", list(UNWRITABLE))
def test_render_walk_out_that_cannot_be_written_is_an_error(tmp_path, a_file, capsys, no_work, how):
    from hexapod_env.eval.studies import render_walk

    out, message = _unwritable(tmp_path, a_file, how)
    code, err = _exit(render_walk.main, ["--out", str(out), "--no-video"], capsys)
    assert code == 2 and "--out" in err and message in err


@pytest.mark.parametrize("how", list(UNWRITABLE))
def test_sweep_out_that_cannot_be_written_is_an_error_before_ray(
    tmp_path, a_file, capsys, no_work, monkeypatch, how
):
    from hexapod_env.train import ray_runtime, sweep

    monkeypatch.setattr(ray_runtime, "local_runtime_environment", lambda address: None)
    out, message = _unwritable(tmp_path, a_file, how)
    config = Path(sweep.__file__).parent / "sweeps"
    config = next(iter(sorted(config.glob("*.yaml"))))
    code, err = _exit(sweep.main, ["--config", str(config), "--out", str(out)], capsys)
    assert code == 2 and "--out" in err and message in err


@pytest.mark.parametrize("how", list(UNWRITABLE))
@pytest.mark.parametrize("flag", ["--tuned-dir", "--out"])
def test_tune_baselines_folders_that_cannot_be_written_are_errors_before_tuning(
    tmp_path, a_file, capsys, no_work, how, flag
):
    from hexapod_env.train import tune_baselines

    bad, message = _unwritable(tmp_path, a_file, how)
    folders = {"--tuned-dir": tmp_path / "tuned", "--out": tmp_path / "sweeps", flag: bad}
    argv = ["--controller", "paper", "--scenario", "nominal", "--trials", "1", "--grid-trials", "1"]
    argv += [item for pair in folders.items() for item in (pair[0], str(pair[1]))]
    code, err = _exit(tune_baselines.main, argv, capsys)
    assert code == 2 and flag in err and message in err


def test_law_study_reps_zero_is_an_error_before_the_study(tmp_path, capsys, no_work):
    from hexapod_env.eval.studies import law_study

    argv = ["--reps", "0", "--out", str(tmp_path / "study"), "--scenario", "nominal"]
    code, err = _exit(law_study.main, argv, capsys)
    assert code == 2 and "--reps must be >= 1" in err


def test_law_study_tuned_dir_that_is_missing_or_empty_is_an_error_before_the_study(
    tmp_path, capsys, no_work
):
    """--tuned-dir /nonexistent used to exit 0 having run only the built-in controller."""
    from hexapod_env.eval.studies import law_study

    argv = ["--out", str(tmp_path / "study"), "--scenario", "nominal", "--tuned-dir"]
    code, err = _exit(law_study.main, [*argv, str(tmp_path / "nowhere")], capsys)
    assert code == 2 and "no such folder" in err
    (tmp_path / "empty").mkdir()
    code, err = _exit(law_study.main, [*argv, str(tmp_path / "empty")], capsys)
    assert code == 2 and "has no tuned file for ['kinematic-readme'" in err
    assert not (tmp_path / "study").exists()


@pytest.mark.parametrize("how", list(UNWRITABLE))
def test_law_study_out_that_cannot_be_written_is_an_error_before_the_study(
    tmp_path, a_file, capsys, no_work, how
):
    from hexapod_env.eval.studies import law_study

    out, message = _unwritable(tmp_path, a_file, how)
    code, err = _exit(law_study.main, ["--out", str(out), "--scenario", "nominal"], capsys)
    assert code == 2 and "--out" in err and message in err


@pytest.mark.parametrize(
    "damage",
    [
        lambda r: r.pop("config"),
        lambda r: r.pop("env_kwargs"),
        lambda r: r["env_kwargs"].pop("control_mode"),
        lambda r: r.update(algo=None),
        lambda r: r.pop("seed"),
    ],
    ids=["no config", "no env_kwargs", "no control_mode", "algo null", "no seed"],
)
def test_convert_run_with_an_incomplete_old_record_is_an_error(tmp_path, capsys, damage):
    from hexapod_env.train import convert_run

    source = tmp_path / "old"
    (source / "best").mkdir(parents=True)
    (source / "best" / "model.zip").write_bytes(b"a model")
    record = {
        "env_id": "HexapodLeg-v1",
        "algo": "ppo",
        "seed": 1,
        "n_envs": 1,
        "timesteps": 64,
        "env_kwargs": {"control_mode": "gains"},
        "config": {"policy_kwargs": {"net_arch": [64, 64]}},
    }
    damage(record)
    (source / "run.json").write_text(json.dumps(record))
    argv = [str(source / "best"), "--trust-pickle", "--out", str(tmp_path / "new")]
    code, err = _exit(convert_run.main, argv, capsys)
    assert code == 2 and "not a complete run record" in err and "nothing converted" in err
    assert not (tmp_path / "new").exists()


def test_wrappers_with_an_unknown_env_kwarg_is_an_error(capsys):
    from hexapod_env import wrappers

    code, err = _exit(wrappers.main, ["--env-kwarg", "bogus=1"], capsys)
    assert code == 2 and "bogus" in err


# --- item 6: corrupted checkpoints fall back to the newest intact one --------------------------
@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A finished tiny run (never modified: each test works on a copy); checkpoints step_128
    and step_192 kept, latest.json naming step_192."""
    base = tmp_path_factory.mktemp("trained")
    T.main(_argv(base, base / "run"))
    return base / "run"


@pytest.fixture
def run(trained, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(trained, out, symlinks=True)
    (out / T.LOCK_FILE).unlink(missing_ok=True)
    return out


def _edit_json(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


STATE_DAMAGE = {
    "rng a string": lambda s: s.update(rng="x"),
    "rng missing": lambda s: s.pop("rng"),
    "numpy rng cut": lambda s: s["rng"].update(numpy=[1, 2]),
    "torch rng overflow": lambda s: s["rng"].update(torch=[999] * 5),
    "python rng cut": lambda s: s["rng"].update(python=[3]),
    "action space rng": lambda s: s["rng"].update(action_space={"bit_generator": "os.system"}),
    "n_updates a string": lambda s: s.update(n_updates="x"),
    "last_eval a string": lambda s: s.update(last_eval="x"),
    "best_return a string": lambda s: s.update(best_return="x"),
}
EVALUATIONS_DAMAGE = {
    "an entry without return": lambda e: e["history"][-1].pop("return"),
    "an entry without error_mm": lambda e: e["history"][-1].pop("error_mm"),
    "a baseline without return": lambda e: e["baseline"].pop("return"),
    "metrics not numbers": lambda e: e["history"][-1].update(metrics={"return": "x"}),
}


@pytest.mark.parametrize("damage", list(STATE_DAMAGE))
def test_a_corrupted_state_field_makes_the_checkpoint_not_intact(run, capsys, damage):
    _edit_json(run / "checkpoints/step_192/state.json", STATE_DAMAGE[damage])
    assert find_checkpoint(run).name == "step_128"
    assert "step_192, which is not intact" in capsys.readouterr().out


@pytest.mark.parametrize("damage", list(EVALUATIONS_DAMAGE))
def test_a_corrupted_evaluations_entry_makes_the_checkpoint_not_intact(run, capsys, damage):
    _edit_json(run / "checkpoints/step_192/evaluations.json", EVALUATIONS_DAMAGE[damage])
    assert find_checkpoint(run).name == "step_128"
    assert "step_192, which is not intact" in capsys.readouterr().out


def test_a_corrupted_run_evaluations_file_skips_the_learning_curve(run, capsys):
    _edit_json(run / "evaluations.json", EVALUATIONS_DAMAGE["a baseline without return"])
    (run / "learning_curve.png").unlink()
    T._learning_curve(run)
    assert "no learning curve" in capsys.readouterr().out
    assert not (run / "learning_curve.png").exists()


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


@pytest.mark.parametrize(
    "damage",
    [
        lambda out: _truncate(out / "checkpoints/step_192/model.zip"),
        lambda out: (out / "checkpoints/step_192/model.zip").write_bytes(b"PK\x05\x06" + bytes(18)),
        lambda out: _truncate(out / "checkpoints/step_192/vecnormalize.json"),
    ],
    ids=["model.zip truncated", "model.zip emptied", "vecnormalize.json truncated"],
)
def test_a_damaged_checkpoint_file_makes_the_checkpoint_not_intact(run, capsys, damage):
    damage(run)
    assert find_checkpoint(run).name == "step_128"
    assert "step_192, which is not intact" in capsys.readouterr().out


def test_resume_with_a_truncated_model_continues_from_the_previous_checkpoint(
    run, tmp_path, capsys
):
    _truncate(run / "checkpoints/step_192/model.zip")
    T.main([*_argv(tmp_path, run), "--resume"])
    out = capsys.readouterr().out
    assert "resuming from step_128, the newest intact checkpoint" in out
    assert "resuming" in out and "at 128 timesteps" in out
    assert json.loads((run / "checkpoints/latest.json").read_text())["timesteps"] == 192


def test_resume_with_a_corrupted_rng_state_continues_from_the_previous_checkpoint(
    run, tmp_path, capsys
):
    _edit_json(run / "checkpoints/step_192/state.json", STATE_DAMAGE["torch rng overflow"])
    T.main([*_argv(tmp_path, run), "--resume"])
    assert "at 128 timesteps from step_128" in capsys.readouterr().out


# --- item 10: untrusted run.json sizes and weights -----------------------------------------------
def _model_folder(tmp_path: Path, policy_kwargs: str = "dict(net_arch=[8])") -> Path:
    """best/model.zip and run.json of a tiny PPO run, written as hexapod_env.train.train writes
    them."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    folder = tmp_path / "run" / "best"
    folder.mkdir(parents=True)
    hyper = {**HYPER, "policy_kwargs": policy_kwargs}
    venv = DummyVecEnv([lambda: gym.make("HexapodLeg-v1", n_steps=1)])
    M.build_model("ppo", venv, hyper, seed=0).save(folder / "model.zip")
    record = {"algo": "ppo", "hyperparams": hyper, "env_kwargs": {"control_mode": "gains"}}
    (tmp_path / "run" / "run.json").write_text(json.dumps(record))
    return folder / "model.zip"


@pytest.fixture
def no_giant_layers(monkeypatch):
    """Fail (instead of allocating) if a linear layer of more than 10 million weights is built."""
    original = torch.nn.Linear.__init__

    def guarded(self, in_features, out_features, *args, **kwargs):
        if in_features * out_features > 10_000_000:
            raise AssertionError(f"a {in_features} x {out_features} layer was allocated")
        original(self, in_features, out_features, *args, **kwargs)

    monkeypatch.setattr(torch.nn.Linear, "__init__", guarded)


@pytest.mark.parametrize(
    ("net_arch", "match"),
    [
        ("[100000, 100000]", "every layer width must be an integer in 1..4096"),
        ("dict(pi=[8], vf=[100000, 100000])", "vf: every layer width"),
        ("[4096, 4096]", "at most 20,000,000 are built"),
        ("[8, 8, 8, 8, 8, 8, 8, 8, 8]", "at most 8 layer widths"),
        ("[8.5]", "every layer width"),
    ],
)
def test_a_run_json_network_beyond_the_caps_is_refused_before_it_is_built(
    tmp_path, no_giant_layers, net_arch, match
):
    path = _model_folder(tmp_path)
    record = json.loads((path.parents[1] / "run.json").read_text())
    record["hyperparams"]["policy_kwargs"] = f"dict(net_arch={net_arch})"
    (path.parents[1] / "run.json").write_text(json.dumps(record))
    with pytest.raises(M.ModelError, match=match):
        M.load_trained_policy(path, gym.make("HexapodLeg-v1"))


def test_a_run_json_with_a_giant_network_is_an_evaluate_error(tmp_path, capsys, no_giant_layers):
    path = _model_folder(tmp_path)
    record = json.loads((path.parents[1] / "run.json").read_text())
    record["hyperparams"]["policy_kwargs"] = "dict(net_arch=[100000, 100000])"
    (path.parents[1] / "run.json").write_text(json.dumps(record))
    argv = ["--policy", str(path), "--max-steps", "2", "--no-plots", "--no-progress"]
    code, err = _exit(evaluate.main, argv, capsys)
    assert code == 2 and "1..4096" in err


def test_a_run_json_with_a_giant_rollout_buffer_allocates_none(tmp_path):
    path = _model_folder(tmp_path)
    record = json.loads((path.parents[1] / "run.json").read_text())
    record["hyperparams"]["n_steps"] = 10**12  # 10^12 x 50 floats if the buffer were made
    (path.parents[1] / "run.json").write_text(json.dumps(record))
    policy = M.load_trained_policy(path, gym.make("HexapodLeg-v1"))
    assert policy.model.rollout_buffer.buffer_size == 2


@pytest.mark.parametrize("kept", KEPT, ids=[p.parent.name for p in KEPT])
def test_the_kept_models_are_within_the_caps(kept):
    record = json.loads((kept.parent / "run.json").read_text())
    env = gym.make(record["env_id"], **record["env_kwargs"])
    policy = M.load_trained_policy(kept, env)
    size = sum(p.numel() for p in policy.model.policy.parameters())
    assert size < M.MAX_NETWORK_PARAMETERS / 100
    env.close()


def _replace_variables(path: Path, variables: dict) -> None:
    """Rewrite ``pytorch_variables.pth`` of an SB3 zip."""
    import io

    with zipfile.ZipFile(path) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    buffer = io.BytesIO()
    torch.save(variables, buffer)
    entries["pytorch_variables.pth"] = buffer.getvalue()
    with zipfile.ZipFile(path, "w") as zf:
        for name, content in entries.items():
            zf.writestr(name, content)


@pytest.mark.parametrize(
    "name",
    ["policy.log_std", "policy.action_net.weight", "policy.optimizer.param_groups", "_last_obs"],
)
def test_weights_named_outside_the_architecture_are_refused(tmp_path, name):
    path = _model_folder(tmp_path)
    env = gym.make("HexapodLeg-v1")
    model = M.build_model("ppo", env, {**HYPER}, inference=True)
    target = dict(model.policy.named_parameters()).get(name.removeprefix("policy."))
    tensor = torch.full_like(target, 7.0) if target is not None else torch.zeros(3)
    _replace_variables(path, {name: tensor})
    with pytest.raises(M.ModelError, match="the model declares"):
        M.load_trained_policy(path, env)


def test_declared_tensors_of_another_shape_are_refused(tmp_path):
    from stable_baselines3.common.vec_env import DummyVecEnv

    folder = tmp_path / "run" / "best"
    folder.mkdir(parents=True)
    hyper = {"n_timesteps": 10, "buffer_size": 100, "policy_kwargs": "dict(net_arch=[8])"}
    venv = DummyVecEnv([lambda: gym.make("HexapodLeg-v1", n_steps=1)])
    M.build_model("sac", venv, hyper, seed=0).save(folder / "model.zip")
    record = {"algo": "sac", "hyperparams": hyper, "env_kwargs": {"control_mode": "gains"}}
    (tmp_path / "run" / "run.json").write_text(json.dumps(record))
    env = gym.make("HexapodLeg-v1")
    policy = M.load_trained_policy(folder / "model.zip", env)  # log_ent_coef: declared, loaded
    assert policy.model.log_ent_coef.shape == (1,)
    _replace_variables(folder / "model.zip", {"log_ent_coef": torch.zeros(10**6)})
    with pytest.raises(M.ModelError, match=r"log_ent_coef must be a tensor of shape \(1,\)"):
        M.load_trained_policy(folder / "model.zip", env)


def test_kept_predictions_unchanged_by_the_checked_loader(tmp_path):
    """The loader that checks names and shapes loads the same numbers as before."""
    path = _model_folder(tmp_path)
    env = gym.make("HexapodLeg-v1")
    policy = M.load_trained_policy(path, env)
    saved = M.ALGORITHMS["ppo"].load(path, device="cpu")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(
        policy.model.predict(obs, deterministic=True)[0], saved.predict(obs, deterministic=True)[0]
    )
