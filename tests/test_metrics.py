"""Metrics on hand-made trajectories with known errors."""

from __future__ import annotations

import numpy as np
import pytest

from eval.metrics import tracking_metrics
from hexapod_env.reference import Phase


def test_constant_offsets_give_their_values():
    n = 1000
    ref = np.zeros((n, 3))
    foot = np.tile([0.002, -0.0005, 0.01], (n, 1))  # 2 mm, 0.5 mm, 10 mm off
    phase = np.full(n, Phase.SUPPORT)
    m = tracking_metrics(ref, foot, phase, np.ones(n), dt=0.001)
    assert m["x"] == pytest.approx({"mean_mm": 2.0, "max_mm": 2.0})
    assert m["y"] == pytest.approx({"mean_mm": 0.5, "max_mm": 0.5})
    assert m["z"] == pytest.approx({"mean_mm": 10.0, "max_mm": 10.0})
    assert m["error_3d_mean_mm"] == pytest.approx(np.sqrt(4 + 0.25 + 100))
    assert m["time_dynamic_s"] == pytest.approx(1.0) and m["time_kinematic_s"] == 0.0


def test_per_phase_errors_and_a_spike():
    phase = np.array([Phase.HOMING] * 10 + [Phase.SWING] * 10 + [Phase.SUPPORT] * 20)
    err = np.zeros((40, 3))
    err[phase == Phase.SWING, 2] = 0.004
    err[35, 0] = -0.05  # one 50 mm spike in support
    m = tracking_metrics(np.zeros((40, 3)), -err, phase, np.zeros(40), dt=0.01)
    assert m["phases"]["swing"]["z"] == pytest.approx({"mean_mm": 4.0, "max_mm": 4.0})
    assert m["phases"]["homing"]["z"]["max_mm"] == 0.0
    assert m["phases"]["support"]["x"] == pytest.approx({"mean_mm": 2.5, "max_mm": 50.0})
    assert m["phases"]["swing"]["time_s"] == pytest.approx(0.1)
    assert m["x"]["max_mm"] == pytest.approx(50.0)


def test_switches_energy_and_torque():
    law = np.array([0, 0, 1, 1, 0, 1, np.nan, 0.7])  # NaN (torque mode) counts as kinematic
    power = np.array([1.0, -1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    torque = np.full((8, 3), 2.0)
    m = tracking_metrics(
        np.zeros((8, 3)), np.zeros((8, 3)), np.full(8, 1), law, 0.5, power=power, torque=torque
    )
    assert m["switches"] == 5
    assert m["energy_J"] == pytest.approx(2.0)  # |1| + |-1| + |2| = 4 W over 0.5 s ticks
    assert m["torque_rms_Nm"] == pytest.approx(2.0)
    assert m["time_dynamic_s"] == pytest.approx(2.0)


def test_empty_phase_reports_nan():
    m = tracking_metrics(np.zeros((5, 3)), np.zeros((5, 3)), np.full(5, 2), np.zeros(5), 0.01)
    assert np.isnan(m["phases"]["homing"]["x"]["mean_mm"])


def test_time_share_per_law():
    law = np.array([0, 1, 1, 1])
    m = tracking_metrics(np.zeros((4, 3)), np.zeros((4, 3)), np.full(4, 1), law, 0.1)
    assert m["time_dynamic_fraction"] == pytest.approx(0.75)
    assert m["time_kinematic_fraction"] == pytest.approx(0.25)


def test_flatten_metrics_names_and_values():
    import json

    from eval.metrics import flatten_metrics, jsonable

    summary = {
        "x": {"mean_mm": 1.5, "max_mm": 3},
        "phases": {"swing": {"z": {"mean_mm": float("nan"), "max_mm": None}, "time_s": 2.0}},
        "switches": 4,
        "diverged_episodes": 0,
        "reward_tracking": -10.0,
        "control_mode": "gains",
        "env_kwargs": {"payload_kg": 10.0},
        "per_episode": [{"return": 1.0}],
        "env_us_per_tick": 9.0,
    }
    flat = flatten_metrics(summary)
    assert set(flat) == {
        "x/mean_mm",
        "x/max_mm",
        "phases/swing/z/mean_mm",
        "phases/swing/z/max_mm",
        "phases/swing/time_s",
        "switches",
        "diverged_episodes",
        "reward_tracking",
    }
    assert all(isinstance(v, float) for v in flat.values()) and flat["x/max_mm"] == 3.0
    assert np.isnan(flat["phases/swing/z/max_mm"])  # null read back from metrics.json
    text = json.dumps(jsonable(summary), allow_nan=False)
    assert json.loads(text)["phases"]["swing"]["z"]["mean_mm"] is None
    assert flatten_metrics(json.loads(text)).keys() == flat.keys()  # same names after a round trip
