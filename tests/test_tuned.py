"""The tuned-baseline file format (hexapod_env.baselines.tuned) and its scoring
(hexapod_env.eval.scoring)."""

import re

import gymnasium as gym
import numpy as np
import pytest
import yaml

import hexapod_env  # noqa: F401
from hexapod_env.baselines.tuned import (
    TUNED_FORMAT,
    TunedBaseline,
    TunedBaselineError,
    gains_action,
    load_tuned,
    save_tuned,
)
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.eval.scoring import score_gain_factors

ENV = "HexapodLeg-v1"


def _baseline(**changes):
    fields = dict(
        name="improved-flat",
        env_id=ENV,
        env_kwargs={"control_mode": "gains", "gain_range": 8.0, "variant": "improved"},
        gain_factors={n: 1.0 + 0.5 * i for i, n in enumerate(GAIN_NAMES)},
        search={"sampler": "tpe", "trials": 3, "train_seeds": [0, 1]},
        validation={"return": -100.0},
        provenance={"command": "test"},
    )
    fields.update(changes)
    return TunedBaseline(**fields)


def test_round_trip_keeps_every_field(tmp_path):
    b = _baseline(search={"seeds": np.arange(3), "score": np.float64(1.5)})
    path = save_tuned(b, tmp_path / "sub" / "t.yaml")
    loaded = load_tuned(path)
    assert loaded.to_dict() == b.to_dict()
    assert loaded.search == {"seeds": [0, 1, 2], "score": 1.5}
    assert "format: " + TUNED_FORMAT in path.read_text()


def test_action_is_log_factor_over_log_range():
    b = _baseline()
    expected = [np.log(b.gain_factors[n]) / np.log(8.0) for n in GAIN_NAMES]
    np.testing.assert_allclose(b.action(), expected)


@pytest.mark.parametrize(
    "factors, match",
    [
        ({n: 1.0 for n in GAIN_NAMES[:-1]}, "missing"),
        ({**{n: 1.0 for n in GAIN_NAMES}, "bogus": 1.0}, "unknown"),
        ({**{n: 1.0 for n in GAIN_NAMES}, "phi": -1.0}, "positive"),
        ({**{n: 1.0 for n in GAIN_NAMES}, "phi": True}, "positive"),
        ({**{n: 1.0 for n in GAIN_NAMES}, "kv": 9.0}, "gain_range"),
    ],
)
def test_bad_factors_are_refused(factors, match):
    with pytest.raises(TunedBaselineError, match=match):
        gains_action(factors, 8.0)


def test_files_that_are_not_tuned_baselines_are_refused(tmp_path):
    path = tmp_path / "t.yaml"
    save_tuned(_baseline(), path)
    text = path.read_text()
    cases = {
        "format": text.replace(TUNED_FORMAT, "other/1"),
        "unknown keys": text + "extra: 1\n",
        "control_mode": text.replace("control_mode: gains", "control_mode: torque"),
        "not valid YAML": "a: [",
        "mapping": "- 1\n- 2\n",
        # a YAML tag that would construct a Python object under an unsafe loader
        "YAML": "!!python/object/apply:os.system ['echo pwned']\n",
    }
    for match, content in cases.items():
        path.write_text(content)
        with pytest.raises(TunedBaselineError, match=match):
            load_tuned(path)
    with pytest.raises(TunedBaselineError, match="no tuned-baseline file"):
        load_tuned(tmp_path / "missing.yaml")


def test_policy_needs_the_env_it_was_tuned_for():
    b = _baseline()
    env = gym.make(ENV, **b.make_env_kwargs())
    np.testing.assert_allclose(b.policy(env).action, b.action())
    env.close()
    other = gym.make(ENV, control_mode="gains")  # gain_range 4, not 8
    with pytest.raises(TunedBaselineError, match="gain_range"):
        b.policy(other)
    other.close()


def test_nominal_factors_score_like_the_builtin_controller():
    kwargs = {"control_mode": "gains"}
    nominal = score_gain_factors(ENV, kwargs, {n: 1.0 for n in GAIN_NAMES}, [3], max_steps=40)
    env = gym.make(ENV, **kwargs)
    env.reset(seed=3)
    total = 0.0
    for _ in range(40):
        total += env.step(np.zeros(env.action_space.shape, np.float32))[1]
    env.close()
    assert nominal["return"] == pytest.approx(total, rel=1e-12)
    stiff = score_gain_factors(ENV, kwargs, {n: 3.0 for n in GAIN_NAMES}, [3], max_steps=40)
    assert stiff["return"] != nominal["return"]
    assert "phases/homing/x/mean_mm" in nominal


# every field of a tuned file is checked (issue 22, item 5): (what is changed, the error says)
BAD_FIELDS = [
    ({"name": 5}, "name must be a non-empty one-line string"),
    ({"name": "a\nb"}, "name must be a non-empty one-line string"),
    ({"env_id": "Ant-v5"}, "env_id 'Ant-v5' is not a registered env"),
    ({"env_kwargs": {"control_mode": "gains", "bogus": 1}}, "['bogus'] are not keyword arguments"),
    ({"env_kwargs": {"gain_range": [8]}}, "gain_range must be a finite number > 1, got [8]"),
    ({"env_kwargs": {"gain_range": True}}, "gain_range must be a finite number > 1"),
    ({"env_kwargs": {"gain_range": float("inf")}}, "gain_range must be a finite number > 1"),
    (
        {"env_kwargs": {"default_camera_config": {"a": {"b": {"c": {"d": [1]}}}}}},
        "env_kwargs.default_camera_config.a.b.c: nested deeper than 4 levels",
    ),
    ({"env_kwargs": {"variant": "x" * 5000}}, "a string longer than 4096 characters"),
    ({"gain_factors": {n: 1.0 for n in GAIN_NAMES[:-1]}}, "missing"),
    ({"gain_factors": {**dict.fromkeys(GAIN_NAMES, 1.0), "kv": "1"}}, "positive number"),
    ({"search": {"trials": -1}}, "search.trials must be an integer >= 0"),
    ({"search": {"train_seeds": [1, "2"]}}, "search.train_seeds must be a list of integers"),
    ({"search": {"objective": {"metric": "return", "mode": "up"}}}, "search.objective must be"),
    ({"search": {"sampler_seed": 1.5}}, "search.sampler_seed must be an integer or null"),
    ({"validation": {"return": "high"}}, "validation.return must be a number or null"),
    ({"provenance": {"command": ["rm", "-rf"]}}, "provenance.command must be a string"),
    ({"search": [1, 2]}, "search must be a mapping"),
]


@pytest.mark.parametrize(("change", "match"), BAD_FIELDS, ids=[m[:40] for _, m in BAD_FIELDS])
def test_every_field_of_a_tuned_file_is_checked(tmp_path, change, match):
    path = tmp_path / "t.yaml"
    data = _baseline().to_dict()
    for key, value in change.items():
        data[key] = {**data[key], **value} if key == "env_kwargs" else value
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(TunedBaselineError, match=re.escape(match)):
        load_tuned(path)
    with pytest.raises(TunedBaselineError, match=re.escape(match)):  # and in code the same
        TunedBaseline(**{k: v for k, v in data.items() if k != "format"})


def test_a_tuned_file_is_read_as_untrusted_data(tmp_path):
    path = save_tuned(_baseline(), tmp_path / "t.yaml")
    huge = tmp_path / "huge.yaml"
    huge.write_text(path.read_text() + "#" * (300 * 2**10) + "\n")
    with pytest.raises(TunedBaselineError, match="more than the"):
        load_tuned(huge)
    link = tmp_path / "link.yaml"
    link.symlink_to(path)
    with pytest.raises(TunedBaselineError, match="symbolic link"):
        load_tuned(link)
    save_tuned(_baseline(name="again"), link)  # a write replaces the link, never its target
    assert load_tuned(path).name == "improved-flat" and load_tuned(link).name == "again"
