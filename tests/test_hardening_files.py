"""Run and sweep folders that cannot be turned against the user (issue 22, items 1, 3, 5, 7, 9),
end to end: each attack of the audit on a tiny run, refused or harmless, with no traceback, no
hang and no write outside the folder.

One tiny run is trained per module (130 timesteps asked; checkpoints at 0, 64, 128 and at 192,
where PPO's 64-step rollouts end it; the newest two, step_128 and step_192, kept) and copied for
each case; ``--resume`` with the same ``--timesteps`` trains nothing more and only writes the
run's outputs again.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from test_sweep import ray_env  # noqa: F401  (the fixture of the Ray driver test)

import hexapod_env  # noqa: F401
from hexapod_env.eval import evaluate
from hexapod_env.train import train as T

HYPER = {"n_timesteps": 130, "n_steps": 64, "batch_size": 32, "policy_kwargs": "dict(net_arch=[8])"}


def _argv(tmp_path: Path, out: Path, steps: int = 130) -> list[str]:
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
    argv = ["--timesteps", str(steps), "--out", str(out), "--config", str(config)]
    return [*argv, "--no-progress", "--env-kwarg", "n_steps=1", "--test-episodes", "1"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A finished tiny run (never modified: each test works on a copy)."""
    base = tmp_path_factory.mktemp("trained")
    T.main(_argv(base, base / "run"))
    return base / "run"


@pytest.fixture
def run(trained, tmp_path):
    """A copy of the tiny run, and its ``--resume`` command line."""
    out = tmp_path / "run"
    shutil.copytree(trained, out, symlinks=True)
    (out / T.LOCK_FILE).unlink(missing_ok=True)
    return out, [*_argv(tmp_path, out), "--resume"]


def _checkpoints(out: Path) -> list[str]:
    return sorted(p.name for p in (out / "checkpoints").iterdir() if p.name.startswith("step_"))


def _exit(argv, capsys, main=T.main) -> tuple[int, str]:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return exc.value.code, captured.err


# --- item 1: writes and reads follow symlinks -----------------------------------------------------
def test_a_linked_train_lock_is_refused_and_its_target_untouched(run, tmp_path, capsys):
    out, resume = run
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (out / T.LOCK_FILE).symlink_to(victim)
    code, err = _exit(resume, capsys)
    assert code == 2 and "train.lock: is a symbolic link" in err
    assert victim.read_text() == "precious"


@pytest.mark.parametrize("output", ["learning_curve.png", "evaluations.json", "best", "final_eval"])
def test_a_linked_output_is_refused_on_resume_and_its_target_untouched(
    run, tmp_path, capsys, output
):
    out, resume = run
    victim = tmp_path / "victim"
    if (out / output).is_dir():
        shutil.copytree(out / output, victim)
    else:
        victim.write_bytes(b"precious")
    before = sorted((p.name, p.read_bytes()) for p in victim.rglob("*") if p.is_file())
    before = before or victim.read_bytes()
    shutil.rmtree(out / output) if (out / output).is_dir() else (out / output).unlink()
    (out / output).symlink_to(victim)
    code, err = _exit(resume, capsys)
    assert code == 2 and f"{output} is a symlink" in err and "remove it" in err
    after = sorted((p.name, p.read_bytes()) for p in victim.rglob("*") if p.is_file())
    assert (after or victim.read_bytes()) == before


def test_a_dangling_learning_curve_link_creates_nothing(run, tmp_path, capsys):
    out, resume = run
    target = tmp_path / "created.png"
    (out / "learning_curve.png").unlink()
    (out / "learning_curve.png").symlink_to(target)
    code, _ = _exit(resume, capsys)
    assert code == 2 and not target.exists()
    (out / "learning_curve.png").unlink()  # without the link the same command resumes
    T.main(resume)
    assert (out / "learning_curve.png").stat().st_size > 1000 and not target.exists()


def _plant_outside_checkpoint(out: Path, tmp_path: Path, steps: int) -> Path:
    """A complete checkpoint outside the run folder, marked, claiming ``steps`` timesteps."""
    outside = tmp_path / "outside"
    shutil.copytree(out / "checkpoints" / "step_192", outside)
    state = json.loads((outside / "state.json").read_text())
    state["timesteps"] = steps
    (outside / "state.json").write_text(json.dumps(state))
    evals = json.loads((outside / "evaluations.json").read_text())
    evals["baseline"]["marker"] = "from outside"
    (outside / "evaluations.json").write_text(json.dumps(evals))
    (outside / "best" / "marker.txt").write_text("from outside")
    return outside


def _marked(out: Path) -> list[Path]:
    return [p for p in out.rglob("*") if p.is_file() and b"from outside" in p.read_bytes()] + list(
        out.rglob("marker.txt")
    )


def test_a_linked_step_folder_is_never_followed(run, tmp_path, capsys):
    out, resume = run
    outside = _plant_outside_checkpoint(out, tmp_path, 999)
    snapshot = sorted(
        (p.relative_to(outside), p.read_bytes()) for p in outside.rglob("*") if p.is_file()
    )
    (out / "checkpoints" / "step_999").symlink_to(outside, target_is_directory=True)
    manifest = {"checkpoint": "step_999", "timesteps": 999}
    (out / "checkpoints" / "latest.json").write_text(json.dumps(manifest))
    T.main(resume)
    printed = capsys.readouterr().out
    assert "step_999" in printed and "symlink" in printed and "resuming from step_192" in printed
    assert not _marked(out)  # nothing of the outside checkpoint was copied in
    # and nothing was written into it
    assert (
        sorted((p.relative_to(outside), p.read_bytes()) for p in outside.rglob("*") if p.is_file())
        == snapshot
    )


def test_a_linked_best_folder_in_a_checkpoint_is_not_copied_in(run, tmp_path, capsys):
    out, resume = run
    outside = _plant_outside_checkpoint(out, tmp_path, 192)
    shutil.rmtree(out / "checkpoints" / "step_192" / "best")
    (out / "checkpoints" / "step_192" / "best").symlink_to(outside / "best")
    T.main(resume)
    printed = capsys.readouterr().out
    assert "best is a symlink" in printed and "resuming from step_128" in printed
    assert not _marked(out)
    assert sorted(p.name for p in (outside / "best").iterdir()) == [
        "marker.txt",
        "model.zip",
        "vecnormalize.json",
    ]


def test_a_checkpoint_restored_from_elsewhere_with_a_link_is_refused(run, tmp_path):
    out, _ = run
    src = tmp_path / "restored"  # what Ray Tune hands back: a copy of a step folder
    shutil.copytree(out / "checkpoints" / "step_192", src)
    (src / "best" / "extra.json").symlink_to(tmp_path / "victim.json")
    with pytest.raises(T.TrainingError, match=r"extra\.json.*symlink"):
        T.restore_run(src, tmp_path / "trial")
    assert not (tmp_path / "trial" / "best").exists()


# --- item 7: FIFOs hang forever -------------------------------------------------------------------
@pytest.mark.timeout(60)
@pytest.mark.parametrize("fifo", ["run.json", "best/vecnormalize.json"])
def test_a_fifo_beside_a_model_does_not_block_evaluate(run, capsys, fifo):
    out, _ = run
    (out / fifo).unlink()
    os.mkfifo(out / fifo)
    argv = ["--policy", str(out / "best" / "model.zip"), "--max-steps", "3", "--no-progress"]
    code, err = _exit(argv, capsys, evaluate.main)
    assert code == 2 and f"{Path(fifo).name}: is a FIFO" in err


@pytest.mark.timeout(60)
def test_a_fifo_run_record_does_not_block_resume(run, capsys):
    out, resume = run
    (out / "run.json").unlink()
    os.mkfifo(out / "run.json")
    code, err = _exit(resume, capsys)
    assert code == 2 and "run.json is a fifo, not the file the run keeps there" in err


@pytest.mark.timeout(60)
def test_a_fifo_checkpoint_state_does_not_block_resume(run, capsys):
    out, resume = run
    (out / "checkpoints" / "step_192" / "state.json").unlink()
    os.mkfifo(out / "checkpoints" / "step_192" / "state.json")
    T.main(resume)  # that checkpoint is not intact: the one before it is used
    printed = capsys.readouterr().out
    assert "is a FIFO" in printed and "resuming from step_128" in printed


# --- item 5: untrusted YAML -----------------------------------------------------------------------
def _tuned_text(tmp_path: Path, **env_kwargs) -> Path:
    from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
    from hexapod_env.controllers import GAIN_NAMES

    tuned = TunedBaseline(
        name="t",
        env_id="HexapodLeg-v1",
        env_kwargs={"control_mode": "gains", "gain_range": 8.0},
        gain_factors=dict.fromkeys(GAIN_NAMES, 2.0),
    )
    return save_tuned(tuned, tmp_path / "t.yaml")


def _bomb_kwargs(levels: int = 9) -> str:
    """``env_kwargs.default_camera_config`` as an alias bomb (9 ** 9 values, ~1.5 KB)."""
    lines = ["  default_camera_config:", "    l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, levels):
        lines.append(f"    l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]")
    return "\n".join(lines) + "\n"


@pytest.mark.timeout(60)
def test_a_tuned_file_with_an_alias_bomb_is_refused_at_once(tmp_path, capsys):
    path = _tuned_text(tmp_path)
    text = path.read_text().replace("env_kwargs:\n", "env_kwargs:\n" + _bomb_kwargs(), 1)
    path.write_text(text)
    assert len(text.encode()) < 3000
    start = time.perf_counter()
    argv = ["--policy", f"tuned:{path}", "--max-steps", "3", "--no-progress"]
    code, err = _exit([*argv, "--out", str(tmp_path / "eval")], capsys, evaluate.main)
    assert code == 2 and "once its aliases are expanded" in err
    assert time.perf_counter() - start < 10
    assert not (tmp_path / "eval" / "metrics.json").exists()


def test_a_deeply_nested_tuned_file_is_an_error_not_a_recursion_error(tmp_path, capsys):
    path = _tuned_text(tmp_path)
    path.write_text(path.read_text() + "validation: " + "[" * 5000 + "]" * 5000 + "\n")
    code, err = _exit(["--policy", f"tuned:{path}", "--no-progress"], capsys, evaluate.main)
    assert code == 2 and "nested deeper than" in err


def test_a_tuned_gain_range_that_is_a_list_is_an_error_not_a_type_error(tmp_path, capsys):
    path = _tuned_text(tmp_path)
    path.write_text(path.read_text().replace("gain_range: 8.0", "gain_range: [8]"))
    code, err = _exit(["--policy", f"tuned:{path}", "--no-progress"], capsys, evaluate.main)
    assert code == 2 and "gain_range must be a finite number > 1, got [8]" in err


# --- item 3: no lock on a sweep folder ------------------------------------------------------------
def test_a_sweep_folder_held_by_a_driver_refuses_a_second_one(tmp_path, capsys, monkeypatch):
    from hexapod_env.train import sweep as S

    out = tmp_path / "sweep"
    out.mkdir()
    smoke = S.load_sweep(Path(S.__file__).parent / "sweeps" / "smoke.yaml")
    (out / "sweep.yaml").write_text(yaml.safe_dump(smoke.to_dict(), sort_keys=False))

    def no_ray(address):
        raise AssertionError("a second driver started Ray in a live sweep")

    monkeypatch.setattr(S, "_init_ray", no_ray)
    holder = subprocess.Popen(  # a live driver: it holds the folder's lock
        [
            sys.executable,
            "-c",
            "import sys, time; from hexapod_env.folder_files import lock_inside; "
            "l = lock_inside(sys.argv[1], 'sweep.lock'); print('locked', flush=True); "
            "time.sleep(60)",
            str(out),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        for argv in (["--out", str(out), "--resume"], ["--out", str(out), "--config", "x.yaml"]):
            code, err = _exit(argv, capsys, S.main)
            if "--resume" in argv:
                assert code == 2 and "live sweep" in err and f"pid {holder.pid}" in err
    finally:
        holder.kill()
        holder.wait()


@pytest.mark.slow
def test_a_second_resume_on_a_live_sweep_is_refused_and_the_sweep_finishes(tmp_path, ray_env):  # noqa: F811
    """The audit's case: ``--resume`` on a live sweep marked its trials ERROR for good."""
    from test_sweep import _driver, _results, _starts, _until, _wait

    config = tmp_path / "live.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "name": "live",
                "trainable": "gains",
                "num_samples": 3,
                "max_concurrent": 1,
                "search": {"algorithm": "random", "seed": 0},
                "train_seeds": [1],
                "validation_seeds": [2],
                "space": {"env_kwargs": {"n_steps": 1}},
            }
        )
    )
    out, log = tmp_path / "live", tmp_path / "live.log"
    first = _driver(["--config", str(config), "--out", str(out)], ray_env, log)
    _until(lambda: _starts(out), first, log, 180, "the first trial's start")
    log2 = tmp_path / "second.log"
    second = _driver(["--out", str(out), "--resume"], ray_env, log2)
    assert _wait(second, log2, 60) == 2, log2.read_text()
    text = log2.read_text()
    assert "live sweep" in text and f"pid {first.pid}" in text and "Traceback" not in text
    assert _wait(first, log, 240) == 0, log.read_text()[-3000:]
    assert len(_results(out)) == 3 and (out / "tuned" / "live.yaml").exists()
    assert json.loads((out / "sweep.lock").read_text()) == first.pid  # the first driver's


# --- item 9: disk full ----------------------------------------------------------------------------
def _full_disk_on(monkeypatch, needle: str) -> None:
    """Writes of files whose path holds ``needle`` fail as on a full disk (ENOSPC, raised where
    the written data is flushed to disk)."""
    from hexapod_env import folder_files

    sync = folder_files._sync

    def maybe_full(fd):
        if needle in os.readlink(f"/proc/self/fd/{fd}"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        sync(fd)

    monkeypatch.setattr(folder_files, "_sync", maybe_full)


def test_a_full_disk_stops_training_with_one_line_and_resumes(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    argv = _argv(tmp_path, out)
    _full_disk_on(monkeypatch, "step_128")
    code, err = _exit(argv, capsys)
    lines = err.strip().splitlines()
    assert code == 1 and len(lines) == 1, err
    assert "step_128.tmp/model.zip: cannot be written (the disk is full)" in lines[0]
    assert "kept: the checkpoint at 64 timesteps" in lines[0] and "--resume" in lines[0]
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]  # nothing half-written
    assert _checkpoints(out) == ["step_0", "step_64"]
    assert json.loads((out / "checkpoints" / "latest.json").read_text())["timesteps"] == 64
    monkeypatch.undo()
    T.main([*argv, "--resume"])
    assert json.loads((out / "final_eval" / "metrics.json").read_text())["seeds"] == [T.TEST_SEED]


@pytest.mark.parametrize("failing", ["metrics.json", "steps.csv", "phase_errors.png"])
def test_a_full_disk_leaves_no_partial_evaluation_output(tmp_path, capsys, monkeypatch, failing):
    out = tmp_path / "eval"
    argv = ["--policy", "paper", "--max-steps", "3", "--no-progress", "--out", str(out)]
    _full_disk_on(monkeypatch, failing)
    code, err = _exit(argv, capsys, evaluate.main)
    lines = err.strip().splitlines()
    assert code == 1 and len(lines) == 1, err
    assert f"{failing}: cannot be written (the disk is full)" in lines[0]
    written = sorted(p.name for p in out.iterdir())
    assert failing not in written and not [n for n in written if n.startswith(".")]
    assert all((out / n).stat().st_size > 0 for n in written)
    expected = {"metrics.json": [], "steps.csv": ["metrics.json"]}.get(failing)
    if expected is not None:
        assert written == expected
        assert (", ".join(expected) or "none of this evaluation's files") in lines[0]
