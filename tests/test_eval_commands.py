"""Short end-to-end runs of the evaluation, Extenics and benchmark commands."""

from __future__ import annotations

import csv
import json

import pytest

from hexapod_env.eval import evaluate
from hexapod_env.eval.studies import bench, extenics


def test_evaluate_writes_table_json_csv_and_plots(tmp_path, capsys):
    out = tmp_path / "eval"
    result = evaluate.main(
        [
            "--policy",
            "paper",
            "--policy",
            "dynamic",
            "--episodes",
            "2",
            "--seed",
            "3",
            "--max-steps",
            "300",
            "--out",
            str(out),
            "--no-progress",
            "--force-noise",
            "0.5",
            "--env-kwarg",
            "push_force=20.0",
        ]
    )
    printed = capsys.readouterr().out
    assert "paper" in printed and "dynamic" in printed and "support" in printed
    saved = json.loads((out / "metrics.json").read_text())
    assert saved == json.loads(json.dumps(result))
    assert saved["seeds"] == [3, 4]
    assert saved["env_kwargs"]["force_noise_std"] == 0.5
    for label in ("paper", "dynamic"):
        m = saved["policies"][label]
        assert set(m["x"]) == {"mean_mm", "max_mm"} and len(m["per_episode"]) == 2
        assert m["steps"] == 300
    assert saved["policies"]["paper"]["control_mode"] == "gains"
    assert saved["policies"]["dynamic"]["control_mode"] == "switch"
    with open(out / "steps.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * 300 and {"err_x", "active_law", "m_DnC"} <= set(rows[0])
    pngs = {p.name for p in out.glob("*.png")}
    assert {"paper_axes.png", "paper_trace3d.png", "dynamic_dsmt.png", "phase_errors.png"} <= pngs


def test_evaluate_rejects_unknown_policies(capsys):
    with pytest.raises(SystemExit) as exc:
        evaluate.main(["--policy", "does/not/exist.zip", "--max-steps", "5", "--no-progress"])
    assert exc.value.code == 2 and "neither a baseline" in capsys.readouterr().err


def test_extenics_rebuilds_the_matter_elements_from_runs(tmp_path):
    result = extenics.main(["--quick", "--json", str(tmp_path / "e.json")])
    raw = result["measurements"]
    assert set(raw) == {"kinematic", "dynamic"}
    for law in raw.values():
        assert all(v > 0 for v in law.values())
    # the paper's hand-made matter elements give the paper's decision
    assert result["decision_paper"] == {"support": "Dynamic control", "swing": "Kinematic control"}
    assert set(result["decision_measured"]) == {"support", "swing"}
    assert json.loads((tmp_path / "e.json").read_text())["decision_paper"]["swing"]


def test_bench_quick_runs_the_leg_sections(tmp_path):
    # the hexapod section: tests/test_hexapod_eval.py
    sections = ["--only", "controller", "physics", "envs"]
    result = bench.main(["--quick", *sections, "--json", str(tmp_path / "b.json")])
    assert "hexapod" not in result and not any(k.startswith("Hexapod-v0") for k in result["envs"])
    assert result["controller"]["kernel_paper_1leg_us_per_leg_tick"] > 0
    assert result["physics"]["leg_loop_paper_ratio_to_bare_mj_step"] > 0
    assert result["envs"]["HexapodLeg-v1_gains_tick_over_bare_mj_step"] > 0
    # issue 23's independent comparator, beside the replay: every control mode
    for mode in ("gains", "residual", "switch", "torque"):
        key = f"HexapodLeg-v1_{mode}_tick_over_bare_mj_step_held_ctrl"
        assert result["envs"][key] > 0
        assert result["envs"][f"HexapodLeg-v1_{mode}_bare_mj_step_us_held_ctrl"] > 0
    assert "Ant-v5_steps_per_s" in result["envs"]
    assert json.loads((tmp_path / "b.json").read_text())["machine"]["mujoco"]


def test_the_held_ctrl_comparator_on_the_hexapod():
    """Issue 23's independent comparator (env step loop against a bare ``mj_step`` loop from the
    same state, ctrl held), as the hexapod section reports it for every mode."""
    import gymnasium as gym

    env = gym.make("Hexapod-v0", control_mode="gains", walk_time=1.0)
    out = bench._held_ctrl_rates(env, "Hexapod-v0", "gains", steps=5, repeats=2)
    env.close()
    assert set(out) == {
        "Hexapod-v0_gains_env_us_per_tick_held_ctrl",
        "Hexapod-v0_gains_bare_mj_step_us_held_ctrl",
        "Hexapod-v0_gains_tick_over_bare_mj_step_held_ctrl",
    }
    assert all(value > 0 for value in out.values()), out


# --- hardening of the evaluation CLI (issue 12, items 2 and 12; issue 11 item 1) -----------------
def _exit2(argv, capsys) -> str:
    with pytest.raises(SystemExit) as exc:
        evaluate.main([*argv, "--no-progress"])
    assert exc.value.code == 2
    return capsys.readouterr().err


def test_a_policy_reading_its_env_is_scored_on_that_env():
    import gymnasium as gym

    from hexapod_env.baselines import PaperHybridPolicy
    from hexapod_env.train.train import score_policy

    kwargs = {"control_mode": "torque", "n_steps": 1}
    built_on, scored_on = gym.make("HexapodLeg-v1", **kwargs), gym.make("HexapodLeg-v1", **kwargs)
    with pytest.raises(ValueError, match="built on another env"):
        evaluate.run_episode(scored_on, PaperHybridPolicy(built_on), seed=0)
    # the training's evaluation builds the policy on the env it scores: same as
    # hexapod_env.eval.evaluate
    summary, flat = score_policy("HexapodLeg-v1", kwargs, [10_000], PaperHybridPolicy)
    ref = evaluate.evaluate(
        "HexapodLeg-v1", ("paper",), 1, 10_000, kwargs, progress=False, plots=False
    )["policies"]["paper"]
    assert summary["steps"] == ref["steps"] > 8 and flat["return"] == ref["return"]


def test_bad_cli_input_is_an_argparse_error_found_before_running(tmp_path, capsys):
    assert "--max-steps must be >= 1" in _exit2(["--max-steps", "0"], capsys)
    assert "must lie in the action space" in _exit2(["--policy", "constant:5"], capsys)
    assert "give 1 or 9 values" in _exit2(["--policy", "constant:1,1"], capsys)
    blocker = tmp_path / "file"
    blocker.write_text("")
    err = _exit2(["--out", str(blocker / "sub"), "--max-steps", "5"], capsys)
    assert "cannot be created" in err
    conflict = ["--control-mode", "gains", "--env-kwarg", "control_mode=switch"]
    assert "conflicts with --env-kwarg" in _exit2(conflict, capsys)
    assert "the env rejects" in _exit2(["--env-kwarg", "payload_kg=-1"], capsys)


def test_reused_out_is_cleared_and_metrics_json_is_strict(tmp_path):
    out = tmp_path / "eval"
    out.mkdir()
    (out / "oldpolicy_axes.png").write_bytes(b"stale")
    (out / "notes.txt").write_text("mine")
    evaluate.main(["--max-steps", "5", "--out", str(out), "--no-plots", "--no-progress"])
    assert not (out / "oldpolicy_axes.png").exists() and (out / "notes.txt").exists()

    def no_nan(token):
        raise AssertionError(f"bare {token} in metrics.json")

    saved = json.loads((out / "metrics.json").read_text(), parse_constant=no_nan)
    paper = saved["policies"]["paper"]
    assert paper["phases"]["support"]["x"]["mean_mm"] is None  # 5 steps never reach support
    assert paper["reward_tracking"] < 0 and 0.0 <= paper["time_dynamic_fraction"] <= 1.0


def test_tuned_baseline_file_runs_with_its_env_kwargs(tmp_path, capsys):
    from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
    from hexapod_env.controllers import GAIN_NAMES

    factors = dict.fromkeys(GAIN_NAMES, 2.0)
    tuned = TunedBaseline(
        name="t",
        env_id="HexapodLeg-v1",
        env_kwargs={"control_mode": "gains", "gain_range": 4.0, "variant": "improved"},
        gain_factors=factors,
    )
    path = save_tuned(tuned, tmp_path / "t.yaml")
    result = evaluate.main(
        ["--policy", f"tuned:{path}", "--max-steps", "20", "--no-progress", "--force-noise", "0.1"]
    )
    entry = result["policies"]["t"]
    assert entry["control_mode"] == "gains"
    assert entry["env_kwargs"]["variant"] == "improved" and entry["env_kwargs"]["gain_range"] == 4
    assert entry["env_kwargs"]["force_noise_std"] == 0.1  # the command line's scenario kwarg
    assert "variant='improved'" in _exit2(
        ["--policy", f"tuned:{path}", "--variant", "paper"], capsys
    )
    assert "acts in 'gains' mode" in _exit2(
        ["--policy", f"tuned:{path}", "--control-mode", "switch"], capsys
    )


def test_law_and_realism_flags_reach_the_env():
    from hexapod_env.eval.evaluate import main

    flags = "--policy builtin --law dynamic --mount rail --joint-friction 1,2"
    flags += " --actuator-delay-ticks 2 --max-steps 2 --no-plots --no-progress"
    result = main(flags.split())
    assert result["env_kwargs"]["law"] == "dynamic"
    assert result["env_kwargs"]["joint_friction"] == (1.0, 2.0)
    assert result["env_kwargs"]["actuator_delay_ticks"] == 2
    with pytest.raises(SystemExit) as exit_info:
        main(["--joint-friction", "1", "--max-steps", "2"])
    assert exit_info.value.code == 2
