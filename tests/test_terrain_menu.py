"""The terrain menu (flat, rough, step, slope, stairs), the curriculum's ``terrain_level`` and
its change between episodes (``reset(options=...)``, ``set_curriculum``), through Gymnasium's
and SB3's vector envs (hexapod_env.terrain, docs/terrain.md)."""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from test_terrain_height import _ray_down  # a ray cast straight down onto the terrain

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.terrain import (
    LEVEL_SCALE,
    TerrainParams,
    add_terrain,
    at_level,
    randomize_terrain,
    stair_names,
    terrain_height,
)

SHORT = {"stand_time": 0.2, "walk_time": 1.0}
BARE = TerrainParams(extent=(3.0, 1.0), climb_x_range=(0.2, 0.4))


def _scene(kind: str, built: TerrainParams, shaped: TerrainParams, seed: int):
    """A floor and the terrain ``kind`` built at ``built``, then redrawn at ``shaped``."""
    spec = mujoco.MjSpec()
    floor = spec.worldbody.add_geom()
    floor.name, floor.type, floor.size = "floor", mujoco.mjtGeom.mjGEOM_PLANE, [0.0, 0.0, 0.05]
    add_terrain(spec, kind, built)
    model = spec.compile()
    randomize_terrain(model, kind, np.random.default_rng(seed), shaped)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _rays(model, data, xs, ys) -> np.ndarray:
    return np.array([_ray_down(model, data, x, y) for x, y in zip(xs, ys, strict=True)])


# --- the geometry and its height -----------------------------------------------------------------
@pytest.mark.parametrize("kind", ["rough", "step", "slope", "stairs"])
@pytest.mark.parametrize("level", [0.0, 0.35, 1.0])
def test_height_matches_ray_casts_at_every_level(kind, level):
    """Built at level 1 (as the env builds a curriculum), shaped in place at ``level``: the
    height is where MuJoCo's ray casts meet the ground, and level 0 is flat."""
    model, data = _scene(kind, at_level(BARE, kind, 1.0), at_level(BARE, kind, level), seed=7)
    rng = np.random.default_rng(3)
    xs, ys = rng.uniform(-1.5, 3.5, 400), rng.uniform(-0.8, 0.8, 400)
    heights = terrain_height(model, xs, ys)
    np.testing.assert_allclose(heights, _rays(model, data, xs, ys), rtol=0, atol=1e-6)
    if level == 0.0:  # flat (the rough field's floor backstop stays 5 cm below, outside it)
        inside = (np.abs(xs - 0.5) <= 1.5) & (np.abs(ys) <= 0.5) if kind == "rough" else True
        np.testing.assert_allclose(heights[inside], 0.0, atol=1e-12)
    else:
        assert np.ptp(heights) > 0.01


def test_slope_rises_at_its_angle_from_its_near_edge():
    params = TerrainParams(extent=(3.0, 1.0), slope_deg=12.0, climb_x_range=(0.3, 0.3))
    model, data = _scene("slope", params, params, seed=0)
    x = np.array([-0.5, 0.0, 0.29, 0.31, 0.8, 1.5, 1.9])
    expected = np.where(x > 0.3, (x - 0.3) * math.tan(math.radians(12.0)), 0.0)
    np.testing.assert_allclose(terrain_height(model, x, 0.1), expected, atol=1e-12)
    np.testing.assert_allclose(_rays(model, data, x, np.full(x.shape, 0.1)), expected, atol=1e-9)


def test_stairs_rise_one_step_per_tread_then_a_landing():
    params = TerrainParams(
        extent=(3.0, 1.0), stair_height=0.06, stair_depth=0.25, climb_x_range=(0.5, 0.5)
    )
    model, _ = _scene("stairs", params, params, seed=0)
    treads = 0.5 + 0.25 * np.arange(4) + 0.125  # the middle of each tread
    np.testing.assert_allclose(terrain_height(model, treads, 0.0), 0.06 * np.arange(1, 5))
    assert terrain_height(model, 0.45, 0.0) == 0.0  # before the first riser
    assert terrain_height(model, 1.9, 0.0) == pytest.approx(0.24)  # the landing
    assert terrain_height(model, 1.9, 0.6) == 0.0  # beside the walkway (1 m wide)
    assert len([n for n in stair_names(4) if model.geom(n).id >= 0]) == 4


@pytest.mark.parametrize("kind", ["slope", "stairs"])
def test_a_ball_rests_on_the_geometry_moved_and_reshaped_in_place(kind):
    """Collision follows the in-place shape (bounding volumes updated): a ball dropped on the
    climb, built at level 1 and shaped at level 0.6, comes to rest on its surface."""
    spec = mujoco.MjSpec()
    floor = spec.worldbody.add_geom()
    floor.name, floor.type, floor.size = "floor", mujoco.mjtGeom.mjGEOM_PLANE, [0.0, 0.0, 0.05]
    add_terrain(spec, kind, at_level(BARE, kind, 1.0))
    ball = spec.worldbody.add_body()
    ball.add_freejoint()
    geom = ball.add_geom()
    geom.type, geom.size, geom.mass = mujoco.mjtGeom.mjGEOM_SPHERE, [0.05, 0, 0], 1.0
    geom.friction = [2.0, 0.005, 0.0001]
    model = spec.compile()
    randomize_terrain(model, kind, np.random.default_rng(1), at_level(BARE, kind, 0.6))
    data = mujoco.MjData(model)
    ground = float(terrain_height(model, 1.3, 0.0))
    assert ground > 0.1  # on the climb
    data.qpos[:3] = [1.3, 0.0, ground + 0.07]  # 2 cm above it
    for _ in range(300):
        mujoco.mj_step(model, data)
    x, _, z = data.qpos[:3]
    below = float(terrain_height(model, x, 0.0))
    if kind == "stairs":  # resting on a tread
        assert z == pytest.approx(below + 0.05, abs=2e-3)
    else:  # rolling down the incline, touching it
        normal = math.cos(math.radians(0.6 * LEVEL_SCALE["slope"][1]))
        assert (z - below) * normal == pytest.approx(0.05, abs=2e-3)
    assert data.ncon >= 1


# --- the env ------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["slope", "stairs"])
def test_the_climb_starts_ahead_of_the_front_feet(kind):
    """(The hexapod scene against ray casts: tests/test_terrain_height.py.)"""
    env = gym.make("Hexapod-v1", terrain=kind, **SHORT)
    env.reset(seed=4)
    u = env.unwrapped
    # at the step's near edge (0.95-1.15 m): flat ground under the whole start
    heights = terrain_height(u.model, np.linspace(-1.0, 0.95, 50), 0.0)
    np.testing.assert_array_equal(heights, 0.0)
    assert terrain_height(u.model, 1.8, 0.0) > 0.03
    env.close()


def _shank_contacts(env_kwargs: dict) -> tuple[int, int]:
    """(shank-stair contacts, stair contacts) with a stair box moved onto a tibia's capsule."""
    u = gym.make("Hexapod-v1", terrain="stairs", **SHORT, **env_kwargs).unwrapped
    u.reset(seed=0)
    m, d = u.model, u.data
    body = m.body("front_left_tibia").id
    centre = d.xpos[body] + d.xmat[body].reshape(3, 3) @ np.array([0.0, 0.0, 0.3])
    gid = m.geom("stair_0").id
    size = np.array([0.03, 0.03, 0.03])
    m.geom_size[gid], m.geom_pos[gid] = size, centre
    m.geom_rbound[gid], m.geom_aabb[gid, 3:] = float(np.linalg.norm(size)), size
    mujoco.mj_forward(m, d)
    pairs = [(d.contact[i].geom1, d.contact[i].geom2) for i in range(d.ncon)]
    names = [{m.geom(g).name for g in pair} for pair in pairs if gid in pair]
    return sum("front_left_tibia_collision" in n for n in names), len(names)


def test_shank_collision_works_against_the_stairs():
    shank, total = _shank_contacts({})
    assert shank >= 1 and total >= 1
    shank, total = _shank_contacts({"shank_collision": False})
    assert shank == 0 and total == 0  # only the feet touch the terrain then


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"terrain": "slope", "slope_deg": 30.0}, r"slope_deg must be finite and in \(0, 20\]"),
        ({"terrain": "stairs", "stair_height": 0.2}, r"stair_height must be .* \(0, 0\.1\]"),
        ({"terrain": "stairs", "stair_depth": 0.05}, r"stair_depth must be .* \[0\.15, 1\]"),
        (
            {"terrain": "slope", "terrain_level": 1.5},
            r"terrain_level must be finite and in \[0, 1\]",
        ),
        ({"terrain_level": 0.5}, r"terrain_level .* with terrain='flat' there is none"),
        ({"terrain": "ice"}, r"terrain must be one of \('flat', 'rough', 'step', 'slope', 'st"),
    ],
)
def test_bad_terrain_arguments_are_refused_at_construction(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("Hexapod-v1", **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"terrain": "slope"}, r"terrain 'slope' needs a walkway"),
        ({"terrain": "stairs"}, r"terrain 'stairs' needs a walkway"),
        ({"terrain": "rough", "terrain_level": 0.5}, r"terrain_level must be None"),
    ],
)
def test_the_leg_on_its_rail_refuses_the_walking_menu(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("HexapodLeg-v2", **kwargs)


@pytest.mark.parametrize("kind", list(LEVEL_SCALE))
def test_the_level_sets_the_kind_s_parameter(kind):
    u = gym.make("Hexapod-v1", terrain=kind, terrain_level=0.4, **SHORT).unwrapped
    name, hardest = LEVEL_SCALE[kind]
    assert getattr(u.scenario_runtime.terrain_params, name) == pytest.approx(0.4 * hardest)
    u.reset(seed=2)
    top = float(terrain_height(u.model, np.linspace(-1, 3, 2001), 0.0).max())
    if kind == "rough":  # the field's elevation [0, 1] x 2 r, lowered by r
        hid, gid = u.model.hfield("terrain").id, u.model.geom("terrain").id
        assert u.model.hfield_size[hid, 2] == pytest.approx(2 * 0.4 * hardest)
        assert u.model.geom_pos[gid, 2] == pytest.approx(-0.4 * hardest)
        assert top <= 0.4 * hardest + 1e-12
    elif kind == "step":  # drawn in [0.5, 1] x step_height
        assert 0.5 * 0.4 * hardest - 1e-12 <= top <= 0.4 * hardest + 1e-12
    elif kind == "stairs":
        assert top == pytest.approx(4 * 0.4 * hardest)
    u.set_curriculum(terrain_level=0.0)
    u.reset(seed=2)
    # flat over the walk (the rough field's floor backstop lies 5 cm below, beyond it)
    np.testing.assert_allclose(terrain_height(u.model, np.linspace(-1, 1.2, 401), 0.0), 0.0)


def _episode(env, seed: int, steps: int = 15, options=None) -> list[bytes]:
    obs, _ = env.reset(seed=seed, options=options)
    out = [obs.tobytes()]
    zero = np.zeros(env.action_space.shape, np.float32)
    for _ in range(steps):
        obs, reward, _, _, info = env.step(zero)
        out += [obs.tobytes(), np.float64(reward).tobytes(), info["body_position"].tobytes()]
    return out


@pytest.mark.parametrize("kind", ["rough", "stairs"])
def test_same_seed_and_level_give_the_same_episode_bit_for_bit(kind):
    """An env built at level 0.3 and one built at 0.9 then set to 0.3 (between episodes, after
    an episode at 0.9) walk the same episode from the same seed; the geometry is the same."""
    kwargs = {"terrain": kind, "forward_speed": 0.1, "stand_time": 0.1, "walk_time": 0.5}
    a = gym.make("Hexapod-v1", terrain_level=0.3, **kwargs)
    b = gym.make("Hexapod-v1", terrain_level=0.9, **kwargs)
    _episode(b, seed=5, steps=3)
    run_a = _episode(a, seed=11)
    run_b = _episode(b, seed=11, options={"terrain_level": 0.3})
    assert run_a == run_b
    ma, mb = a.unwrapped.model, b.unwrapped.model
    for field in ("geom_pos", "geom_size", "geom_quat", "geom_rbound", "geom_aabb", "hfield_data"):
        assert getattr(ma, field).tobytes() == getattr(mb, field).tobytes(), field
    assert _episode(a, seed=11) == run_a  # and again
    # another level, another ground from the same seed
    _episode(b, seed=11, steps=0, options={"terrain_level": 0.6})
    assert mb.geom_size.tobytes() != ma.geom_size.tobytes() or kind == "rough"
    assert mb.hfield_size.tobytes() != ma.hfield_size.tobytes() or kind != "rough"


def test_reset_options_and_the_setter_are_checked():
    env = gym.make(
        "Hexapod-v1", terrain="slope", terrain_level=0.2, command_resample_s=2.0, **SHORT
    )
    u = env.unwrapped
    with pytest.raises(
        ValueError, match=r"takes the options \('terrain_level', 'command_range_vx'"
    ):
        env.reset(seed=0, options={"terrain": "rough"})
    with pytest.raises(ValueError, match=r"terrain_level must be finite and in \[0, 1\]"):
        env.reset(seed=0, options={"terrain_level": 2.0})
    with pytest.raises(ValueError, match=r"command_range_vx must be None or a pair|must be a pair"):
        u.set_curriculum(command_range_vx=(0.3, 0.1))
    with pytest.raises(ValueError, match=r"command_range_vx = .*: the legs cannot walk 0.6 alone"):
        u.set_curriculum(command_range_vx=(-0.2, 0.6), terrain_level=0.9)
    assert u.terrain_level == 0.2  # a refused change changes nothing
    np.testing.assert_array_equal(u.command_box[0], (-0.2, 0.3))
    env.reset(seed=0, options={"terrain_level": 0.5, "command_range_vx": (0.0, 0.2)})
    assert u.terrain_level == 0.5 and tuple(u.command_box[0]) == (0.0, 0.2)
    assert u.scenario_runtime.terrain_params.slope_deg == pytest.approx(10.0)
    assert (np.asarray(u._plan.command)[:, 0] >= -1e-12).all()  # drawn from the new range
    u.terrain_level = 0.25  # the property: set_attr reaches set_curriculum
    assert u.scenario_runtime.terrain_params.slope_deg == pytest.approx(5.0)
    u.set_curriculum(command_range_vx=(-0.2, 0.3))  # back to the ranges it was built for
    narrow = {f"command_range_{axis}": (0.0, 0.0) for axis in ("vx", "vy", "yaw")}
    built = gym.make(
        "Hexapod-v1", terrain="slope", command_resample_s=2.0, **narrow, **SHORT
    ).unwrapped
    with pytest.raises(ValueError, match=r"walk x in .* beyond the slope terrain built"):
        built.set_curriculum(command_range_vx=(0.0, 0.2))  # farther than the ground built
    assert tuple(built.command_box[0]) == (0.0, 0.0)
    fixed = gym.make("Hexapod-v1", terrain="slope", **SHORT).unwrapped
    with pytest.raises(ValueError, match="built with one"):
        fixed.set_curriculum(terrain_level=0.5)
    with pytest.raises(ValueError, match="built with a fixed command"):
        fixed.set_curriculum(command_range_vx=(0.0, 0.1))
    with pytest.raises(ValueError, match="takes no options"):
        gym.make("HexapodLeg-v2").reset(seed=0, options={"terrain_level": 0.5})


# --- through vector envs ------------------------------------------------------------------------
def _make(level: float):
    # "module:id": subprocess workers (forkserver) import hexapod_env, which registers it
    return lambda: gym.make(
        "hexapod_env:Hexapod-v1", terrain="stairs", terrain_level=level, **SHORT
    )


def _stair_top(env) -> float:
    m = env.unwrapped.model if hasattr(env, "unwrapped") else env.model
    return float(terrain_height(m, np.linspace(-1, 4, 1001), 0.0).max())


def test_gymnasium_sync_vector_env_changes_the_level_between_episodes():
    envs = gym.vector.SyncVectorEnv([_make(0.0), _make(0.0)])
    envs.reset(seed=3)
    assert [_stair_top(e) for e in envs.envs] == [0.0, 0.0]
    envs.call("set_curriculum", terrain_level=0.5)
    assert envs.get_attr("terrain_level") == (0.5, 0.5)
    envs.reset(seed=3)
    assert [_stair_top(e) for e in envs.envs] == pytest.approx([0.2, 0.2])
    envs.set_attr("terrain_level", [0.25, 1.0])  # one level per env
    envs.reset(seed=3)
    assert [_stair_top(e) for e in envs.envs] == pytest.approx([0.1, 0.4])
    envs.reset(seed=3, options={"terrain_level": 0.75})
    assert [_stair_top(e) for e in envs.envs] == pytest.approx([0.3, 0.3])
    envs.step(np.zeros(envs.action_space.shape, np.float32))
    envs.close()


def test_gymnasium_async_vector_env_changes_the_level_between_episodes():
    envs = gym.vector.AsyncVectorEnv([_make(0.0), _make(0.0)])
    try:
        envs.reset(seed=3)
        envs.call("set_curriculum", terrain_level=0.5)
        assert envs.get_attr("terrain_level") == (0.5, 0.5)
        envs.reset(seed=3, options={"terrain_level": 0.25})
        assert envs.get_attr("terrain_level") == (0.25, 0.25)
    finally:
        envs.close()


def test_sb3_vec_envs_change_the_level_between_episodes():
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    venv = DummyVecEnv([_make(0.0), _make(0.0)])
    venv.seed(3)
    venv.reset()
    venv.env_method("set_curriculum", terrain_level=0.5)
    assert venv.get_attr("terrain_level") == [0.5, 0.5]
    venv.reset()
    assert [_stair_top(e) for e in venv.envs] == pytest.approx([0.2, 0.2])
    venv.env_method("set_curriculum", terrain_level=1.0, indices=[1])
    venv.reset()
    assert [_stair_top(e) for e in venv.envs] == pytest.approx([0.2, 0.4])
    venv.close()
    sub = SubprocVecEnv([_make(0.0), _make(0.0)])
    try:
        sub.env_method("set_curriculum", terrain_level=0.25)
        assert sub.get_attr("terrain_level") == [0.25, 0.25]
        sub.reset()
        sub.step(np.zeros((2, *sub.action_space.shape), np.float32))
    finally:
        sub.close()


def test_a_pickle_keeps_the_curriculum_and_walks_the_same_episode():
    import pickle

    kwargs = {"terrain": "stairs", "command_resample_s": 0.5, "stand_time": 0.1, "walk_time": 1}
    env = gym.make("Hexapod-v1", terrain_level=0.9, **kwargs).unwrapped
    env.set_curriculum(terrain_level=0.3, command_range_vx=(0.0, 0.2))
    clone = pickle.loads(pickle.dumps(env))
    assert clone.terrain_level == 0.3 and tuple(clone.command_box[0]) == (0.0, 0.2)
    assert _episode(clone, seed=4) == _episode(env, seed=4)


def test_mixed_draws_one_kind_per_episode_the_others_flat():
    """``terrain="mixed"``: each reset draws one of rough, step, slope and stairs (first, so a
    seed gives the same kind at every level), shaped at the level; the ground is still exactly
    where the ray casts meet it."""
    env = gym.make("Hexapod-v1", terrain="mixed", terrain_level=0.5, **SHORT)
    u = env.unwrapped
    seen = {}
    xs = np.linspace(-1.0, 3.0, 161)
    for seed in range(12):
        env.reset(seed=seed)
        heights = terrain_height(u.model, xs, 0.0)
        np.testing.assert_allclose(
            heights, _rays(u.model, u.data, xs, np.zeros_like(xs)), rtol=0, atol=1e-6
        )
        seen.setdefault(u.episode_terrain, []).append((seed, float(heights.max())))
    assert set(seen) == {"rough", "step", "slope", "stairs"}
    assert all(top == pytest.approx(4 * 0.05) for _, top in seen["stairs"])  # 4 steps of 5 cm
    assert all(top <= 0.025 + 1e-12 for _, top in seen["step"] + seen["rough"])
    seed, _ = seen["stairs"][0]
    env.reset(seed=seed, options={"terrain_level": 0.25})
    assert u.episode_terrain == "stairs"  # the same kind at another level
    assert float(terrain_height(u.model, xs, 0.0).max()) == pytest.approx(4 * 0.025)
    env.close()


def test_mixed_is_deterministic_across_level_changes():
    kwargs = {"terrain": "mixed", "stand_time": 0.1, "walk_time": 0.5}
    a = gym.make("Hexapod-v1", terrain_level=0.4, **kwargs)
    b = gym.make("Hexapod-v1", terrain_level=1.0, **kwargs)
    for seed in (0, 1, 2, 3):  # b's earlier episodes at level 1 leave nothing behind
        _episode(b, seed=seed, steps=1)
    for seed in (5, 6, 7):
        assert _episode(a, seed=seed, steps=5) == _episode(
            b, seed=seed, steps=5, options={"terrain_level": 0.4}
        )
        ma, mb = a.unwrapped.model, b.unwrapped.model
        for field in ("geom_pos", "geom_size", "geom_quat", "hfield_size", "hfield_data"):
            assert getattr(ma, field).tobytes() == getattr(mb, field).tobytes(), field


def test_the_leg_refuses_mixed():
    with pytest.raises(ValueError, match=r"terrain 'mixed' needs a walkway"):
        gym.make("HexapodLeg-v2", terrain="mixed")


def test_the_sensed_ground_study_writes_both_landings_of_both_cells(tmp_path):
    from hexapod_env.eval.studies import terrain_menu

    results = terrain_menu.main(["--sensed-ground", "--seeds", "1", "--out", str(tmp_path)])
    assert len(results["cells"]) == 2 * 2 * 2
    rough = results["cells"]["rough + 12 kg/sensed/paper"]
    assert rough["payload_kg"] == 12.0 and rough["landing"] == "sensed"
    assert not rough["summary"]["falls"]
    text = (tmp_path / "sensed_ground.md").read_text()
    assert text.count("| rough + 12 kg |") == 4 and text.count("| step |") == 4
