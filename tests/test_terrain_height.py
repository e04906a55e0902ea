"""The ground's height at (x, y) (hexapod_env.terrain.terrain_height) against MuJoCo's own ray
casts, and the hexapod's torso height measured above it (``height_reference="terrain"``)."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.terrain import TerrainParams, add_terrain, randomize_terrain, terrain_height

# only the terrain's geoms (group 0): the robot's are in groups 2-4
_TERRAIN_GROUP = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
SHORT = {"stand_time": 0.2, "walk_time": 1.0}


def _ray_down(model, data, x, y, top=5.0) -> float:
    """World z where a ray cast straight down from (x, y, top) meets a terrain geom."""
    geomid = np.zeros(1, dtype=np.int32)
    dist = mujoco.mj_ray(
        model,
        data,
        np.array([x, y, top]),
        np.array([0.0, 0.0, -1.0]),
        _TERRAIN_GROUP,
        1,
        -1,
        geomid,
    )
    assert dist >= 0, f"the ray from ({x}, {y}) hit nothing"
    return top - dist


def _scene(kind: str, seed: int, params: TerrainParams | None = None):
    params = TerrainParams() if params is None else params
    spec = mujoco.MjSpec()
    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 0.05]
    add_terrain(spec, kind, params)
    model = spec.compile()
    randomize_terrain(model, kind, np.random.default_rng(seed), params)
    return model, mujoco.MjData(model)


@pytest.mark.parametrize("kind", ["flat", "rough", "step"])
@pytest.mark.parametrize("seed", [3, 11])
def test_height_matches_mujoco_ray_casts_in_a_bare_scene(kind, seed):
    model, data = _scene(kind, seed)
    mujoco.mj_forward(model, data)
    rng = np.random.default_rng(seed)
    # the rough field covers x in [-1, 2], y in [-0.5, 0.5]: sample beyond it too (the floor)
    xs, ys = rng.uniform(-1.5, 2.5, 400), rng.uniform(-0.8, 0.8, 400)
    heights = terrain_height(model, xs, ys)
    rays = np.array([_ray_down(model, data, x, y) for x, y in zip(xs, ys, strict=True)])
    np.testing.assert_allclose(heights, rays, rtol=0, atol=1e-6)
    if kind == "flat":
        assert np.all(heights == 0.0)
    else:  # the samples meet the terrain, not only the floor
        assert np.ptp(heights) > 0.005


def test_height_on_a_hand_built_heightfield_is_its_two_triangles_per_cell():
    """A 2 x 2 cell field with known corners: each cell is cut along its (c, r)-(c+1, r+1)
    diagonal into two planes, as MuJoCo collides with it."""
    spec = mujoco.MjSpec()
    floor = spec.worldbody.add_geom()
    floor.name, floor.type, floor.size = "floor", mujoco.mjtGeom.mjGEOM_PLANE, [0, 0, 0.05]
    field = spec.add_hfield()
    field.name, field.nrow, field.ncol = "terrain", 3, 3
    field.size = [1.0, 1.0, 0.5, 0.1]  # x, y in [-1, 1]: cells of 1 m; elevation x 0.5 m
    corners = np.array([[0.0, 1.0, 0.0], [0.2, 0.6, 0.4], [1.0, 0.0, 0.8]])  # rows along y
    field.userdata = corners.ravel().tolist()
    geom = spec.worldbody.add_geom()
    geom.name, geom.type, geom.hfieldname = "terrain", mujoco.mjtGeom.mjGEOM_HFIELD, "terrain"
    model = spec.compile()
    z = lambda v: 0.5 * v  # noqa: E731
    # the grid points themselves
    for r, y in enumerate((-1.0, 0.0, 1.0)):
        for c, x in enumerate((-1.0, 0.0, 1.0)):
            assert terrain_height(model, x, y) == pytest.approx(z(corners[r, c]), abs=1e-7)
    # cell (r=0, c=0): below the diagonal (fx > fy) the plane through (0,0), (1,0), (1,1)
    fx, fy = 0.75, 0.25
    lower = (
        corners[0, 0] + fx * (corners[0, 1] - corners[0, 0]) + fy * (corners[1, 1] - corners[0, 1])
    )
    assert terrain_height(model, -1 + fx, -1 + fy) == pytest.approx(z(lower), abs=1e-7)
    # above it (fy > fx) the plane through (0,0), (0,1), (1,1)
    fx, fy = 0.25, 0.75
    upper = (
        corners[0, 0] + fy * (corners[1, 0] - corners[0, 0]) + fx * (corners[1, 1] - corners[1, 0])
    )
    assert terrain_height(model, -1 + fx, -1 + fy) == pytest.approx(z(upper), abs=1e-7)
    # outside the field: the floor
    assert terrain_height(model, 1.5, 0.0) == 0.0
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for x, y in ((-0.25, -0.75), (0.3, 0.6), (0.9, -0.1)):
        assert terrain_height(model, x, y) == pytest.approx(_ray_down(model, data, x, y), abs=1e-6)


def test_step_height_is_the_box_top_inside_its_footprint_and_the_floor_outside():
    params = TerrainParams(step_height=0.04)
    model, _ = _scene("step", 5, params)
    gid = model.geom("step").id
    (px, py, pz), (sx, sy, sz) = model.geom_pos[gid], model.geom_size[gid]
    inside = terrain_height(model, [px - sx + 1e-9, px, px + sx - 1e-9], [0.0, py + sy - 1e-9, 0])
    np.testing.assert_array_equal(inside, pz + sz)
    assert 0.02 <= pz + sz <= 0.04  # drawn in [0.5, 1] x step_height
    np.testing.assert_array_equal(terrain_height(model, [px - sx - 1e-6, px + sx + 1e-6], 0.0), 0.0)
    assert terrain_height(model, 0.0, 0.0).shape == ()  # scalars in, a 0-d array out


@pytest.mark.parametrize("terrain", ["rough", "step", "slope", "stairs", "mixed"])
def test_hexapod_scene_matches_ray_casts(terrain):
    env = gym.make("Hexapod-v1", terrain=terrain, **SHORT)
    env.reset(seed=4)
    u = env.unwrapped
    rng = np.random.default_rng(4)
    xs, ys = rng.uniform(-1.5, 2.0, 300), rng.uniform(-0.7, 0.7, 300)
    rays = [_ray_down(u.model, u.data, x, y) for x, y in zip(xs, ys, strict=True)]
    np.testing.assert_allclose(terrain_height(u.model, xs, ys), rays, rtol=0, atol=1e-6)
    # the env's ground under the torso is the mean under its six hips
    hips = u.data.xpos[[u.model.body(p + "coxa").id for p in u._prefixes]]
    expected = np.mean([_ray_down(u.model, u.data, x, y) for x, y in hips[:, :2]])
    assert u.ground_height() == pytest.approx(expected, abs=1e-6)


def test_flat_ground_height_is_world_z_bit_for_bit():
    """On flat ground the terrain reference changes nothing: the observation, info and reward
    of Hexapod-v1 with either reference are the same bytes."""
    runs = []
    for reference in ("terrain", "world"):
        env = gym.make("Hexapod-v1", height_reference=reference, **SHORT)
        obs, _ = env.reset(seed=0)
        out = [obs.tobytes()]
        for _ in range(20):
            obs, reward, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
            out += [obs.tobytes(), reward, info["body_height"]]
        runs.append(out)
    assert runs[0] == runs[1]


def _stand_on_raised_step(reference: str, seed: int = 0):
    """Hexapod-v1 standing still on the step box made 3 m long under all six feet: the robot
    placed on it (torso raised by the step's height) and left to the built-in controller."""
    env = gym.make(
        "Hexapod-v1",
        terrain="step",
        step_height=0.05,
        forward_speed=0.0,
        stand_time=3.0,
        walk_time=0.5,
        height_reference=reference,
    )
    env.reset(seed=seed)
    u = env.unwrapped
    m, d = u.model, u.data
    gid = m.geom("step").id
    top = float(m.geom_pos[gid, 2] + m.geom_size[gid, 2])
    # one box under the whole robot: size, position and its bounding volumes (broad phase)
    m.geom_size[gid, :2] = [1.5, 1.0]
    m.geom_pos[gid, :2] = [0.0, 0.0]
    m.geom_rbound[gid] = float(np.linalg.norm(m.geom_size[gid]))
    m.geom_aabb[gid, 3:] = m.geom_size[gid]
    d.qpos[u.physics.root_qpos + 2] += top
    mujoco.mj_forward(m, d)
    infos, rewards = [], []
    zero = np.zeros(env.action_space.shape, np.float32)
    for _ in range(100):  # 2 s standing
        _, _, terminated, _, info = env.step(zero)
        infos.append(info)
        rewards.append(info["reward_height"])
        if terminated:
            break
    return top, infos, terminated


def test_standing_correctly_on_the_step_is_not_penalised():
    top, infos, terminated = _stand_on_raised_step("terrain")
    assert 0.025 <= top <= 0.05
    assert not terminated
    last = infos[-1]
    # the torso stands at its nominal height above the step (world z raised by the step)
    assert last["body_position"][2] == pytest.approx(1.15 + top, abs=0.01)
    assert last["body_height"] == pytest.approx(1.15, abs=0.01)
    assert last["reward_height"] > -0.1  # under 1 cm of error at the default weight 0.1 per cm
    # measured in world z the same stance is off by the step's height: penalised
    top_w, infos_w, _ = _stand_on_raised_step("world")
    assert top_w == top
    assert infos_w[-1]["body_height"] == pytest.approx(1.15 + top, abs=0.01)
    assert infos_w[-1]["reward_height"] < last["reward_height"] - 0.2
