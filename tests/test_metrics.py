"""Metrics on hand-made trajectories with known errors."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env.eval.metrics import tracking_metrics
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

    from hexapod_env.eval.metrics import flatten_metrics, jsonable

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


# --- the registry: every episode metric declared once, with its reduction over episodes -------


def _walking_record(seed: int, n_steps: int = 40, ticks_per_step: int = 5):
    """A synthetic episode of a two-legged walking robot, shaped as :func:`run_episode` makes
    it: 1 kHz ticks (ticks, legs, ...) and per-step body samples (the first at reset)."""
    from hexapod_env.eval.evaluate import EpisodeRecord

    rng = np.random.default_rng(seed)
    n, legs = n_steps * ticks_per_step, 2
    phase = np.where(np.arange(n) % 20 < 8, Phase.SWING, Phase.SUPPORT)
    phase[:10] = Phase.HOMING
    ticks = {
        "time": np.arange(n) * 0.001,
        "reference": rng.normal(0.0, 0.01, (n, legs, 3)),
        "foot": rng.normal(0.0, 0.01, (n, legs, 3)),
        "phase": np.stack([phase, phase[::-1]], axis=1),
        "dynamic": (rng.random((n, legs)) > 0.5).astype(float),
        "power": rng.normal(0.0, 1.0, (n, legs)),
        "torque": rng.normal(0.0, 1.0, (n, legs, 3)),
    }
    t = np.arange(n_steps + 1) * 0.02
    position = np.stack([0.05 * t, 0.001 * t, np.full_like(t, 0.2)], axis=1)
    command = np.tile([0.05, 0.0, 0.0], (n_steps + 1, 1))
    body = {
        "time": t,
        "position": position,
        "yaw": np.zeros_like(t),
        "tilt": rng.random(len(t)),
        "command": command,
        "fell": np.zeros(len(t), bool),
        "contact": rng.random((len(t), legs)) > 0.3,
    }
    return EpisodeRecord(
        seed=seed,
        ticks=ticks,
        body=body,
        walk_start=0.2,
        nominal_height=0.2,
        leg_names=("front_left", "rear_right"),
        episode_return=float(rng.normal()),
        steps=n_steps,
        reward_terms={"reward_velocity": 1.0, "reward_tracking": -2.0},
    )


def _episodes(count: int = 3) -> list[dict]:
    from hexapod_env.eval.evaluate import episode_metrics

    return [episode_metrics(_walking_record(seed), 0.001) for seed in range(count)]


def _leaves(node: dict, prefix: str = ""):
    for key, value in node.items():
        if isinstance(value, dict):
            yield from _leaves(value, f"{prefix}{key}/")
        else:
            yield f"{prefix}{key}"


def test_every_episode_metric_is_declared_once_with_unit_and_doc():
    from hexapod_env.eval.metrics import METRICS, REDUCTIONS

    episodes = _episodes()
    for path in _leaves(episodes[0]):
        declared = [m for m in METRICS if m.matches(path)]
        assert declared, f"{path} has no declaration in hexapod_env.eval.metrics.METRICS"
        assert len({m.unit for m in declared}) == 1  # one metric, one unit
    names = [m.summary_name for m in METRICS if m.reduce is not None]
    assert len(names) == len(set(names))
    suffix_units = {"_mm": "mm", "_s": "s", "_J": "J", "_m": "m", "_mps": "m/s", "_deg": "deg"}
    suffix_units |= {"_fraction": "1", "_Nm": "N m"}
    for m in METRICS:
        assert m.reduce is None or m.reduce in REDUCTIONS
        assert m.unit and m.doc and "\n" not in m.doc
        for suffix, unit in suffix_units.items():
            if m.key.endswith(suffix):
                assert m.unit == unit, f"{m.key}: unit {m.unit!r}, its name says {unit!r}"


def test_a_new_episode_metric_without_a_declaration_is_an_error_not_dropped():
    from hexapod_env.eval.evaluate import aggregate_metrics
    from hexapod_env.eval.metrics import MetricError, aggregate_body_metrics, aggregate_leg_metrics

    episodes = _episodes(2)
    summary = aggregate_metrics(episodes)  # as computed, everything is declared
    assert {"body", "legs", "return_std", "reward_velocity"} <= set(summary)
    for where in ((), ("body",), ("legs", "rear_right"), ("phases", "swing")):
        changed = [dict(m) for m in episodes]
        for episode in changed:
            node = episode
            for key in where:
                node[key] = dict(node[key])
                node = node[key]
            node["slip_ratio"] = 0.5
        with pytest.raises(MetricError, match="slip_ratio"):
            aggregate_metrics(changed)
    with pytest.raises(MetricError, match="slip_ratio"):
        aggregate_body_metrics([m["body"] | {"slip_ratio": 0.1} for m in episodes])
    with pytest.raises(MetricError, match="slip_ratio"):
        aggregate_leg_metrics([m["legs"]["front_left"] | {"slip_ratio": 0.1} for m in episodes])
    # reported by one episode, lacking in another: an error too (a reward term defaults to 0)
    lacking = [episodes[0], {k: v for k, v in episodes[1].items() if k != "energy_J"}]
    with pytest.raises(MetricError, match="energy_J"):
        aggregate_metrics(lacking)


def test_the_summary_follows_the_declared_reductions():
    from hexapod_env.eval.metrics import aggregate_metrics, flatten_metrics, lookup_metric

    episodes = _episodes(3)
    del episodes[1]["reward_tracking"]  # never reported in that episode: it contributed 0
    episodes[2]["reward_attitude"] = 4.0
    episodes[0]["diverged"] = True
    summary = aggregate_metrics(episodes)
    returns = [m["return"] for m in episodes]
    assert summary["return"] == np.mean(returns) and summary["return_std"] == np.std(returns)
    assert summary["x"]["max_mm"] == max(m["x"]["max_mm"] for m in episodes)
    assert summary["reward_tracking"] == pytest.approx(-4.0 / 3)
    assert [k for k in summary if k.startswith("reward_")] == sorted(
        ["reward_attitude", "reward_tracking", "reward_velocity"]
    )
    assert summary["diverged_episodes"] == 1 and isinstance(summary["diverged_episodes"], int)
    assert "time_s" not in summary["phases"]["swing"]  # declared per episode only
    legs = [m["legs"]["rear_right"] for m in episodes]
    assert summary["legs"]["rear_right"]["error_3d_max_mm"] == max(
        m["error_3d_max_mm"] for m in legs
    )
    assert summary["body"]["falls"] == 0.0 and "fell" not in summary["body"]
    for name in flatten_metrics(summary):  # every summary entry has its declaration
        assert lookup_metric(name).doc
    assert lookup_metric("return_std").reduce == "std"
    assert lookup_metric("legs/front_left/phases/swing/z/max_mm").reduce == "max"


def test_undefined_episodes_are_left_out_only_where_declared():
    from hexapod_env.eval.metrics import Metric, aggregate_metrics, reduce_episodes

    episodes = _episodes(2)
    for axis in ("x", "y", "z"):
        episodes[0]["phases"]["homing"][axis] = {"mean_mm": float("nan"), "max_mm": float("nan")}
    episodes[1]["y"] = {"mean_mm": float("nan"), "max_mm": 1.0}
    summary = aggregate_metrics(episodes)
    assert summary["phases"]["homing"]["x"] == episodes[1]["phases"]["homing"]["x"]
    assert np.isnan(summary["y"]["mean_mm"])  # NaN over the whole run: shown, not averaged away
    counted = Metric("hit", "count", "count", "episodes with a hit", skip_undefined=True)
    assert reduce_episodes([{"hit": float("nan")}], [counted]) == {"hit": 0}
    with pytest.raises(ValueError, match="median"):
        Metric("x", "median", "mm", "a reduction the registry does not know")


def test_docs_metrics_md_holds_the_current_registry():
    """docs/metrics.md's table is the registry's (regenerate it with metrics_table())."""
    from pathlib import Path

    from hexapod_env.eval.metrics import METRICS, metrics_table

    text = (Path(__file__).resolve().parents[1] / "docs" / "metrics.md").read_text()
    assert text.endswith(metrics_table()), "docs/metrics.md is out of date: see its header"
    for metric in METRICS:
        assert f"| `{metric.key}` |" in text
