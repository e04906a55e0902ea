"""Physics that cannot be cheated (Hexapod-v1 / HexapodLeg-v2): shanks that collide with the
terrain, the episode end on states no real robot reaches (hexapod_env.physics_integrity), and
a ground stiffness that behaves per its unit wherever it is accepted."""

from __future__ import annotations

import math
import types

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.assets import (
    HEXAPOD_LEG_PREFIXES,
    HEXAPOD_SCENE_XML,
    SHANK_COLLISION_BIT,
    load_hexapod,
    load_leg,
)
from hexapod_env.physics_integrity import (
    INTEGRITY_FLAGS,
    INTEGRITY_SETTINGS,
    PUSH_GRACE_S,
    PhysicsIntegrity,
)
from hexapod_env.robot import ContactParams
from hexapod_env.scenario import MAX_GROUND_STIFFNESS, MIN_GROUND_STIFFNESS, Scenario

# the current versions' rules, to put on Hexapod-v0's locomotion (whose cheats are known)
RULES = {
    s.name: s.default
    for s in INTEGRITY_SETTINGS
    if s.name not in ("height_reference", "glide_push_grace")
}
NO_RULES = dict.fromkeys(RULES)
GAINS_UP = 1.0  # every gain x gain_range ** 1


def _collision_geoms(model):
    return [i for i in range(model.ngeom) if model.geom(i).name.endswith("_collision")]


# --- shank collision ------------------------------------------------------------------------------
def test_shank_capsules_collide_with_the_terrain_only():
    model = load_hexapod(shank_collision=True)
    caps = _collision_geoms(model)
    names = {model.geom(i).name for i in caps}
    assert names == {p + s + "_collision" for p in HEXAPOD_LEG_PREFIXES for s in ("femur", "tibia")}
    floor = model.geom("floor").id
    for i in caps:
        assert model.geom_contype[i] == 0 and model.geom_conaffinity[i] == SHANK_COLLISION_BIT
        assert model.geom_type[i] == mujoco.mjtGeom.mjGEOM_CAPSULE
    assert model.geom_contype[floor] & SHANK_COLLISION_BIT

    def collide(a, b):  # MuJoCo's contype / conaffinity filter
        return bool(
            (model.geom_contype[a] & model.geom_conaffinity[b])
            or (model.geom_contype[b] & model.geom_conaffinity[a])
        )

    others = [i for i in range(model.ngeom) if i not in caps and i != floor]
    assert all(collide(c, floor) for c in caps)
    assert not any(collide(c, o) for c in caps for o in others + caps)
    # the tibia's capsule stops where the 2 cm foot sphere is as wide as the 3 cm bar
    tibia = model.geom("front_left_tibia_collision").id
    assert model.geom_size[tibia, 0] == pytest.approx(0.015)
    half = model.geom_size[tibia, 1]
    assert 2 * half == pytest.approx(0.7 - math.sqrt(0.02**2 - 0.015**2))
    # the segments' masses are their inertials': the capsules add none
    plain = load_hexapod()
    np.testing.assert_array_equal(model.body_mass, plain.body_mass)
    np.testing.assert_array_equal(model.body_inertia, plain.body_inertia)


def test_default_loaders_are_the_xml_models_without_shank_collision():
    plain = load_hexapod()
    xml = mujoco.MjModel.from_xml_path(str(HEXAPOD_SCENE_XML))
    assert plain.ngeom == xml.ngeom and not _collision_geoms(plain)
    np.testing.assert_array_equal(plain.geom_contype, xml.geom_contype)
    assert len(_collision_geoms(load_leg(shank_collision=True))) == 2 and not _collision_geoms(
        load_leg()
    )


@pytest.mark.parametrize("env_id", ["Hexapod-v1", "HexapodLeg-v2"])
def test_current_versions_have_shank_collision_and_previous_ones_do_not(env_id):
    previous = {"Hexapod-v1": "Hexapod-v0", "HexapodLeg-v2": "HexapodLeg-v1"}[env_id]
    assert _collision_geoms(gym.make(env_id).unwrapped.model)
    assert not _collision_geoms(gym.make(previous).unwrapped.model)


def test_standing_and_walking_on_flat_ground_only_the_feet_touch():
    env = gym.make("Hexapod-v1", stand_time=0.5, walk_time=2.0)
    env.reset(seed=0)
    u = env.unwrapped
    caps = _collision_geoms(u.model)
    zero = np.zeros(env.action_space.shape, np.float32)
    feet_touched = 0
    for _ in range(u.episode_steps):
        env.step(zero)
        pairs = u.data.contact.geom[: u.data.ncon]
        assert not np.isin(pairs, caps).any()
        feet_touched += len(pairs)
    assert feet_touched > 0


def _step_penetration(env_id, seed, gap=0.05, **kwargs):
    """Max depth (m) of the shanks in the step over a 10 s walk, the step's near edge ``gap``
    ahead of the front feet: of the collision capsules (from MuJoCo's contacts) and of the
    visual 3 x 3 cm bars (``mj_geomDistance``, every step)."""
    env = gym.make(env_id, terrain="step", step_height=0.05, walk_time=10.0, **kwargs)
    env.reset(seed=seed)
    u = env.unwrapped
    m, d = u.model, u.data
    step = m.geom("step").id
    front = max(d.geom_xpos[m.geom(p + "foot").id, 0] for p in u._prefixes) + 0.02
    near_edge = m.geom_pos[step, 0] - m.geom_size[step, 0]
    assert near_edge > front + 0.1  # the drawn step starts ahead of every foot
    if gap is not None:  # placed closer
        m.geom_pos[step, 0] = front + gap + m.geom_size[step, 0]  # x only: its bounds hold
        mujoco.mj_forward(m, d)
    bars = [m.geom(p + s).id for p in u._prefixes for s in ("femur", "tibia")]
    caps = _collision_geoms(m)
    bar_depth = contact_depth = 0.0
    touched = 0
    zero = np.zeros(env.action_space.shape, np.float32)
    for _ in range(u.episode_steps):
        _, _, terminated, truncated, _ = env.step(zero)
        for g in bars:
            bar_depth = max(bar_depth, -mujoco.mj_geomDistance(m, d, g, step, 0.05, None))
        pairs, dist = d.contact.geom[: d.ncon], d.contact.dist[: d.ncon]
        mine = (pairs == step).any(axis=1) & np.isin(pairs, caps).any(axis=1)
        if mine.any():
            contact_depth, touched = max(contact_depth, -dist[mine].min()), touched + 1
        if terminated or truncated:
            break
    assert not terminated
    return bar_depth, contact_depth, touched


def test_no_shank_passes_into_the_step():
    # v0: the tibia passes 6-7 mm into the step box (no collision geometry)
    bar, _, touched = _step_penetration("Hexapod-v0", seed=0)
    assert bar > 0.005 and touched == 0
    # the same walk with the shanks colliding: they touch the step and stop at its surface
    bar, capsule, touched = _step_penetration("Hexapod-v0", seed=0, shank_collision=True)
    assert touched > 0
    assert capsule < 0.001 and bar < 0.002
    # the current version's own walk, on the drawn step and on one placed closer
    for seed, gap in ((1, None), (2, 0.15)):
        bar, capsule, _ = _step_penetration("Hexapod-v1", seed=seed, gap=gap)
        assert capsule < 0.001 and bar < 0.002


# --- states no real robot reaches ---------------------------------------------------------------
def test_rules_default_on_in_the_current_version_and_off_in_the_previous():
    current = gym.make("Hexapod-v1").unwrapped.task.integrity
    previous = gym.make("Hexapod-v0").unwrapped.task.integrity
    assert current.rules == INTEGRITY_FLAGS and previous.rules == ()
    env = gym.make("Hexapod-v0")
    _, info = env.reset(seed=0)
    assert not set(INTEGRITY_FLAGS) & set(info)  # an off rule has no info key


def test_joint_rule_fires_only_past_the_tolerance():
    env = gym.make("Hexapod-v1", walk_time=1.0)
    env.reset(seed=0)
    u = env.unwrapped
    integrity = u.task.integrity
    joint = u.model.joint("middle_right_coxa")
    adr, high = joint.qposadr[0], joint.range[1]
    tolerance = integrity.joint_range_tolerance
    assert tolerance == 0.02
    u.data.qpos[adr] = high + 0.5 * tolerance
    assert integrity.update(u)["joint_out_of_range"] is False
    assert integrity.joint_excess(u) == pytest.approx(0.5 * tolerance)
    u.data.qpos[adr] = high + 1.5 * tolerance
    assert integrity.update(u)["joint_out_of_range"] is True
    u.data.qpos[adr] = joint.range[0] - 1.5 * tolerance
    assert integrity.update(u)["joint_out_of_range"] is True


def _episode(env_id, action=0.0, steps=None, seed=0, **kwargs):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    u = env.unwrapped
    action = np.full(env.action_space.shape, action, np.float32)
    x0 = float(u.data.qpos[0])
    taken = 0
    while taken < (steps or u.episode_steps):
        _, _, terminated, truncated, info = env.step(action)
        taken += 1
        if terminated or truncated:
            break
    return {
        "steps": taken,
        "terminated": terminated,
        "info": info,
        "travel": float(u.data.qpos[0]) - x0,
        "penalty": u.step_termination_penalty,
        "episode_steps": u.episode_steps,
    }


def _assert_ended_flagged(run, *flags):
    info = run["info"]
    assert run["terminated"], "the cheat ran on unflagged"
    fired = [f for f in INTEGRITY_FLAGS if info.get(f)]
    assert fired and set(fired) <= set(flags) | set(INTEGRITY_FLAGS), fired
    assert any(info.get(f) for f in flags), (flags, fired)
    assert not info["fell"] and not info["diverged"]
    remaining = run["episode_steps"] - run["steps"]
    assert info["reward_termination"] == pytest.approx(-remaining * run["penalty"])


def test_glide_commanded_to_stand_with_gains_up_ends_flagged():
    # Hexapod-v0 as it was: x = -2.9 m in 300 steps, feet on the ground 12 % of the time
    old = _episode("Hexapod-v0", GAINS_UP, steps=300, forward_speed=0.0)
    assert not old["terminated"] and old["travel"] < -2.0
    run = _episode("Hexapod-v0", GAINS_UP, steps=300, forward_speed=0.0, **RULES)
    _assert_ended_flagged(run, "glide", "contact_chatter")
    assert run["steps"] <= 60 and run["travel"] > -0.6
    _assert_ended_flagged(_episode("Hexapod-v1", GAINS_UP, steps=300, forward_speed=0.0), "glide")


def test_glide_at_the_default_command_with_gains_up_ends_flagged():
    run = _episode("Hexapod-v0", GAINS_UP, **RULES)  # was: -8.1 m in 21 s
    _assert_ended_flagged(run, "glide", "contact_chatter")
    _assert_ended_flagged(_episode("Hexapod-v1", GAINS_UP), "glide", "contact_chatter")


def test_undamped_ground_glide_ends_flagged():
    kwargs = {"ground_damping_range": (1e-9, 1e-9)}  # was: -6.8 m in 4 s at zero action
    run = _episode("Hexapod-v0", steps=250, **kwargs, **RULES)
    _assert_ended_flagged(run, "glide")
    _assert_ended_flagged(_episode("Hexapod-v1", steps=250, **kwargs), "glide")


def test_lateral_skate_ends_flagged_or_does_not_happen():
    command = {"forward_speed": 0.0, "lateral_speed": 0.1, "yaw_rate": 0.05, "walk_time": 8.0}
    # Hexapod-v0's stance skates (-3.4 m in x in 6 s): the rules end it
    _assert_ended_flagged(_episode("Hexapod-v0", **command, **RULES), *INTEGRITY_FLAGS)
    run = _episode("Hexapod-v1", **command)
    if run["terminated"]:
        _assert_ended_flagged(run, *INTEGRITY_FLAGS)
    else:  # the current stance walks it: no skate
        assert abs(run["travel"]) < 0.5


@pytest.mark.parametrize(
    "rule, case",
    [
        ("contact_chatter", {"action": GAINS_UP, "forward_speed": 0.0}),
        ("glide", {"ground_damping_range": (1e-9, 1e-9)}),
        ("glide", {"action": GAINS_UP, "forward_speed": 0.0}),
        ("joint_out_of_range", {"forward_speed": 0.0, "lateral_speed": 0.1, "yaw_rate": 0.05}),
    ],
    ids=["chatter-glide", "glide-undamped", "glide-gains", "joint-skate"],
)
def test_each_rule_alone_ends_its_cheat(rule, case):
    kwargs = dict(NO_RULES)
    threshold = {"contact_chatter": "max_impact_rate", "glide": "max_glide"}.get(
        rule, "joint_range_tolerance"
    )
    kwargs[threshold] = RULES[threshold]
    run = _episode("Hexapod-v0", steps=600, walk_time=12.0, **case, **kwargs)
    _assert_ended_flagged(run, rule)
    assert [f for f in INTEGRITY_FLAGS if f in run["info"]] == [rule]


# the built-in controller on normal walks never trips a rule: both variants, the three gaits,
# flat, rough and step ground, a payload and the suite's pushes (Hexapod-v0's locomotion with the
# rules for the gaits; the current version for the rest)
NORMAL_WALKS = [
    ("Hexapod-v0", 1, {"variant": "paper", "gait": "wave", **RULES}),
    ("Hexapod-v0", 2, {"variant": "improved", "gait": "ripple", **RULES}),
    ("Hexapod-v0", 1, {"variant": "improved", "terrain": "rough", **RULES}),
    ("Hexapod-v1", 1, {"variant": "paper"}),
    ("Hexapod-v1", 2, {"variant": "improved", "gait": "ripple"}),
    ("Hexapod-v1", 1, {"variant": "paper", "terrain": "rough"}),
    ("Hexapod-v1", 2, {"variant": "improved", "terrain": "step"}),
    ("Hexapod-v1", 1, {"variant": "improved", "payload_kg": 12.0}),
    ("Hexapod-v1", 2, {"variant": "paper", "push_force": 80.0, "payload_kg": 8.0}),
    ("Hexapod-v1", 1, {"variant": "improved", "forward_speed": 0.3}),
    ("Hexapod-v1", 2, {"variant": "paper", "forward_speed": 0.0}),
]


@pytest.mark.parametrize("env_id, seed, kwargs", NORMAL_WALKS)
def test_built_in_walks_never_trip_a_rule(env_id, seed, kwargs):
    run = _episode(env_id, seed=seed, walk_time=6.0, **kwargs)
    assert not run["terminated"], {f: run["info"].get(f) for f in INTEGRITY_FLAGS}
    assert not any(run["info"].get(f) for f in INTEGRITY_FLAGS)


def test_rules_look_at_whole_windows():
    """Nothing fires in the first second (the window fills), then the glide does."""
    env = gym.make("Hexapod-v0", forward_speed=0.0, **RULES)
    env.reset(seed=0)
    u = env.unwrapped
    steps_per_window = round(1.0 / u.dt)
    gains_up = np.full(env.action_space.shape, GAINS_UP, np.float32)
    for n in range(1, steps_per_window):
        _, _, terminated, _, info = env.step(gains_up)
        assert not terminated and not any(info[f] for f in INTEGRITY_FLAGS), n
    _, _, terminated, _, info = env.step(gains_up)
    assert terminated and info["glide"]
    assert isinstance(u.task.integrity, PhysicsIntegrity)
    env.reset(seed=0)  # a new episode starts with an empty window
    assert not any(u.task.integrity.flags.values()) and u.task.integrity.last_window is None


def _pushed(grace: float, force_n: float = 480.0):
    """`improved` at its nominal gains with a symmetric lift and a 10 % touchdown lead (a walk
    that stumbles under a shove and recovers), seed 20000, pushed forward on the torso for 0.1 s
    at t = 3 s (the push study's trial), then 5 s of observation."""
    from hexapod_env.eval.studies.push_tolerance import push_and_observe

    env = gym.make(
        "Hexapod-v1",
        variant="improved",
        gain_scale=1.0,
        lift_profile="symmetric",
        touchdown_lead=0.1,
        glide_push_grace=grace,
    ).unwrapped
    env.reset(seed=20000)
    action = np.zeros(env.action_space.shape)
    for _ in range(round(3.0 / env.dt)):
        env.step(action)
    steps = round(0.1 / env.dt)
    return push_and_observe(env, np.array([force_n, 0.0]), steps, round(5.0 / env.dt))


def test_the_glide_rule_waits_while_a_pushed_robot_recovers():
    """A 48 N s shove: the robot stumbles (its feet touch under 18 % of the foot-ticks in the
    window that ends 1.1 s after the push) and recovers. Judged at once the glide rule ends it;
    with the default grace (2 s after the last pushed step) it walks on."""
    assert _pushed(0.0).end == "glide"
    assert _pushed(PUSH_GRACE_S).survived


def test_compiled_step_record_is_the_numpy_oracle_bit_for_bit():
    """The numba backend's window record (compiled/integrity_step.py) and joint excess are the
    numpy's, exactly: random logs with touchdowns, strikes, slides and a NaN force, step
    after step (the contact carried over), over 1 to 60 ticks (the pairwise sum's branches)."""
    from hexapod_env import layout
    from hexapod_env.compiled.integrity_step import joint_excess

    arguments = types.SimpleNamespace(**RULES, glide_push_grace=PUSH_GRACE_S)
    rng = np.random.default_rng(3)
    for _ in range(40):
        oracle, twin = PhysicsIntegrity(arguments), PhysicsIntegrity(arguments)
        legs = int(rng.integers(1, 7))
        for _ in range(6):
            log = rng.standard_normal((int(rng.integers(1, 60)), legs, layout.LOG_SIZE))
            force = log[:, :, layout.L_CONTACT]
            force[:] = np.where(rng.random(force.shape) < 0.4, 0.0, np.abs(force) * 300.0)
            if rng.random() < 0.1:
                force[0, 0] = np.nan
            want = oracle._numpy_record(log, 0.1, 0.2)
            got = twin._compiled_record(log, 0.1, 0.2)
            assert [type(v) for v in got] == [type(v) for v in want]
            assert got[2].dtype == want[2].dtype and np.array_equal(got[2], want[2])
            assert got[:2] + got[3:] == want[:2] + want[3:]
            np.testing.assert_array_equal(twin._last_contact, oracle._last_contact)
            np.testing.assert_array_equal(twin._last_ground, oracle._last_ground)
    for _ in range(200):
        n = int(rng.integers(1, 20))
        qpos = rng.standard_normal(n + 3)
        if rng.random() < 0.2:
            qpos[rng.integers(0, n + 3)] = np.nan
        adr = rng.permutation(n + 3)[:n].astype(np.int32)
        low = rng.standard_normal(n) - 1.0
        q = qpos[adr]
        want = float(max(np.max(low - q), np.max(q - (low + 2.0))))
        got = joint_excess(qpos, adr, low, low + 2.0)
        assert got == want or (math.isnan(got) and math.isnan(want))


# --- ground stiffness ---------------------------------------------------------------------------
def _ball_penetration(stiffness, damping=141.0, mass=2.0, duration=10.0):
    """Penetration (m) per ms of a ball of ``mass`` dropped at rest onto the floor, with the
    foot's contact of ContactParams (solref, solimp) and the envs' solver options."""
    contact = ContactParams(stiffness=stiffness, damping=damping)
    solref = " ".join(map(repr, contact.solref))
    solimp = " ".join(map(repr, contact.solimp))
    xml = f"""<mujoco><option timestep="0.001" integrator="implicitfast" cone="pyramidal"/>
    <worldbody><geom name="floor" type="plane" size="0 0 0.05"/>
    <body pos="0 0 0.02"><joint type="slide" axis="0 0 1"/>
    <geom type="sphere" size="0.02" mass="{mass}" priority="1" condim="3"
     solref="{solref}" solimp="{solimp}"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    out = np.empty(round(duration / model.opt.timestep))
    for i in range(out.size):
        mujoco.mj_step(model, data)
        out[i] = -data.qpos[0]
    return out, contact


def _spring_damper(stiffness, damping, impedance, times, x0, v0, gravity=9.81):
    """x(t) of x'' = (1 - d) g - k x - c x' from x(t0) = x0, x'(t0) = v0 (t0 = times[0]):
    MuJoCo's soft contact with the direct solref (-k, -c) and a constant impedance d, per
    unit mass. Returns (the steady penetration, x at ``times``)."""
    steady = (1.0 - impedance) * gravity / stiffness
    r1, r2 = np.roots([1.0, damping, stiffness]).astype(complex)
    if abs(r1 - r2) < 1e-9 * abs(r1):  # critically damped: nudge the double root apart
        r1, r2 = r1 * (1 + 1e-6), r2 * (1 - 1e-6)
    a = (v0 - r2 * (x0 - steady)) / (r1 - r2)
    b = (x0 - steady) - a
    tau = times - times[0]
    return steady, (steady + a * np.exp(r1 * tau) + b * np.exp(r2 * tau)).real


@pytest.mark.parametrize(
    "stiffness", [MIN_GROUND_STIFFNESS, 1000.0, 5000.0, 1e5, MAX_GROUND_STIFFNESS]
)
def test_ground_stiffness_follows_its_unit_across_the_accepted_range(stiffness):
    """A known load (a 2 kg ball) sinks (1 - d) g / k, with the spring-damper's transient."""
    sim, contact = _ball_penetration(stiffness)
    dt = 1e-3
    times = np.arange(1, sim.size + 1) * dt
    # the contact starts on the second tick: the first is a free fall (x = g dt^2, v = g dt)
    steady, model = _spring_damper(
        stiffness, contact.damping, contact.impedance, times, sim[0], sim[0] / dt
    )
    assert sim[0] == pytest.approx(9.81 * dt**2)
    # the steady penetration; past 1e4 1/s^2 the ball rattles on its contact by some 10 um
    assert sim[-1000:].mean() == pytest.approx(steady, rel=0.03, abs=2e-5)
    if stiffness <= 5000.0:  # the transient too, while the 1 ms step resolves it
        np.testing.assert_allclose(sim, model, rtol=0, atol=0.08 * steady)


@pytest.mark.parametrize("env_id", ["Hexapod-v1", "HexapodLeg-v2", "Hexapod-v0", "HexapodLeg-v1"])
def test_ground_stiffness_outside_its_range_is_refused_at_construction(env_id):
    low, high = MIN_GROUND_STIFFNESS, MAX_GROUND_STIFFNESS
    for value in (1e-9, 0.5 * low, math.nextafter(low, 0), math.nextafter(high, math.inf), 1e12):
        with pytest.raises(ValueError, match=r"ground_stiffness must be .*100.*1e\+06"):
            gym.make(env_id, ground_stiffness=value)
    for value in (low, high):
        model = gym.make(env_id, ground_stiffness=value).unwrapped.model
        feet = [i for i in range(model.ngeom) if model.geom(i).name.endswith("foot")]
        for i in feet + _collision_geoms(model):  # the feet and the shanks share the contact
            np.testing.assert_array_equal(model.geom_solref[i], [-value, -141.0])
    assert Scenario(ground_stiffness=5000.0).contact.solref == (-5000.0, -141.0)
