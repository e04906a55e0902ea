"""Model error split in two (hexapod_env.eval.protocol): dynamics error (masses, inertias, an
unknown foot mass) the law study ranks laws on, calibration error (link lengths) reported with
its unobservable floor |p_ref - FK_plant(q_ref)| and not ranked; and the law apart from its
load feed-forward (``load_feed_forward`` on the leg, the ``dynamic-noff`` controller)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import layout
from hexapod_env.baselines import make_policy
from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.envs.hexapod_v0 import LOAD_FEED_FORWARDS, HexapodEnv
from hexapod_env.envs.leg_v1 import HexapodLegEnv
from hexapod_env.eval.episodes import episode_metrics, run_episode
from hexapod_env.eval.metrics import aggregate_metrics, calibration_floor
from hexapod_env.eval.protocol import (
    CONTROLLERS,
    SCENARIOS,
    STUDY_SCENARIOS,
    TEST_SEED,
    UNRANKED_SCENARIOS,
    controller_env_kwargs,
    controller_feed_forward,
    scenario_env_kwargs,
    tuned_path,
)
from hexapod_env.eval.studies.law_study import markdown_tables, run_study
from hexapod_env.kinematics import forward_kinematics, inverse_kinematics
from hexapod_env.robot import LegParams

SHORT = {"n_steps": 1}  # homing and one step: 9 s


def test_the_study_ranks_dynamics_error_not_lengths():
    for name in ("dynamics_error_small", "dynamics_error_large"):
        kwargs = scenario_env_kwargs(name)
        assert kwargs.get("length_error", 0.0) == 0.0
        assert kwargs["mass_error"] > 0 and kwargs["inertia_error"] > 0
        assert kwargs["payload_range"][1] > 0  # an unknown foot mass
    assert SCENARIOS["calibration_error"] == {"length_error": 0.02}
    assert "calibration_error" in STUDY_SCENARIOS and "calibration_error" in UNRANKED_SCENARIOS
    # the length-dominated mixes stay defined (tuned files name them), out of the default grid
    assert {"model_error_small", "model_error_large"} <= set(SCENARIOS)
    assert not {"model_error_small", "model_error_large"} & set(STUDY_SCENARIOS)
    small, large = (scenario_env_kwargs(f"dynamics_error_{s}") for s in ("small", "large"))
    assert large["mass_error"] > small["mass_error"]
    assert large["payload_range"][1] > small["payload_range"][1]


def test_the_floor_of_a_hand_built_length_error():
    """A controller whose femur is 2 cm long: it computes q_ref with its lengths; the plant's
    FK of q_ref misses p_ref by what the hand computation says."""
    plant = LegParams()
    wrong = LegParams(l2=plant.l2 + 0.02)
    p_ref = np.array([[0.1, 0.0, 0.9], [0.2, 0.05, 0.85], [-0.1, 0.0, 0.95]])
    q_ref = inverse_kinematics(p_ref, wrong)
    np.testing.assert_allclose(forward_kinematics(q_ref, wrong), p_ref, atol=1e-12)
    floor = calibration_floor(q_ref, p_ref, plant)
    # FK's femur term l2 (s2, c2) in the leg's plane: the plant's foot is 2 cm x (s2, c2) short
    c1, s1 = np.cos(q_ref[:, 0]), np.sin(q_ref[:, 0])
    miss = 0.02 * np.stack(
        [c1 * np.sin(q_ref[:, 1]), s1 * np.sin(q_ref[:, 1]), np.cos(q_ref[:, 1])], axis=-1
    )
    np.testing.assert_allclose(floor, np.linalg.norm(miss, axis=-1), rtol=1e-12)
    assert np.all(floor > 0.019) and np.all(floor <= 0.02 + 1e-15)  # |(s2, c2)| = 1
    assert np.all(calibration_floor(q_ref, p_ref, wrong) < 1e-12)  # no error: no floor


def _metrics(env_kwargs: dict, seeds) -> dict:
    env = gym.make("HexapodLeg-v2", **SHORT, **env_kwargs)
    policy = make_policy("constant:0", env)
    try:
        per = [
            episode_metrics(run_episode(env, policy, s), env.unwrapped.model.opt.timestep)
            for s in seeds
        ]
    finally:
        env.close()
    return per


def test_the_floor_is_reported_where_a_length_error_is_drawn_and_nowhere_else():
    seeds = [TEST_SEED, TEST_SEED + 1]
    per = _metrics(scenario_env_kwargs("calibration_error"), seeds)
    for m in per:
        assert 0.5 < m["calibration_floor_mm"] < 20.0
        assert m["error_above_floor_mm"] == pytest.approx(
            m["error_3d_mean_mm"] - m["calibration_floor_mm"], abs=1e-12
        )
    summary = aggregate_metrics(per)
    assert summary["calibration_floor_mm"] == pytest.approx(
        np.mean([m["calibration_floor_mm"] for m in per])
    )
    # the floor is the episode's own: another seed draws other lengths, another floor
    assert per[0]["calibration_floor_mm"] != per[1]["calibration_floor_mm"]
    for name in ("nominal", "dynamics_error_small"):
        (m,) = _metrics(scenario_env_kwargs(name), seeds[:1])
        assert "calibration_floor_mm" not in m and "error_above_floor_mm" not in m


def test_the_floor_is_the_reference_tables_own():
    env = gym.make("HexapodLeg-v2", **SHORT, **scenario_env_kwargs("calibration_error"))
    u = env.unwrapped
    env.reset(seed=TEST_SEED)
    controller_lengths = (u.controller.params.l1, u.controller.params.l2, u.controller.params.l3)
    assert controller_lengths != tuple(u.sim.params.lengths)  # the drawn error
    rows = u.sim.table[:, 0]
    q_ref = rows[:, layout.R_Q : layout.R_Q + 3]
    p_ref = rows[:, layout.R_POS : layout.R_POS + 3]
    # the table's joint reference is the controller's IK of p_ref (its own lengths)
    np.testing.assert_allclose(forward_kinematics(q_ref, u.controller.params), p_ref, atol=1e-9)
    record = run_episode(env, make_policy("constant:0", env), TEST_SEED)
    ticks = np.rint(record.ticks["time"] / u.sim.dt).astype(int)
    np.testing.assert_allclose(
        record.calibration_floor[:, 0],
        np.linalg.norm(p_ref[ticks] - forward_kinematics(q_ref[ticks], u.sim.params), axis=-1),
        rtol=1e-12,
    )
    env.close()


# --- the law apart from its feed-forward ---------------------------------------------------------
def test_the_leg_takes_load_feed_forward_with_the_hexapods_values():
    leg, hexapod = (cls.ARGUMENTS["load_feed_forward"] for cls in (HexapodLegEnv, HexapodEnv))
    for value in (*LOAD_FEED_FORWARDS, None):
        assert leg.check(value) == hexapod.check(value) == value
    assert leg.group == hexapod.group == "controller"
    # default: the variant's, as before
    for variant, expected in (("paper", "none"), ("improved", "measured")):
        env = gym.make("HexapodLeg-v2", variant=variant).unwrapped
        assert env.load_feed_forward == env.controller.feed_forward == expected
    with pytest.raises(ValueError, match="load_feed_forward"):
        gym.make("HexapodLeg-v2", load_feed_forward="guess")


def _run(**kwargs) -> np.ndarray:
    env = gym.make("HexapodLeg-v2", mount="rail", max_episode_steps=300, **kwargs)
    env.reset(seed=TEST_SEED)
    feet = []
    while True:
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
        feet.append(env.unwrapped.last_step_ticks()["foot"])
        if terminated or truncated:
            break
    return np.concatenate(feet)


def test_the_default_feed_forward_is_todays_and_the_others_differ():
    law = {"variant": "improved", "law": "dynamic"}
    default = _run(**law)
    np.testing.assert_array_equal(default, _run(**law, load_feed_forward="measured"))
    none, plan = _run(**law, load_feed_forward="none"), _run(**law, load_feed_forward="plan")
    assert not np.array_equal(none, default) and not np.array_equal(plan, none)
    # on the fixed mount the plan is 0 N: "plan" is "none"
    fixed = {"mount": "fixed", **law}
    env_kwargs = dict(max_episode_steps=300, **fixed)
    runs = []
    for ff in ("none", "plan"):
        env = gym.make("HexapodLeg-v2", load_feed_forward=ff, **env_kwargs)
        env.reset(seed=TEST_SEED)
        for _ in range(300):
            env.step(np.zeros(env.action_space.shape))
        runs.append(env.unwrapped.data.qpos.copy())
    np.testing.assert_array_equal(*runs)


def test_the_rails_planned_load_is_the_intended_load_on_the_table():
    env = gym.make("HexapodLeg-v2", mount="rail").unwrapped
    env.reset(seed=TEST_SEED)
    ticks = np.arange(env.sim.n_ticks)
    np.testing.assert_array_equal(env.sim.table[:, 0, layout.R_LOAD], env.sim.rail_load(ticks))
    assert env.sim.table[:, 0, layout.R_LOAD].max() == pytest.approx(
        (env.payload_kg + env.leg_params.total_mass) * 9.81, rel=1e-3
    )


def test_the_dynamic_law_without_feed_forward_is_a_study_controller(tmp_path):
    spec = CONTROLLERS["dynamic-noff"]
    assert spec["gains"] == CONTROLLERS["dynamic"]["gains"]
    assert controller_feed_forward("dynamic-noff") == "none"
    assert controller_feed_forward("dynamic") == "measured"
    assert controller_feed_forward("paper") == "none"
    kwargs = controller_env_kwargs("dynamic-noff", "nominal")
    assert gym.make("HexapodLeg-v1", **kwargs).unwrapped.controller.feed_forward == "none"
    # with only the dynamic law's readme file, dynamic-noff runs its factors, without the
    # feed-forward
    factors = {n: 1.0 for n in GAIN_NAMES} | {"kv": 2.0}
    tuned = TunedBaseline(
        name="dynamic-readme",
        env_id="HexapodLeg-v1",
        env_kwargs=controller_env_kwargs("dynamic", "readme"),
        gain_factors=factors,
    )
    save_tuned(tuned, tuned_path("dynamic", "readme", tmp_path))
    report = run_study(["calibration_error"], [], episodes=2, tuned_dir=tmp_path, reps=20)
    entries = report["entries"]["calibration_error"]
    assert entries["dynamic-noff (tuned)"]["tuned_on"] == "dynamic@readme"
    assert entries["dynamic-noff (tuned)"]["factors"] == factors
    assert entries["dynamic-noff (tuned)"]["load_feed_forward"] == "none"
    assert entries["dynamic (tuned)"]["load_feed_forward"] == "measured"
    noff, dyn = entries["dynamic-noff (tuned)"], entries["dynamic (tuned)"]
    assert noff["scores"] != dyn["scores"]  # the feed-forward is all that differs
    for entry in entries.values():
        estimates = entry["estimates"]
        assert "calibration_floor_mm" in estimates and "contact/contact_breaks" in estimates
    # the same drawn lengths and reference (the improved variant's smooth swing): the same floor
    floors = [[ep["calibration_floor_mm"] for ep in e["scores"][0]] for e in (noff, dyn)]
    assert floors[0] == floors[1]
    text = markdown_tables(report, detail="calibration_error")
    assert "Not ranked" in text and "calibration floor mm" in text
