"""The observation a policy can act on (issue 24, section 3): the last action, the split into
proprioceptive and privileged entries, the privileged vector in ``info`` for an asymmetric
critic, and ``observation_structure`` as Gymnasium v5 has it (name -> number of entries)."""

from __future__ import annotations

import itertools
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.env_util import make_vec_env
from test_terrain_height import _ray_down  # a ray cast straight down onto the terrain

import hexapod_env
from hexapod_env.baselines import ThresholdSwitchPolicy
from hexapod_env.envs.base import PRIVILEGED_ENTRIES, PRIVILEGED_FEET, TERRAIN_SCAN
from hexapod_env.fixed_episode import run_fixed_episode
from hexapod_env.registration import PREVIOUS_BEHAVIOUR
from hexapod_env.wrappers import DropConstantObservations, observation_indices, observation_names

# short episodes: a hexapod tick costs ~6x the leg's
SHORT = {"Hexapod-v0": {"stand_time": 0.2, "walk_time": 0.6}}
SHORT["Hexapod-v1"] = SHORT["Hexapod-v0"]
HEXAPOD = "Hexapod-v1"
LEG = "HexapodLeg-v2"


def _make(env_id, **kwargs):
    return gym.make(env_id, **{**SHORT.get(env_id, {}), **kwargs})


def _actions(env, n, seed, scale=1.5):
    """Seeded float32 actions, some beyond [-1, 1] (the env clips them)."""
    rng = np.random.default_rng(seed)
    return [rng.uniform(-scale, scale, env.action_space.shape).astype(np.float32) for _ in range(n)]


# --- the structure -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("env_id", "last", "mode", "control_mode"),
    [
        (env_id, last, mode, control_mode)
        for env_id in hexapod_env.ENV_IDS
        for last, mode in itertools.product((True, False), ("full", "proprioceptive"))
        for control_mode in ("gains", "switch")
    ],
)
def test_structure_sizes_sum_to_the_space_and_each_entry_is_where_its_slice_says(
    env_id, last, mode, control_mode
):
    env = _make(
        env_id, observe_last_action=last, policy_observation=mode, control_mode=control_mode
    )
    u = env.unwrapped
    structure, shapes, slices = u.observation_structure, u.observation_shapes, u.observation_slices
    assert all(type(size) is int for size in structure.values())
    assert sum(structure.values()) == u.observation_space.shape[0]
    assert list(shapes) == list(slices) == list(u.observation_groups) == list(structure)
    for name, size in structure.items():
        assert int(np.prod(shapes[name])) == size and slices[name].shape == shapes[name]
    covered = np.sort(np.concatenate([index.reshape(-1) for index in slices.values()]))
    np.testing.assert_array_equal(covered, np.arange(u.observation_space.shape[0]))
    assert ("last_action" in structure) == last
    if last:
        assert structure["last_action"] == env.action_space.shape[0]
        assert u.observation_groups["last_action"] == "proprioceptive"
        # the last entries, in [-1, 1]
        n = u.observation_space.shape[0]
        np.testing.assert_array_equal(
            slices["last_action"], np.arange(n - structure["last_action"], n)
        )
        np.testing.assert_array_equal(u.observation_space.low[slices["last_action"]], -1.0)
    privileged = {n for n, group in u.observation_groups.items() if group == "privileged"}
    hexapod = env_id.startswith("Hexapod-")
    assert privileged == (set(PRIVILEGED_ENTRIES) if hexapod and mode == "full" else set())
    # the privileged vector's description
    p_structure = u.privileged_observation_structure
    assert sum(p_structure.values()) == u.privileged_observation_space.shape[0]
    n_legs = u.n_legs
    expected = {"contact_force": n_legs, "terrain_heights": n_legs * len(TERRAIN_SCAN)}
    if hexapod:
        expected = {"body_height": 1, "body_linear_velocity": 3, **expected}
    assert p_structure == expected
    assert len(TERRAIN_SCAN) == PRIVILEGED_FEET["terrain_heights"].size
    # the wrappers name every entry (the hexapod's body ones too)
    names = observation_names(env)
    assert len(names) == len(set(names)) == u.observation_space.shape[0]
    env.close()


def test_previous_versions_keep_their_observation_and_info():
    for env_id, size in (("Hexapod-v0", 145), ("HexapodLeg-v1", 21)):
        assert PREVIOUS_BEHAVIOUR[env_id]["observe_last_action"] is False
        env = _make(env_id)
        obs, info = env.reset(seed=0)
        assert obs.shape == (size,) and "privileged_observation" not in info
        _, _, _, _, info = env.step(env.action_space.sample())
        assert "privileged_observation" not in info
        env.close()


# --- the last action -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        (HEXAPOD, {}),
        (HEXAPOD, {"control_mode": "residual", "policy_observation": "proprioceptive"}),
        (LEG, {"control_mode": "torque"}),
    ],
)
def test_last_action_is_the_applied_action_and_zeros_after_reset(env_id, kwargs):
    env = _make(env_id, **kwargs)
    u = env.unwrapped
    index = u.observation_slices["last_action"]
    for seed in (0, 1):  # the second reset follows steps: zeros again
        obs, _ = env.reset(seed=seed)
        np.testing.assert_array_equal(obs[index], 0.0)
        actions = _actions(env, 12, seed)
        assert np.any(np.abs(actions) > 1.0)  # the clipping is exercised
        for action in actions:
            obs = env.step(action)[0]
            np.testing.assert_array_equal(obs[index], np.clip(action, -1.0, 1.0))
        # a repeated action (the decoded action is reused) is still observed
        obs = env.step(action)[0]
        np.testing.assert_array_equal(obs[index], np.clip(action, -1.0, 1.0))
    env.close()


def test_the_last_action_changes_nothing_else():
    with_action, without = _make(HEXAPOD), _make(HEXAPOD, observe_last_action=False)
    u = with_action.unwrapped
    keep = np.setdiff1d(
        np.arange(u.observation_space.shape[0]), u.observation_slices["last_action"]
    )
    a, _ = with_action.reset(seed=2)
    b, _ = without.reset(seed=2)
    np.testing.assert_array_equal(a[keep], b)
    for action in _actions(with_action, 20, 2):
        a, ra, *_ = with_action.step(action)
        b, rb, *_ = without.step(action)
        np.testing.assert_array_equal(a[keep], b)
        assert ra == rb


# --- proprioceptive / privileged -----------------------------------------------------------------
@pytest.mark.parametrize("env_id", [HEXAPOD, LEG])
def test_proprioceptive_mode_drops_exactly_the_privileged_entries(env_id):
    full, proprio = _make(env_id), _make(env_id, policy_observation="proprioceptive")
    uf, up = full.unwrapped, proprio.unwrapped
    privileged = [n for n, g in uf.observation_groups.items() if g == "privileged"]
    assert list(up.observation_structure) == [
        n for n in uf.observation_structure if n not in privileged
    ]
    dropped = observation_indices(full, privileged) if privileged else np.array([], int)
    keep = np.setdiff1d(np.arange(uf.observation_space.shape[0]), dropped)
    assert len(dropped) == (4 if env_id == HEXAPOD else 0)
    np.testing.assert_array_equal(up.observation_space.low, uf.observation_space.low[keep])
    np.testing.assert_array_equal(up.observation_space.high, uf.observation_space.high[keep])
    assert observation_names(proprio) == tuple(observation_names(full)[i] for i in keep)
    a, info_a = full.reset(seed=3)
    b, info_b = proprio.reset(seed=3)
    np.testing.assert_array_equal(a[keep], b)
    for action in _actions(full, 15, 3):
        a, _, _, _, info_a = full.step(action)
        b, _, _, _, info_b = proprio.step(action)
        np.testing.assert_array_equal(a[keep], b)
        # the critic's vector is the same in both modes
        np.testing.assert_array_equal(
            info_a["privileged_observation"], info_b["privileged_observation"]
        )


def _check_privileged(u, obs, info, ticks):
    """The privileged vector against MuJoCo's state: the observation's privileged entries, the
    touch sensors' raw readings, the ground under the scan points by ray casts."""
    p = info["privileged_observation"]
    assert p.dtype == np.float32 and u.privileged_observation_space.contains(p)
    parts, start = {}, 0
    for name, size in u.privileged_observation_structure.items():
        parts[name] = p[start : start + size]
        start += size
    np.testing.assert_array_equal(parts["body_height"], obs[u.observation_slices["body_height"]])
    velocity = u.physics.body_velocity()
    np.testing.assert_allclose(parts["body_linear_velocity"], velocity, rtol=0, atol=1e-6)
    touch = u.data.sensordata[u.sim.force_adr]  # the true force, before the sensor model
    np.testing.assert_array_equal(parts["contact_force"], touch.astype(np.float32))
    if ticks is None:  # after a reset: the feet where the state has them
        feet = u.data.site_xpos[u.sim.prox_site]
    else:
        feet = ticks["ground"][-1]
    yaw = info["yaw"]
    c, s = np.cos(yaw), np.sin(yaw)
    rays = np.array(
        [
            [
                _ray_down(u.model, u.data, x + c * dx - s * dy, y + s * dx + c * dy) - z
                for dx, dy in TERRAIN_SCAN
            ]
            for x, y, z in feet
        ]
    )
    np.testing.assert_allclose(parts["terrain_heights"].reshape(rays.shape), rays, atol=1e-6)
    return parts, touch


def test_privileged_observation_is_the_simulators_truth_on_rough_ground():
    env = _make(HEXAPOD, terrain="rough", roughness=0.03, force_noise_std=5.0)
    u = env.unwrapped
    obs, info = env.reset(seed=5)
    _check_privileged(u, obs, info, None)
    loaded = 0
    for action in _actions(env, 30, 5, scale=0.3):
        obs, _, terminated, truncated, info = env.step(action)
        parts, touch = _check_privileged(u, obs, info, u.last_step_ticks())
        # a loaded foot: the policy's force sensor is noisy, the critic's force is not
        measured = obs[u.observation_slices["foot_force"]].reshape(-1)
        on = touch > 10.0
        loaded += int(on.sum())
        assert np.all(measured[on] != parts["contact_force"][on])
        assert not (terminated or truncated)
    assert loaded > 30
    # the scan is in the heading frame: the ground differs across the rough patch
    assert np.ptp(parts["terrain_heights"]) > 0.005
    # ... the torso's yaw: turned by 0.7 rad the scan reads other points
    height, tilt, (roll, pitch, _) = u._torso
    u._torso = (height, tilt, (roll, pitch, 0.7))
    turned = {**info, "privileged_observation": u._privileged_observation(), "yaw": 0.7}
    turned_parts, _ = _check_privileged(u, obs, turned, u.last_step_ticks())
    assert np.abs(turned_parts["terrain_heights"] - parts["terrain_heights"]).max() > 1e-3
    # on flat ground (the floor's z, without terrain_height's cost) and a turning walk
    env = _make(HEXAPOD, yaw_rate=0.15, forward_speed=0.0)
    u = env.unwrapped
    obs, info = env.reset(seed=5)
    _check_privileged(u, obs, info, None)
    for action in _actions(env, 40, 5, scale=0.3):
        obs, _, _, _, info = env.step(action)
        _check_privileged(u, obs, info, u.last_step_ticks())
    assert abs(info["yaw"]) > 0.01


def test_the_leg_gets_its_privileged_vector_too():
    env = _make(LEG, terrain="rough", roughness=0.02)
    u = env.unwrapped
    info = env.reset(seed=6)[1]
    p = info["privileged_observation"]
    assert p.shape == (1 + len(TERRAIN_SCAN),)
    for action in _actions(env, 10, 6, scale=0.2):
        info = env.step(action)[4]
    p = info["privileged_observation"]
    assert p[0] == np.float32(u.data.sensordata[u.sim.force_adr[0]])
    x, y, z = u.last_step_ticks()["ground"][-1, 0]
    rays = [_ray_down(u.model, u.data, x + dx, y + dy) - z for dx, dy in TERRAIN_SCAN]
    np.testing.assert_allclose(p[1:], rays, atol=1e-6)


# --- Gymnasium, SB3, vector envs, determinism --------------------------------------------------
@pytest.mark.parametrize(
    ("env_id", "mode"), [(env_id, m) for env_id in (HEXAPOD, LEG) for m in ("proprioceptive",)]
)
def test_sb3_check_env_without_warnings(env_id, mode):
    # the default ("full") mode is checked for every env id in tests/test_envs.py
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = _make(env_id, policy_observation=mode)
        sb3_check_env(env, warn=True)
        env.close()
    assert [str(w.message) for w in caught] == []


def test_vector_envs_carry_the_privileged_vector():
    kwargs = {**SHORT[HEXAPOD], "policy_observation": "proprioceptive"}
    venv = make_vec_env(HEXAPOD, n_envs=2, seed=0, env_kwargs=kwargs)
    obs = venv.reset()
    size = venv.get_attr("privileged_observation_space")[0].shape
    assert obs.shape == (2, *venv.observation_space.shape) and size == (40,)
    for _ in range(3):
        obs, _, _, infos = venv.step(np.zeros((2, *venv.action_space.shape), np.float32))
    assert all(info["privileged_observation"].shape == size for info in infos)
    venv.close()
    envs = gym.make_vec(HEXAPOD, num_envs=2, **kwargs)
    envs.reset(seed=0)
    _, _, _, _, info = envs.step(np.zeros((2, *envs.single_action_space.shape), np.float32))
    assert info["privileged_observation"].shape == (2, *size)
    envs.close()


def test_same_seed_same_observations():
    def run():
        env = _make(HEXAPOD, terrain="rough", policy_observation="proprioceptive")
        obs, info = env.reset(seed=7)
        out = [(obs, info["privileged_observation"])]
        for action in _actions(env, 15, 7):
            obs, _, _, _, info = env.step(action)
            out.append((obs, info["privileged_observation"]))
        env.close()
        return out

    for (a, pa), (b, pb) in zip(run(), run(), strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(pa, pb)


def test_drop_wrapper_works_on_the_hexapod():
    env = DropConstantObservations(_make(HEXAPOD))
    obs, _ = env.reset(seed=0)
    u = env.unwrapped
    assert obs.shape == (u.observation_space.shape[0] - 3 * u.n_legs,)
    assert "last_action[0]" in env.kept_names and "gravity[2]" in env.kept_names


def test_the_docs_asymmetric_actor_critic_example_runs():
    text = (Path(__file__).resolve().parents[1] / "docs" / "observation.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    example = next(b for b in blocks if "critic_input" in b)
    scope: dict = {}
    exec(compile(example, "docs/observation.md", "exec"), scope)
    assert scope["critic_input"].shape == (2, scope["n_obs"] + scope["n_privileged"])
    assert (scope["n_obs"], scope["n_privileged"]) == (150, 40)
    assert scope["value"].shape == (2, 1)
    other = next(b for b in blocks if "tibia" in b)
    exec(compile(other, "docs/observation.md", "exec"), scope)
    assert scope["tibia"].shape == (6,) and scope["private"] == list(PRIVILEGED_ENTRIES)


@pytest.mark.parametrize(
    ("kwargs", "full", "proprioceptive"),
    [
        ({}, 154, 150),
        ({"per_leg_gains": True}, 199, 195),
        ({"control_mode": "torque"}, 163, 159),
        ({"control_mode": "switch"}, 151, 147),
        ({"observe_last_action": False}, 145, 141),
    ],
)
def test_the_documented_sizes(kwargs, full, proprioceptive):
    for mode, size in (("full", full), ("proprioceptive", proprioceptive)):
        env = _make(HEXAPOD, policy_observation=mode, **kwargs)
        assert env.observation_space.shape == (size,)
        env.close()
    for mode, size in (("gains", 30), ("residual", 24), ("torque", 24), ("switch", 22)):
        assert _make(LEG, control_mode=mode).observation_space.shape == (size,)


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        (HEXAPOD, {"policy_observation": "proprioceptive", "control_mode": "residual"}),
        (LEG, {"terrain": "rough", "roughness": 0.02, "n_steps": 1}),
    ],
)
def test_the_compiled_fixed_episode_gives_the_stepped_observations(env_id, kwargs):
    # hexapod_env.fixed_episode replays each step's epilogue on the recorded state
    env = _make(env_id, **kwargs)
    action = np.full(env.action_space.shape, 0.3, np.float32)
    episode = run_fixed_episode(env, action, seed=8, max_steps=40)
    assert episode.compiled
    reference = _make(env_id, **kwargs)
    obs, info = reference.reset(seed=8)
    observations, privileged = [obs], [info["privileged_observation"]]
    for _ in range(40):
        obs, _, _, _, info = reference.step(action)
        observations.append(obs)
        privileged.append(info["privileged_observation"])
    np.testing.assert_array_equal(episode.observations, observations)
    replayed = [episode.reset_info, *episode.infos]
    np.testing.assert_array_equal([i["privileged_observation"] for i in replayed], privileged)
    index = env.unwrapped.observation_slices["last_action"]
    np.testing.assert_array_equal(episode.observations[1:, index], np.float32(0.3))


def test_the_baselines_read_the_legs_blocks_in_every_mode():
    # the classical policies read the per-leg blocks, which come first in every layout
    actions = []
    for kwargs in (
        {"observe_last_action": False},
        {"policy_observation": "proprioceptive"},
    ):
        env = _make(HEXAPOD, control_mode="switch", **kwargs)
        policy = ThresholdSwitchPolicy(env)
        obs, _ = env.reset(seed=9)
        taken = []
        for _ in range(15):
            action = policy.predict(obs)[0]
            taken.append(action)
            obs = env.step(action)[0]
        actions.append(np.array(taken))
        env.close()
    np.testing.assert_array_equal(actions[0], actions[1])
    assert len(np.unique(actions[0])) > 1
