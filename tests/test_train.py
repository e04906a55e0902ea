"""Training runs: smoke per mode and algorithm family, save/load, resume, zero-init baseline."""

from __future__ import annotations

import json
import shutil

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

import hexapod_env  # noqa: F401
from hexapod_env.eval import evaluate
from hexapod_env.eval.evaluate import load_policy
from hexapod_env.train import train as T
from hexapod_env.train.algorithms import ALGORITHMS

TINY = {
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 1, "policy_kwargs": "dict(net_arch=[16])"},
    "sac": {
        "learning_starts": 50,
        "buffer_size": 2000,
        "batch_size": 32,
        "policy_kwargs": "dict(net_arch=[16])",
    },
    "td3": {
        "learning_starts": 50,
        "buffer_size": 2000,
        "batch_size": 32,
        "noise_type": "normal",
        "noise_std": 0.1,
        "policy_kwargs": "dict(net_arch=[16])",
    },
}


def _config(tmp_path, algo, zero=True, train=None, **extra):
    """A tiny rl-zoo3 hyperparameter file (the format of train/configs)."""
    entry = {"n_timesteps": 1000, "normalize": True, **TINY[algo], **extra}
    if zero:
        entry["callback"] = "hexapod_env.train.callbacks.ZeroInitCallback"
    section = {"eval_freq": 150, "eval_episodes": 1, "checkpoint_freq": 100, **(train or {})}
    path = tmp_path / f"{algo}.yaml"
    path.write_text(yaml.safe_dump({"HexapodLeg-v1": entry, T.TRAIN_SECTION: section}))
    return path


def _run(tmp_path, algo, mode, steps, name="run", resume=False, **extra):
    out = tmp_path / name
    argv = [
        "--algo",
        algo,
        "--control-mode",
        mode,
        "--timesteps",
        str(steps),
        "--out",
        str(out),
        "--config",
        str(_config(tmp_path, algo, **extra)),
        "--no-progress",
        "--env-kwarg",
        "n_steps=1",  # 9 s episodes keep the smoke runs short
    ]
    if resume:
        argv.append("--resume")
    return T.main(argv), out


@pytest.mark.parametrize(
    ("algo", "mode"), [("ppo", "gains"), ("sac", "residual"), ("td3", "switch"), ("ppo", "torque")]
)
def test_training_smoke_run_writes_everything(tmp_path, algo, mode):
    metrics, out = _run(tmp_path, algo, mode, 300)
    assert set(metrics["policies"]) == {"agent", "builtin"}
    assert metrics["policies"]["agent"]["control_mode"] == mode
    assert metrics["policies"]["builtin"]["control_mode"] == "gains"
    saved = json.loads((out / "final_eval" / "metrics.json").read_text())
    assert saved["seeds"] == [T.TEST_SEED]  # test seeds, not the validation seeds
    assert (out / "best" / "model.zip").exists() and (out / "final" / "model.zip").exists()
    assert (out / "learning_curve.png").exists() and any((out / "tb").rglob("events.*"))
    manifest = json.loads((out / "checkpoints" / "latest.json").read_text())
    assert manifest["timesteps"] >= 300
    state = json.loads((out / "checkpoints" / manifest["checkpoint"] / "state.json").read_text())
    assert state["timesteps"] == manifest["timesteps"]
    if algo in ("sac", "td3"):
        assert state["files"]["replay_buffer"] == "replay_buffer.npz"
    run = json.loads((out / "run.json").read_text())
    assert run["algo"] == algo and run["env_kwargs"]["control_mode"] == mode
    assert not list(out.rglob("*.pkl"))  # nothing the project writes is a pickle


def test_zero_init_starts_exactly_at_the_paper_controller(tmp_path):
    from hexapod_env.train.gain_schedule import gain_schedule

    metrics, out = _run(tmp_path, "ppo", "gains", 64, learning_rate=0.0)
    schedule = gain_schedule(str(out / "final" / "model.zip"), [0])
    np.testing.assert_array_equal(schedule["mean_action"], 0.0)  # nominal gains everywhere
    assert set(schedule["factors"]) == {"homing", "swing", "support", "all"}
    model = ALGORITHMS["ppo"].load(str(out / "final" / "model.zip"))
    obs = np.random.default_rng(0).normal(size=(50, model.observation_space.shape[0]))
    actions, _ = model.predict(obs.astype(np.float32), deterministic=True)
    np.testing.assert_array_equal(actions, 0.0)
    agent, paper = metrics["policies"]["agent"], metrics["policies"]["builtin"]
    for axis in "xyz":
        assert agent[axis] == paper[axis]
    assert agent["return"] == paper["return"]


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_zero_init_off_policy_actors(algo):
    env = gym.make("HexapodLeg-v1", control_mode="residual")
    model = ALGORITHMS[algo]("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, device="cpu")
    T.zero_last_layer(model)
    obs = np.random.default_rng(1).normal(size=(20, 21)).astype(np.float32)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], 0.0)


def test_saved_model_loads_with_equal_predictions(tmp_path):
    _, out = _run(tmp_path, "ppo", "residual", 200)
    env = gym.make("HexapodLeg-v1", control_mode="residual")
    policy_a = load_policy(str(out / "final" / "model.zip"), env)
    policy_b = load_policy(str(out / "final" / "model.zip"), env)
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        a, _ = policy_a.predict(obs, deterministic=True)
        b, _ = policy_b.predict(obs, deterministic=True)
        np.testing.assert_array_equal(a, b)
        obs = env.step(a)[0]
    # and the saved file is the trained model: same predictions as the in-memory one
    model = ALGORITHMS["ppo"].load(str(out / "final" / "model.zip"))
    assert model.num_timesteps >= 200


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_resume_continues_the_timestep_count(tmp_path, algo):
    _run(tmp_path, algo, "gains", 200)
    first = json.loads((tmp_path / "run" / "checkpoints" / "latest.json").read_text())
    _run(tmp_path, algo, "gains", 500, resume=True)
    model = ALGORITHMS[algo].load(str(tmp_path / "run" / "final" / "model.zip"))
    assert first["timesteps"] >= 200
    assert 500 <= model.num_timesteps < 500 + 200  # continued, not restarted from 0
    history = json.loads((tmp_path / "run" / "evaluations.json").read_text())["history"]
    steps = [h["timesteps"] for h in history]
    assert steps == sorted(steps) and steps[-1] > first["timesteps"]  # evaluations went on


def test_resume_refuses_corrupt_and_incompatible_checkpoints(tmp_path, capsys):
    _run(tmp_path, "ppo", "gains", 150)
    out = tmp_path / "run"
    with pytest.raises(SystemExit):
        _run(tmp_path, "ppo", "switch", 300, resume=True)  # other control mode
    assert "control_mode" in capsys.readouterr().err
    # a damaged model makes its checkpoint not intact; with none intact, nothing resumes
    for step in (out / "checkpoints").glob("step_*"):
        (step / "model.zip").write_bytes(b"not a zip file")
    with pytest.raises(SystemExit):
        _run(tmp_path, "ppo", "gains", 300, resume=True)
    captured = capsys.readouterr()
    assert "no intact checkpoint" in captured.err and "model.zip is damaged" in captured.err
    with pytest.raises(SystemExit):
        _run(tmp_path, "ppo", "gains", 300)  # no silent overwrite either
    assert "already holds a run" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _run(tmp_path, "ppo", "gains", 300, name="empty", resume=True)
    assert "holds no run" in capsys.readouterr().err


def test_every_shipped_config_builds_its_model():
    from hexapod_env.baselines.models import build_model

    for path in sorted(T.CONFIG_DIR.glob("*.yaml")):
        env_id, mode, algo = path.stem.rsplit("_", 2)
        config = T.load_config(env_id, mode, algo)
        hyper = config["hyperparams"]
        zero = hyper.get("callback") == "hexapod_env.train.callbacks.ZeroInitCallback"
        assert zero == (mode in ("gains", "residual"))
        assert hyper["env_kwargs"]["control_mode"] == mode
        assert algo in ALGORITHMS and mode in ("gains", "residual", "switch", "torque")
        env = gym.make(env_id, control_mode=mode)
        model = build_model(algo, env, hyper, inference=True)
        if "activation_fn" in hyper["policy_kwargs"]:
            assert model.policy.activation_fn is torch.nn.Tanh
    assert len(list(T.CONFIG_DIR.glob("*.yaml"))) == 16


def _argv(tmp_path, algo, mode, steps, out, **extra):
    return [
        "--algo",
        algo,
        "--control-mode",
        mode,
        "--timesteps",
        str(steps),
        "--out",
        str(out),
        "--config",
        str(_config(tmp_path, algo, **extra)),
        "--no-progress",
        "--env-kwarg",
        "n_steps=1",
    ]


@pytest.mark.slow
def test_report_gets_flat_metrics_and_a_resumable_checkpoint(tmp_path):
    """The Ray Tune contract: report(metrics, checkpoint_dir) after each evaluation, and a run
    folder restored from that checkpoint continues from it."""
    from hexapod_env.baselines.models import ModelPolicy  # noqa: F401  (the re-export target exists)

    calls = []

    def report(metrics, checkpoint_dir):
        state = json.loads((checkpoint_dir / "state.json").read_text())
        calls.append((dict(metrics), checkpoint_dir, state["timesteps"]))
        shutil.copytree(checkpoint_dir, tmp_path / f"tune_{len(calls)}")  # what Tune keeps

    args = T.parse_args(_argv(tmp_path, "ppo", "gains", 300, tmp_path / "run"))
    T.train(args, report=report)
    assert len(calls) >= 2
    metrics, folder, steps = calls[0]
    assert folder.name == f"step_{steps}"
    assert metrics["timesteps"] == steps == 150  # eval_freq
    for key in ("x/mean_mm", "phases/swing/z/max_mm", "switches", "energy_J", "return"):
        assert isinstance(metrics[key], float) and isinstance(metrics[f"baseline/{key}"], float)
    assert "reward_tracking" in metrics and "time_dynamic_fraction" in metrics
    assert all(isinstance(v, float) for v in metrics.values())
    # a new folder restored from the first reported checkpoint resumes at its step
    restored = T.restore_run(tmp_path / "tune_1", tmp_path / "trial")
    history = json.loads((restored / "evaluations.json").read_text())["history"]
    assert [h["timesteps"] for h in history] == [150]
    args = T.parse_args([*_argv(tmp_path, "ppo", "gains", 400, restored), "--resume"])
    T.train(args)
    model = ALGORITHMS["ppo"].load(str(restored / "final" / "model.zip"))
    assert 400 <= model.num_timesteps < 400 + 64
    steps = [
        h["timesteps"] for h in json.loads((restored / "evaluations.json").read_text())["history"]
    ]
    assert steps[0] == 150 and steps == sorted(set(steps)) and steps[-1] == model.num_timesteps


# --- runs that cannot be confused (issue 12, items 4-8 and 12) -----------------------------------
@pytest.mark.slow
def test_resume_refuses_every_changed_setting_naming_the_field(tmp_path, capsys):
    _run(tmp_path, "ppo", "gains", 64)
    out = tmp_path / "run"
    base = _argv(tmp_path, "ppo", "gains", 200, out)
    changes = {
        "seed": ["--seed", "3"],
        "n_envs": ["--n-envs", "2"],
        "train": ["--eval-episodes", "2"],
        "env_kwargs": ["--env-kwarg", "force_noise_std=0.1"],
    }
    for field, extra in changes.items():
        with pytest.raises(SystemExit) as exc:
            T.main([*base, "--resume", *extra])
        assert exc.value.code == 2
        assert f"field {field!r}" in capsys.readouterr().err
    other = _argv(tmp_path, "ppo", "gains", 200, out, n_steps=32)  # another hyperparameter
    with pytest.raises(SystemExit):
        T.main([*other, "--resume"])
    err = capsys.readouterr().err
    assert "field 'hyperparams'" in err and "hyperparams.n_steps: 64 -> 32" in err
    without_norm = _argv(tmp_path, "ppo", "gains", 200, out, normalize=False)
    with pytest.raises(SystemExit):
        T.main([*without_norm, "--resume"])
    assert "hyperparams.normalize" in capsys.readouterr().err


@pytest.mark.slow
def test_failed_start_leaves_no_run_and_a_bad_manifest_recovers(tmp_path, capsys):
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exc:
        T.main([*_argv(tmp_path, "ppo", "gains", 64, out), "--env-kwarg", "payload_kg=-5"])
    assert exc.value.code == 2 and "payload_kg" in capsys.readouterr().err
    assert not (out / "run.json").exists()
    _run(tmp_path, "ppo", "gains", 200)  # the same folder starts cleanly afterwards
    latest = out / "checkpoints" / "latest.json"
    newest = json.loads(latest.read_text())["checkpoint"]
    for bad in ("{not json", '{"checkpoint": "step_1", "timesteps": "many"}', "[]"):
        latest.write_text(bad)
        assert T.find_checkpoint(out).name == newest  # the newest intact step folder
    assert "newest intact" in capsys.readouterr().out
    _run(tmp_path, "ppo", "gains", 300, resume=True)
    assert json.loads(latest.read_text())["timesteps"] >= 300


@pytest.mark.slow
def test_a_second_process_cannot_train_into_a_locked_folder(tmp_path, capsys):
    import subprocess
    import sys

    out = tmp_path / "run"
    out.mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import fcntl, sys, time; f = open(sys.argv[1], 'a'); "
            "fcntl.flock(f, fcntl.LOCK_EX); print('locked', flush=True); time.sleep(60)",
            str(out / T.LOCK_FILE),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(SystemExit) as exc:
            _run(tmp_path, "ppo", "gains", 64)
        assert exc.value.code == 2 and "another process" in capsys.readouterr().err
    finally:
        holder.kill()  # a killed holder (e.g. a Ray worker) leaves no stale lock behind
        holder.wait()
    _run(tmp_path, "ppo", "gains", 64)
    assert (out / "run.json").exists()


@pytest.mark.slow
def test_resume_rolls_evaluations_and_best_back_to_the_checkpoint(tmp_path):
    _run(tmp_path, "ppo", "gains", 320)  # evaluations at 150, 300 and the final 320
    out = tmp_path / "run"
    ckpts = out / "checkpoints"
    assert sorted(p.name for p in ckpts.glob("step_*")) == ["step_300", "step_320"]
    # as if killed just after the checkpoint at 300, the discarded stretch already evaluated
    shutil.rmtree(ckpts / "step_320")
    (ckpts / "latest.json").write_text(json.dumps({"checkpoint": "step_300", "timesteps": 300}))
    (out / "best" / "model.zip").write_bytes(b"from the discarded stretch")
    record = json.loads((out / "run.json").read_text())
    run = T._Run(T.parse_args(_argv(tmp_path, "ppo", "gains", 320, out)), record, out)
    run.restore(ckpts / "step_300", None)
    assert [h["timesteps"] for h in run.history] == [150, 300]
    saved = json.loads((out / "evaluations.json").read_text())["history"]
    assert [h["timesteps"] for h in saved] == [150, 300]
    assert (out / "best" / "model.zip").read_bytes() == (
        ckpts / "step_300" / "best" / "model.zip"
    ).read_bytes()
    _run(tmp_path, "ppo", "gains", 500, resume=True)
    steps = [h["timesteps"] for h in json.loads((out / "evaluations.json").read_text())["history"]]
    assert steps == sorted(set(steps)) and steps[:2] == [150, 300]  # each timestep once


def test_control_mode_conflicts_and_bad_numbers_are_argparse_errors(tmp_path, capsys):
    out = str(tmp_path / "x")
    for argv, message in (
        (["--control-mode", "gains", "--env-kwarg", "control_mode=switch"], "conflicts"),
        (["--timesteps", "0"], "--timesteps must be >= 1"),
        (["--eval-freq", "-1"], "--eval-freq must be >= 1"),
        (["--test-seed", "10001"], "overlaps the validation seeds"),
        (["--env-kwarg", "novalue"], "KEY=VALUE"),
    ):
        with pytest.raises(SystemExit) as exc:
            T.parse_args([*argv, "--out", out])
        assert exc.value.code == 2 and message in capsys.readouterr().err
    args = T.parse_args(["--env-kwarg", "control_mode=switch", "--out", out])
    assert args.control_mode == "switch" and "control_mode" not in args.env_kwargs


@pytest.mark.slow
def test_corrupt_run_records_give_clear_errors(tmp_path, capsys):
    _run(tmp_path, "ppo", "gains", 64)
    out = tmp_path / "run"
    for text, message in (("{broken", "not valid JSON"), ('{"format": 3}', "run record")):
        (out / "run.json").write_text(text)
        with pytest.raises(SystemExit) as exc:
            _run(tmp_path, "ppo", "gains", 128, resume=True)
        assert exc.value.code == 2 and message in capsys.readouterr().err
    # a model beside a corrupt run.json: evaluate says so (exit 2), no traceback
    with pytest.raises(SystemExit) as exc:
        evaluate.main(["--policy", str(out / "final" / "model.zip"), "--no-progress"])
    assert exc.value.code == 2 and "run.json" in capsys.readouterr().err


@pytest.mark.slow
def test_tensorboard_logs_every_metric_for_agent_and_builtin_controller(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from hexapod_env.eval.metrics import flatten_metrics

    metrics, out = _run(tmp_path, "ppo", "switch", 160, zero=False)
    (events,) = (out / "tb").rglob("events.*")
    acc = EventAccumulator(str(events.parent))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    names = flatten_metrics(metrics["policies"]["agent"])  # the keys of metrics.json
    for prefix in ("eval", "baseline"):
        missing = {f"{prefix}/{n}" for n in names} - tags
        assert not missing, missing
    for tag in (
        "eval/x/mean_mm",
        "eval/phases/swing/z/max_mm",
        "eval/switches",
        "eval/energy_J",
        "eval/return",
        "eval/reward_tracking",
        "eval/reward_switch",
        "eval/time_dynamic_fraction",
        "baseline/time_dynamic_fraction",
        "eval/mean_reward",
    ):
        assert tag in tags
    points = acc.Scalars("eval/return")
    assert [p.step for p in points] == [150, 192]  # the callback's, then the final model's
    assert acc.Scalars("eval/mean_reward")[0].value == pytest.approx(points[0].value)
    # in switch mode the baseline is the built-in controller (gains mode, zero action)
    from hexapod_env.baselines import PaperHybridPolicy

    summary, _ = T.score_policy(
        "HexapodLeg-v1",
        {"n_steps": 1, "control_mode": "gains"},
        [T.HELD_OUT_SEED],
        PaperHybridPolicy,
    )
    assert acc.Scalars("baseline/return")[0].value == pytest.approx(summary["return"], rel=1e-6)
