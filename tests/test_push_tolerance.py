"""The push-tolerance study (hexapod_env.eval.studies.push_tolerance), on one seed, a short
window and two bisection steps: its files, a zero push survived, a huge push not, and the
snapshot a trial continues equal to a fresh episode."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from hexapod_env.eval.protocol import TEST_SEED
from hexapod_env.eval.studies import push_tolerance as pt

# short: the push 0.5 s into the walk, 1.5 s watched (a 2000 N push falls within 0.2 s)
SHORT = {"push_time": 1.5, "observe": 1.5, "walk_time": 2.2}
SEED = TEST_SEED


@pytest.fixture(scope="module")
def episode():
    return pt.PushedEpisode("paper", "walking", SEED, **SHORT)


def test_zero_push_survives_and_a_huge_one_does_not(episode):
    sideways = pt.DIRECTIONS["sideways"]
    assert episode.trial(0.0, sideways).survived
    huge = episode.trial(2000.0, sideways)
    assert not huge.survived
    assert huge.end is not None and huge.end_after_push_s is not None
    assert set(huge.end.split("+")) <= {*pt.END_FLAGS, "terminated"}


def test_a_trial_continues_the_fresh_episode_bit_for_bit(episode):
    """The snapshot (deep-copied at the push time) gives what a fresh episode gives."""
    direction = pt.DIRECTIONS["forward"]
    from_snapshot = episode.trial(120.0, direction)
    env = gym.make(pt.ENV_ID, variant="paper", walk_time=SHORT["walk_time"]).unwrapped
    env.reset(seed=SEED)
    action = np.zeros(env.action_space.shape)
    for _ in range(round(SHORT["push_time"] / env.dt)):
        _, _, _, _, info = env.step(action)
    force = 120.0 * (pt._heading_rotation(info["yaw"]) @ np.asarray(direction))
    fresh = pt.push_and_observe(env, force, episode.push_steps, episode.observe_steps)
    assert fresh == from_snapshot


def test_the_study_writes_its_json_and_table(tmp_path):
    out = tmp_path / "push"
    argv = ["--out", str(out), "--seeds", "1", "--variants", "paper", "--states", "walking"]
    argv += ["--directions", "sideways", "--steps", "2", "--max-force", "2000"]
    argv += ["--push-time", "1.5", "--observe", "1.5", "--walk-time", "2.2"]
    pt.main(argv)
    payload = json.loads((out / "push_tolerance.json").read_text())
    assert {"env_id", "controller", "seeds", "settings", "cells", "cpu_s", "wall_s"} <= set(payload)
    assert payload["seeds"] == [SEED]
    (cell,) = payload["cells"]
    assert {
        "variant",
        "state",
        "direction",
        "seeds",
        "median_impulse_ns",
        "min_impulse_ns",
        "max_impulse_ns",
        "median_failed_impulse_ns",
        "ends",
        "censored",
        "unpushed_failures",
        "per_seed",
    } <= set(cell)
    (row,) = cell["per_seed"]
    assert row["unpushed_survives"] and not row["censored"]
    # 0 and 2000 N checked, then 1000 and 500 or 1500: 4 trials, the impulse under 200 N s
    # (the force's size after its rotation into the heading frame: 2000 to rounding)
    assert len(row["trials"]) == 4 and row["trials"][1]["force_n"] == pytest.approx(2000.0)
    assert 0.0 <= row["survived_impulse_ns"] < row["failed_impulse_ns"] <= 200.0 + 1e-9
    assert sum(cell["ends"].values()) == 1
    table = (out / "push_tolerance.md").read_text()
    assert "| paper | walking | sideways | 1 |" in table


@pytest.mark.parametrize(
    "argv",
    [["--seeds", "0"], ["--seed", "80000"], ["--steps", "-1"], ["--max-force", "0"]],
)
def test_the_study_refuses_bad_arguments(argv, tmp_path):
    with pytest.raises(SystemExit):
        pt.main(["--out", str(tmp_path / "x"), *argv])
    assert not (tmp_path / "x").exists()


def test_a_phase_delays_the_push_by_that_part_of_the_cycle_and_rules_can_be_off():
    short = {**SHORT, "walk_time": SHORT["walk_time"] + 1.0}  # the push 1 s (half a cycle) later
    late = pt.PushedEpisode("improved", "standing", SEED, phase=0.5, rules=False, **short)
    env = late._snapshot
    assert late.push_time == pytest.approx(SHORT["push_time"] + 0.5 * env.walk.cycle)
    assert env.sim.tick * env.sim.dt == pytest.approx(late.push_time)
    # a rule that is off has no info key
    _, _, _, _, info = env.step(np.zeros(env.action_space.shape))
    assert not {"joint_out_of_range", "contact_chatter", "glide"} & set(info)
