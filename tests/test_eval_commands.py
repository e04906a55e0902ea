"""Short end-to-end runs of the evaluation, Extenics and benchmark commands."""

from __future__ import annotations

import csv
import json

import pytest

from eval import bench, evaluate, extenics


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


def test_bench_quick_runs_every_section(tmp_path):
    result = bench.main(["--quick", "--json", str(tmp_path / "b.json")])
    assert result["controller"]["kernel_paper_1leg_us_per_leg_tick"] > 0
    assert result["physics"]["leg_loop_paper_ratio_to_bare_mj_step"] > 0
    assert result["envs"]["HexapodLeg-v1_gains_tick_over_bare_mj_step"] > 0
    assert "Ant-v5_steps_per_s" in result["envs"]
    assert json.loads((tmp_path / "b.json").read_text())["machine"]["mujoco"]
