"""Evaluation, pictures and benchmark of Hexapod-v0 (issue 9, items 4, 6, 7): the body metrics
on synthetic walks, ``hexapod_env.eval.evaluate`` on a short walk,
``hexapod_env.eval.studies.render_walk`` and the bench's hexapod section."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from hexapod_env.eval import evaluate
from hexapod_env.eval.metrics import (
    BODY_METRICS,
    aggregate_body_metrics,
    aggregate_leg_metrics,
    body_metrics,
    flatten_metrics,
    jsonable,
)

LEGS = ("front_left", "front_right", "middle_left", "middle_right", "rear_left", "rear_right")
# a short walk: 0.5 s standing, 1 s walking (75 agent steps)
SHORT = ["--env-kwarg", "walk_time=1.0", "--env-kwarg", "stand_time=0.5"]


def _walk(speed=0.1, heading=0.0, n=101, dt=0.02, stand=0.5, drift=0.0):
    """Synthetic samples: standing until ``stand``, then walking at ``speed`` along
    ``heading`` with a sideways drift rate ``drift`` (m/s)."""
    t = np.arange(n) * dt
    walking = np.clip(t - stand, 0.0, None)
    c, s = math.cos(heading), math.sin(heading)
    forward, side = speed * walking, drift * walking
    position = np.stack([c * forward - s * side, s * forward + c * side, np.full(n, 1.15)], 1)
    command = np.zeros((n, 3))
    command[t > stand + 1e-9, 0] = 0.1
    return t, position, np.full(n, heading), np.zeros(n), command, np.zeros(n, bool)


def test_body_metrics_of_a_known_walk():
    t, pos, yaw, tilt, cmd, fell = _walk(speed=0.09, heading=0.7, drift=0.01)
    pos[60, 2] += 0.012  # one bump up, one dip down
    pos[70, 2] -= 0.004
    tilt[80] = 3.0
    m = body_metrics(t, pos, yaw, tilt, cmd, fell, nominal_height=1.15, walk_start=0.5)
    assert set(m) == set(BODY_METRICS)
    assert m["walk_time_s"] == pytest.approx(1.5)
    assert m["distance_m"] == pytest.approx(0.09 * 1.5)  # along the heading, not world x
    assert m["forward_speed_mps"] == pytest.approx(0.09)
    assert m["command_speed_mps"] == pytest.approx(0.1)
    assert m["speed_error_mps"] == pytest.approx(-0.01)
    assert m["speed_error_fraction"] == pytest.approx(-0.1)
    assert m["lateral_drift_m"] == pytest.approx(0.015) == m["lateral_drift_max_m"]
    assert m["height_max_mm"] == pytest.approx(12.0) and m["height_min_mm"] == pytest.approx(-4.0)
    assert m["tilt_max_deg"] == 3.0 and m["yaw_drift_deg"] == pytest.approx(0.0)
    assert m["fell"] == 0.0 and math.isnan(m["fall_time_s"])


def test_body_metrics_falls_and_walks_that_never_started():
    t, pos, yaw, tilt, cmd, fell = _walk()
    fell[40:] = True
    m = body_metrics(t, pos, yaw, tilt, cmd, fell, 1.15, walk_start=0.5)
    assert m["fell"] == 1.0 and m["fall_time_s"] == pytest.approx(0.8)
    short = body_metrics(t[:20], pos[:20], yaw[:20], tilt[:20], cmd[:20], fell[:20], 1.15, 0.5)
    assert math.isnan(short["distance_m"]) and math.isnan(short["tilt_max_deg"])
    with pytest.raises(ValueError, match="one entry per sample"):
        body_metrics(t, pos[:-1], yaw, tilt, cmd, fell, 1.15)


def test_body_metrics_aggregate_to_the_worst_episode():
    runs = []
    for speed, bump in ((0.1, 0.01), (0.08, -0.02)):
        t, pos, yaw, tilt, cmd, fell = _walk(speed=speed)
        pos[50, 2] += bump
        runs.append(body_metrics(t, pos, yaw, tilt, cmd, fell, 1.15, 0.5))
    t, pos, yaw, tilt, cmd, fell = (a[:20] for a in _walk())
    fell[5:] = True  # fell while standing, the episode ended: no walk
    runs.append(body_metrics(t, pos, yaw, tilt, cmd, fell, 1.15, 0.5))
    agg = aggregate_body_metrics(runs)
    assert agg["falls"] == 1.0
    assert agg["height_min_mm"] == pytest.approx(-20.0) and agg["height_max_mm"] == pytest.approx(
        10.0
    )
    assert agg["forward_speed_mps"] == pytest.approx(0.09)  # the fallen episode left out
    assert agg["forward_speed_min_mps"] == pytest.approx(0.08)
    assert agg["speed_error_fraction_worst"] == pytest.approx(0.2)
    legs = aggregate_leg_metrics(
        [{"phases": {"swing": {"x": {"mean_mm": a, "max_mm": b}}}} for a, b in ((1, 5), (3, 2))]
    )
    assert legs["phases"]["swing"]["x"] == {"mean_mm": 2.0, "max_mm": 5.0}


@pytest.mark.slow
def test_evaluate_on_the_hexapod_writes_body_and_leg_metrics_and_figures(tmp_path, capsys):
    out = tmp_path / "eval"
    result = evaluate.main(["--env", "Hexapod-v0", "--policy", "paper", *SHORT, "--out", str(out)])
    printed = capsys.readouterr().out
    assert "distance m" in printed and "rear_right" in printed
    saved = json.loads((out / "metrics.json").read_text())
    assert saved == json.loads(json.dumps(jsonable(result)))
    paper = saved["policies"]["paper"]
    body = paper["body"]
    assert set(BODY_METRICS) - {"fell"} <= set(body) and "falls" in body
    assert body["falls"] == 0 and body["walk_time_s"] == pytest.approx(1.0)
    # the ramp to 0.1 m/s takes 1 s: ~5 cm, forward
    assert 0.02 < body["distance_m"] < 0.1
    assert body["forward_speed_mps"] == pytest.approx(body["distance_m"] / body["walk_time_s"])
    assert set(paper["legs"]) == set(LEGS)
    swung = 0
    for leg in paper["legs"].values():
        assert set(leg["phases"]) == {"swing", "support"}
        assert leg["phases"]["support"]["z"]["mean_mm"] > 0 and 0 < leg["contact_fraction"] <= 1
        swung += leg["phases"]["swing"]["z"]["mean_mm"] is not None  # null: it never swung
    assert swung >= 3  # a tripod has lifted
    assert paper["switches"] == sum(leg["switches"] for leg in paper["legs"].values())
    flat = flatten_metrics(paper)
    assert {"body/distance_m", "body/falls", "legs/rear_left/phases/support/z/mean_mm"} <= set(flat)
    with open(out / "steps.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6 * paper["steps"] and {"body_x", "tilt_deg", "cmd_vx"} <= set(rows[0])
    walked = float(rows[-1]["body_x"]) - float(rows[6 * 24]["body_x"])  # from t = 0.5 s
    assert walked == pytest.approx(body["distance_m"], abs=1e-3)
    for suffix in ("body_xy", "height_tilt", "gait", "dsmt", "axes"):
        assert (out / f"paper_{suffix}.png").stat().st_size > 10_000


@pytest.mark.slow
def test_a_fall_is_counted():
    # zero torque: the body sinks below the healthy height while still standing
    result = evaluate.evaluate(
        "Hexapod-v0",
        ("constant:0",),
        env_kwargs={"control_mode": "torque", "walk_time": 1.0},
        progress=False,
        plots=False,
    )
    body = result["policies"]["constant"]["body"]
    assert body["falls"] == 1 and body["fall_time_s"] < 1.0
    assert math.isnan(body["distance_m"])  # it never walked


@pytest.mark.slow
def test_bench_quick_hexapod_section(tmp_path):
    from hexapod_env.eval.studies import bench

    result = bench.main(["--quick", "--only", "hexapod", "--json", str(tmp_path / "b.json")])
    hexapod = result["hexapod"]
    for mode in ("gains", "residual", "switch", "torque"):
        assert hexapod[f"Hexapod-v0_{mode}_tick_over_bare_mj_step"] > 0
        assert hexapod[f"Hexapod-v0_{mode}_bare_mj_step_us"] > 0
    assert hexapod["Hexapod-v0_simulation_over_bare_mj_step"] > 0
    assert hexapod["plan_walk_episode_s"] == pytest.approx(3.0)  # 1 s stand, 2 s walk
    assert hexapod["Hexapod-v1_set_command_s"] > 0
    assert hexapod["Hexapod-v1_set_command_episode_s"] == pytest.approx(3.0)
    assert json.loads((tmp_path / "b.json").read_text())["hexapod"] == hexapod


@pytest.mark.slow
def test_render_walk_writes_a_frame_and_a_video(tmp_path):
    from hexapod_env.eval.studies import render_walk

    argv = ["--seconds", "0.4", "--width", "160", "--height", "96", "--fps", "10"]
    result = render_walk.main([*argv, "--out", str(tmp_path), "--frame-time", "0.5"])
    png, mp4 = tmp_path / "walk_rough.png", tmp_path / "walk_rough.mp4"
    assert result["png"] == png and result["mp4"] == mp4
    from matplotlib.image import imread

    frame = imread(png)
    assert frame.shape[:2] == (96, 160) and frame.std() > 0.02  # a scene, not a blank
    assert result["frame_time"] == pytest.approx(0.5)
    # 1 s stand + 0.4 s walk = 70 agent steps at 50 Hz: a frame every 5th step
    assert result["steps"] == 70 and result["frames"] == 14 and mp4.stat().st_size > 1000
    assert not result["fell"]


def test_render_walk_rejects_bad_arguments(tmp_path, capsys):
    from hexapod_env.eval.studies import render_walk

    for argv, message in (
        (["--fps", "7"], "fps must divide"),
        (["--width", "100"], "multiple of 16"),
        (["--seconds", "0"], "seconds must be in"),
    ):
        with pytest.raises(SystemExit) as exc:
            render_walk.main([*argv, "--out", str(tmp_path), "--no-video"])
        assert exc.value.code == 2 and message in capsys.readouterr().err


def test_a_kept_model_is_evaluated_on_the_env_its_run_json_names(tmp_path, capsys):
    """No --env: the kept Hexapod-v0 model runs on Hexapod-v0 (it said which env kwargs it was
    trained with); --env HexapodLeg-v1 is an argparse error naming the right env, not a tensor
    shape error."""
    from pathlib import Path

    model = Path(__file__).resolve().parents[1] / "baselines/trained/hexapod_gains_s0/model.zip"
    common = ["--policy", str(model), "--episodes", "1", "--max-steps", "3", "--no-plots"]
    result = evaluate.main([*common, "--no-progress", "--out", str(tmp_path / "e")])
    assert result["env"] == "Hexapod-v0"
    err = capsys.readouterr().err
    assert "trained on Hexapod-v0 with env kwargs" in err and "'payload_kg': 12" in err
    with pytest.raises(SystemExit) as info:
        evaluate.main([*common, "--env", "HexapodLeg-v1"])
    assert info.value.code == 2
    assert "was trained on Hexapod-v0 (its run.json), not --env HexapodLeg-v1" in (
        capsys.readouterr().err
    )
