"""The control laws and the hybrid controller: behaviour, and the compiled path vs the reference."""

from __future__ import annotations

import ast
import importlib
import inspect

import mujoco
import numpy as np
import pytest
from numba.core.caching import FunctionCache
from numba.core.registry import CPUDispatcher

from hexapod_env import layout
from hexapod_env.assets import load_leg
from hexapod_env.controllers import GAIN_NAMES, ControllerGains, HybridController, JointReference
from hexapod_env.controllers.fuzzy import LEVELS, fuzzy_gain, table_5_level
from hexapod_env.controllers.hybrid import extenics_law_map
from hexapod_env.decision import extenics
from hexapod_env.decision.dsmt import RULES
from hexapod_env.decision.neutrosophic import Law
from hexapod_env.kinematics import forward_kinematics, inverse_kinematics
from hexapod_env.readouts import LegReadout
from hexapod_env.reference import Phase
from hexapod_env.robot import LegParams

HOME = np.array([0.0, -0.7074832118, 1.1902491351])
CONTACT = (30.0, 0.0)  # (force N, gap m): clearly on the ground
AIR = (0.0, 0.08)  # clearly in the air


def _ref(n, p=(0.0, 0.0, 1.1), q=HOME, phase=Phase.SWING, qd=None, qdd=None):
    return JointReference(
        position=np.tile(np.asarray(p, float), (n, 1)),
        q=np.tile(np.asarray(q, float), (n, 1)),
        qd=np.zeros((n, 3)) if qd is None else np.tile(qd, (n, 1)),
        qdd=np.zeros((n, 3)) if qdd is None else np.tile(qdd, (n, 1)),
        phase=np.full(n, float(phase)),
    )


# --- the fuzzy gain ---------------------------------------------------------------------------
def test_fuzzy_gain_is_eq_17_and_fig_9():
    assert fuzzy_gain(0.0, 0.0) == 50.0
    assert fuzzy_gain(0.0, 20.0) == pytest.approx(58.0)
    assert fuzzy_gain(0.0, -20.0) == pytest.approx(58.0)
    assert fuzzy_gain(1.0, 10.0) == 50.0  # on the line s = s'/10
    assert fuzzy_gain(100.0, -100.0) == pytest.approx(100.0)  # clipped universe


def test_fuzzy_gain_orders_like_table_5():
    """Wherever Table 5 says one cell is bigger than another, the parabola agrees."""
    s_points = [-2.5, -1.5, -0.5, 0.0, 0.5, 1.5, 2.5]
    sd_points = [-15.0, -5.0, 0.0, 5.0, 15.0]
    cells = [(s, sd) for s in s_points for sd in sd_points]
    for a in cells:
        for b in cells:
            la, lb = LEVELS.index(table_5_level(*a)), LEVELS.index(table_5_level(*b))
            if la < lb - 1:  # two grades apart: no overlap of the memberships
                assert fuzzy_gain(*a) < fuzzy_gain(*b), (a, b)


# --- the compiled path equals the reference ---------------------------------------------------
def _random_inputs(rng, n, k):
    q = HOME + rng.normal(scale=0.3, size=(n, 3))
    qd = rng.normal(size=(n, 3))
    force = rng.choice([0.0, 4.0, 5.0, 30.0], size=n) + rng.normal(scale=0.5, size=n)
    gap = rng.choice([0.0, 0.01, 0.05], size=n) + rng.normal(scale=0.003, size=n)
    ref = JointReference(
        position=np.array([0.0, 0.0, 1.1]) + rng.normal(scale=0.01, size=(n, 3)),
        q=q + rng.normal(scale=0.02, size=(n, 3)),
        qd=qd * 0.9,
        qdd=rng.normal(size=(n, 3)),
        phase=np.where(np.arange(n) + k < 10, Phase.HOMING, Phase.SUPPORT).astype(float),
    )
    return q, qd, force, gap, ref


@pytest.mark.parametrize("variant", ["paper", "improved"])
@pytest.mark.parametrize("rule", RULES)
def test_compiled_tick_equals_the_numpy_reference(variant, rule, rng):
    n = 3
    fast = HybridController(variant=variant, rule=rule, n_legs=n, backend="numba")
    slow = HybridController(variant=variant, rule=rule, n_legs=n, backend="numpy")
    worst = 0.0
    for k in range(300):
        q, qd, force, gap, ref = _random_inputs(rng, n, k)
        kwargs = {}
        if k % 50 > 40:  # exercise the command paths too
            kwargs = {"blend": rng.uniform(0, 1, n), "residual": rng.normal(size=(n, 3))}
        elif k % 50 > 35:
            kwargs = {"gain_scale": rng.uniform(0.5, 2.0, size=(n, 9))}
        elif k % 50 > 32:
            kwargs = {"torque": rng.normal(scale=50, size=(n, 3))}
        a = fast.tick(q, qd, force, gap, ref, **kwargs)
        b = slow.tick(q, qd, force, gap, ref, **kwargs)
        worst = max(worst, np.abs(a - b).max())
        np.testing.assert_allclose(fast.state, slow.state, atol=1e-9, equal_nan=True)
    assert worst < 1e-10
    assert fast.diagnostics["switches"].sum() > 10  # the decisions really switched


def test_batch_of_six_equals_six_single_legs(rng):
    batch = HybridController(n_legs=6, variant="improved")
    singles = [HybridController(variant="improved") for _ in range(6)]
    for k in range(100):
        q, qd, force, gap, ref = _random_inputs(rng, 6, k)
        out = batch.tick(q, qd, force, gap, ref)
        for i, c in enumerate(singles):
            one = JointReference(
                *(np.asarray(getattr(ref, f))[i : i + 1] for f in ref.__dataclass_fields__)
            )
            np.testing.assert_array_equal(
                c.tick(q[i : i + 1], qd[i : i + 1], force[i : i + 1], gap[i : i + 1], one)[0],
                out[i],
            )


def test_reset_restores_the_initial_state(rng):
    c = HybridController(variant="improved")
    fresh = c.state.copy()
    for k in range(20):
        c.tick(*_random_inputs(rng, 1, k + 20))
    assert not np.array_equal(c.state, fresh, equal_nan=True)
    c.reset()
    np.testing.assert_array_equal(c.state, fresh)


# --- the decision inside the controller -------------------------------------------------------
def test_homing_forces_kinematic_and_contact_selects_dynamic():
    c = HybridController()
    c.tick(HOME, np.zeros(3), [CONTACT[0]], [CONTACT[1]], _ref(1, phase=Phase.HOMING))
    assert c.law[0] == Law.KINEMATIC  # stable state: homing
    c.tick(HOME, np.zeros(3), [CONTACT[0]], [CONTACT[1]], _ref(1))
    assert c.law[0] == Law.DYNAMIC
    c.tick(HOME, np.zeros(3), [AIR[0]], [AIR[1]], _ref(1))
    assert c.law[0] == Law.KINEMATIC
    np.testing.assert_allclose(c.diagnostics["masses"][0].sum(), 1.0)


def test_the_extenics_decision_maps_evidence_to_laws():
    assert extenics_law_map() == (Law.DYNAMIC, Law.KINEMATIC)  # support -> R2, swing -> R1
    # a rebuilt set where the dynamic law is measured better at everything wins the swing too
    fast_dynamic = extenics.matter_elements_from_measurements(
        {
            "kinematic": {
                "computation_time_us": 900,
                "tracking_time_s": 1.5,
                "tracking_error_mm": 40,
                "payload_error_mm": 45,
                "push_error_mm": 45,
            },
            "dynamic": {
                "computation_time_us": 1.2,
                "tracking_time_s": 0.06,
                "tracking_error_mm": 0.2,
                "payload_error_mm": 0.3,
                "push_error_mm": 0.3,
            },
        }
    )
    decision = extenics.decide(candidates=(fast_dynamic["kinematic"], fast_dynamic["dynamic"]))
    law_map = extenics_law_map(decision)
    assert law_map == (Law.DYNAMIC, Law.DYNAMIC)
    c = HybridController(law_map=law_map)
    c.tick(HOME, np.zeros(3), [AIR[0]], [AIR[1]], _ref(1))
    assert c.law[0] == Law.DYNAMIC  # swing evidence, but the dynamic law was chosen for swing


# --- switching: hard (paper) vs bumpless (improved) -------------------------------------------
def _torque_jump_at_switch(variant):
    c = HybridController(variant=variant)
    q = HOME + 0.02
    taus = []
    for k in range(400):  # 0.2 s in the air (kinematic), then contact (dynamic)
        sensors = AIR if k < 200 else CONTACT
        taus.append(c.tick(q, np.zeros(3), [sensors[0]], [sensors[1]], _ref(1))[0])
    assert c.diagnostics["switches"][0] == 1
    jumps = np.abs(np.diff(np.array(taus), axis=0)).max(axis=1)
    return jumps[195:260].max()


def test_improved_switch_is_bumpless_and_paper_switch_is_not():
    paper_jump = _torque_jump_at_switch("paper")
    improved_jump = _torque_jump_at_switch("improved")
    assert paper_jump > 5.0  # N m in one tick: the hard switch
    assert improved_jump < 0.5 and improved_jump < paper_jump / 10


def test_improved_kinematic_takeover_inherits_the_applied_torque():
    c = HybridController(variant="improved")
    for _ in range(300):
        tau_dyn = c.tick(HOME, np.zeros(3), [CONTACT[0]], [CONTACT[1]], _ref(1))
    tau_kin = c.tick(HOME, np.zeros(3), [AIR[0]], [AIR[1]], _ref(1))
    assert c.law[0] == Law.KINEMATIC
    np.testing.assert_allclose(tau_kin, tau_dyn, atol=1e-9)


# --- closed loop on the MuJoCo leg ------------------------------------------------------------
def _free_leg(params=LegParams()):
    model = load_leg(params)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    return model, mujoco.MjData(model), LegReadout(model)


@pytest.mark.parametrize("target", [(0.1, 0.0, 0.95), (-0.15, 0.05, 1.0), (0.2, -0.1, 0.9)])
def test_kinematic_law_converges_on_reachable_targets(target):
    model, data, leg = _free_leg()
    data.qpos[:] = inverse_kinematics([0.0, 0.0, 1.0])
    c = HybridController()
    ref = _ref(1, p=target, q=inverse_kinematics(target))
    errors = []
    for _ in range(6000):
        q, qd = leg.joint_angles(data), leg.joint_velocities(data)
        data.ctrl[:] = c.tick(q, qd, [AIR[0]], [AIR[1]], ref, blend=[0.0])[0]
        mujoco.mj_step(model, data)
        errors.append(np.linalg.norm(forward_kinematics(leg.joint_angles(data)) - target))
    # no model, gravity on: the integrators find the holding torque; J^T makes it slow
    assert errors[2999] < 5e-3 and errors[-1] < 2e-4


def _track_with_smc(plant_params, seconds=3.0):
    """The dynamic law alone (blend 1) tracking a joint sine on a free leg; returns s and e."""
    model, data, leg = _free_leg(plant_params)
    c = HybridController()  # nominal parameters
    dt = model.opt.timestep
    q0 = HOME
    data.qpos[:] = q0
    amp, w = np.array([0.2, 0.15, 0.2]), 2.0
    s_hist, e_hist = [], []
    for k in range(int(seconds / dt)):
        t = k * dt
        q_ref = q0 + amp * np.sin(w * t)
        qd_ref = amp * w * np.cos(w * t)
        qdd_ref = -amp * w * w * np.sin(w * t)
        q, qd = leg.joint_angles(data), leg.joint_velocities(data)
        ref = _ref(1, q=q_ref, qd=qd_ref, qdd=qdd_ref)
        data.ctrl[:] = c.tick(q, qd, [CONTACT[0]], [CONTACT[1]], ref, blend=[1.0])[0]
        mujoco.mj_step(model, data)
        s_hist.append(c.state[0, layout.S_S_PREV : layout.S_S_PREV + 3].copy())
        e_hist.append(q_ref - q)
    return np.array(s_hist), np.array(e_hist)


def test_sliding_mode_reaches_the_surface_on_the_nominal_model():
    s, e = _track_with_smc(LegParams())
    phi = np.asarray(ControllerGains().sliding.phi)
    after = s[500:]  # after 0.5 s
    assert np.all(np.abs(after) < phi)  # inside the boundary layer, and stays there
    assert np.abs(e[500:]).max() < 2e-3  # rad


def test_sliding_mode_stays_robust_with_an_unknown_payload():
    heavy = LegParams(m3=1.76 + 2.0)  # 2 kg the controller does not know about on the shank
    s, e = _track_with_smc(heavy)
    phi = np.asarray(ControllerGains().sliding.phi)
    assert np.all(np.abs(s[1000:]) < phi)
    assert np.abs(e[1000:]).max() < 1e-2  # rad


# --- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"variant": "fancy"}, "variant"),
        ({"rule": "yager"}, "rule"),
        ({"backend": "cuda"}, "backend"),
        ({"n_legs": 0}, "n_legs"),
        ({"dt": 0.0}, "dt"),
    ],
)
def test_bad_controller_arguments_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        HybridController(**kwargs)


def test_bad_tick_inputs_are_rejected():
    c = HybridController()
    with pytest.raises(ValueError, match="NaN"):
        c.tick([np.nan, 0, 0], np.zeros(3), [0.0], [0.0], _ref(1))
    with pytest.raises(ValueError, match="shape"):
        c.tick(np.zeros(4), np.zeros(3), [0.0], [0.0], _ref(1))
    with pytest.raises(ValueError, match="gain_scale"):
        c.tick(HOME, np.zeros(3), [0.0], [0.0], _ref(1), gain_scale=np.zeros((1, 9)))


# --- forced law -------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", ["paper", "improved"])
@pytest.mark.parametrize("law", ["kinematic", "dynamic"])
def test_forced_law_compiled_equals_reference_and_reports_the_decision(variant, law, rng):
    n = 3
    fast = HybridController(variant=variant, law=law, n_legs=n, backend="numba")
    slow = HybridController(variant=variant, law=law, n_legs=n, backend="numpy")
    decided = set()
    for k in range(300):
        q, qd, force, gap, ref = _random_inputs(rng, n, k)
        kwargs = {"gain_scale": rng.uniform(0.5, 2.0, size=(n, 9))} if k % 50 > 35 else {}
        if k % 50 > 45:
            kwargs["residual"] = rng.normal(size=(n, 3))
        a = fast.tick(q, qd, force, gap, ref, **kwargs)
        b = slow.tick(q, qd, force, gap, ref, **kwargs)
        assert np.abs(a - b).max() < 1e-10
        np.testing.assert_allclose(fast.state, slow.state, atol=1e-9, equal_nan=True)
        decided.update(fast.law.tolist())
        # the applied law is the forced one at every tick, homing included
        assert np.all(fast.diagnostics["blend"] == float(law == "dynamic"))
    assert decided == {Law.KINEMATIC, Law.DYNAMIC}  # the decision kept running and switching
    assert fast.diagnostics["switches"].sum() == 0


@pytest.mark.parametrize("variant", ["paper", "improved"])
def test_threshold_law_is_dynamic_exactly_while_the_force_exceeds_x(variant, rng):
    from hexapod_env.decision.neutrosophic import FIXED_MOUNT_FORCE_PROFILE

    n = 3
    for profile in (None, FIXED_MOUNT_FORCE_PROFILE):
        extra = {} if profile is None else {"force_profile": profile}
        fast = HybridController(variant=variant, law="threshold", n_legs=n, **extra)
        slow = HybridController(
            variant=variant, law="threshold", n_legs=n, backend="numpy", **extra
        )
        threshold = fast.force_profile.threshold
        weights = set()
        for k in range(300):
            q, qd, force, gap, ref = _random_inputs(rng, n, k)
            force = np.where(rng.uniform(size=n) < 0.5, threshold + 1e-9, threshold)
            if k % 7 == 0:
                force[0] = threshold + rng.normal(0, 5)
            a = fast.tick(q, qd, force, gap, ref)
            b = slow.tick(q, qd, force, gap, ref)
            assert np.abs(a - b).max() < 1e-10
            np.testing.assert_allclose(fast.state, slow.state, atol=1e-9, equal_nan=True)
            # homing included: the trigger alone picks the law (at X itself: kinematic)
            np.testing.assert_array_equal(fast.diagnostics["blend"], (force > threshold) * 1.0)
            weights.update(fast.diagnostics["blend"].tolist())
        assert weights == {0.0, 1.0} and fast.diagnostics["switches"].sum() > 0


def test_threshold_law_takes_over_bumplessly_where_the_paper_hybrid_restarts():
    """The trigger switches with the improved variant's integrator handling whatever the
    variant: the dynamic law keeps its integral across an air phase (the paper hybrid
    restarts it at touchdown) and the kinematic law takes over the applied torque."""
    trigger = HybridController(variant="paper", law="threshold")
    q = HOME + 0.03
    for k in range(600):
        sensors = AIR if 200 <= k < 400 else CONTACT
        tau = trigger.tick(q, np.zeros(3), [sensors[0]], [sensors[1]], _ref(1))
        if k == 199:
            before = tau.copy()
        if k == 200:  # lift-off: the kinematic law starts from the applied torque
            np.testing.assert_allclose(tau, before, atol=1e-9)
        if k == 400:  # touchdown: the dynamic integral kept its 200 ticks of contact
            integral = trigger.state[0, layout.S_SMC_INT : layout.S_SMC_INT + 3]
            np.testing.assert_allclose(integral, (HOME - q) * trigger.dt * 201)
    assert trigger.diagnostics["switches"][0] == 2


def test_law_decide_is_the_default_hybrid_bit_for_bit(rng):
    default = HybridController(variant="improved")
    decide = HybridController(variant="improved", law="decide")
    for k in range(300):
        inputs = _random_inputs(rng, 1, k)
        np.testing.assert_array_equal(default.tick(*inputs), decide.tick(*inputs))
    np.testing.assert_array_equal(default.state, decide.state)
    assert default.diagnostics["switches"][0] > 0


@pytest.mark.parametrize("variant", ["paper", "improved"])
def test_forced_law_equals_the_hybrid_when_the_decision_agrees(variant):
    """In the air the decision is kinematic throughout: the forced kinematic law is then the
    hybrid itself, bit for bit (same initialisation, same anti-windup)."""
    hybrid = HybridController(variant=variant)
    forced = HybridController(variant=variant, law="kinematic")
    for k in range(500):
        phase = Phase.HOMING if k < 100 else Phase.SWING
        ref = _ref(1, p=(0.05, 0.0, 1.05), phase=phase)
        q = HOME + 0.01 * np.sin(0.01 * k)
        a = hybrid.tick(q, np.zeros(3), [AIR[0]], [AIR[1]], ref)
        b = forced.tick(q, np.zeros(3), [AIR[0]], [AIR[1]], ref)
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(hybrid.state, forced.state)


def test_forced_law_keeps_its_integrators_where_the_paper_hybrid_resets_them():
    """Paper variant, contact -> air -> contact: the hybrid's dynamic law restarts from a zero
    integral at the second touchdown; the forced dynamic law never does."""
    hybrid = HybridController(variant="paper")
    forced = HybridController(variant="paper", law="dynamic")
    q = HOME + 0.03
    for k in range(600):
        sensors = AIR if 200 <= k < 400 else CONTACT
        hybrid.tick(q, np.zeros(3), [sensors[0]], [sensors[1]], _ref(1))
        forced.tick(q, np.zeros(3), [sensors[0]], [sensors[1]], _ref(1))
        if k == 400:  # first tick of the second contact
            h_int = hybrid.state[0, layout.S_SMC_INT : layout.S_SMC_INT + 3]
            f_int = forced.state[0, layout.S_SMC_INT : layout.S_SMC_INT + 3]
            e = (HOME - q) * hybrid.dt
            np.testing.assert_allclose(h_int, e)  # restarted: one tick of integral
            np.testing.assert_allclose(f_int, e * 401)  # integrated since tick 0
    assert hybrid.diagnostics["switches"][0] == 2 and forced.diagnostics["switches"][0] == 0


def test_blend_and_torque_commands_override_a_forced_law():
    c = HybridController(law="dynamic")
    c.tick(HOME, np.zeros(3), [AIR[0]], [AIR[1]], _ref(1), blend=[0.25])
    assert c.diagnostics["blend"][0] == 0.25
    tau = c.tick(HOME, np.zeros(3), [AIR[0]], [AIR[1]], _ref(1), torque=np.ones((1, 3)))
    np.testing.assert_array_equal(tau, np.ones((1, 3)))


def test_bad_law_is_rejected():
    with pytest.raises(ValueError, match=r"law must be one of \('decide', 'kinematic'"):
        HybridController(law="sliding")


# --- the named layouts (hexapod_env.layout) ----------------------------------------------------
def test_every_layout_tiles_its_columns_without_gaps_or_overlaps():
    for table in layout.LAYOUTS:
        covered = np.zeros(table.size, dtype=int)
        for field in table:
            covered[field.slice] += 1
        assert np.all(covered == 1), table
    # the sizes the arrays are allocated with are the tables' sizes
    assert layout.STATE_SIZE == layout.STATE.size and layout.LOG_SIZE == layout.LOG.size
    assert layout.CONFIG_SIZE == layout.CONFIG.size and layout.REF_SIZE == layout.REFERENCE.size


def test_gain_names_are_the_gain_layouts_rows():
    assert GAIN_NAMES == layout.GAINS.names


# --- the compiled layer (hexapod_env.compiled) and its old path -----------------------------------
COMPILED_MODULES = (
    "leg_model",
    "controller_tick",
    "body_layer",
    "world_loop",
    "observation",
    "walk_plan",
    "integrity_step",
)


def _compiled_module(name):
    return importlib.import_module(f"hexapod_env.compiled.{name}")


def test_every_compiled_function_caches_and_its_module_is_guarded():
    from hexapod_env.compiled import cache_guard

    for name in COMPILED_MODULES:
        module = _compiled_module(name)
        functions = cache_guard.compiled_functions(vars(module))
        assert len(functions) >= 2, name  # its own functions and the guard's fingerprint
        for function in functions:
            assert isinstance(function._cache, FunctionCache), function  # cache=True
        # numba freezes the offsets and constants into its cached code: the module's compiled
        # fingerprint, loaded from the same cache, agrees with the sources it runs
        assert module._cache_fingerprint() == cache_guard.FINGERPRINT, name
        assert not cache_guard.drop_stale_cache(vars(module)), name


def test_no_compiled_code_lives_outside_the_compiled_layer():
    import pkgutil

    import hexapod_env

    for info in pkgutil.walk_packages(hexapod_env.__path__, "hexapod_env."):
        if info.name == "hexapod_env.controllers.kernel":
            continue  # the old path: imports its names from the layer
        module = importlib.import_module(info.name)
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher):
                assert value.py_func.__module__.startswith("hexapod_env.compiled."), (
                    info.name,
                    value,
                )


def test_the_constants_compiled_code_reads_are_covered_by_the_cache_fingerprint():
    """Every global constant a compiled function reads is its module's own (the fingerprint
    hashes the layer's sources), a layout offset, or one of the declared frozen constants."""
    from hexapod_env.compiled import cache_guard

    frozen = {  # by name: kinematics.AXIS_TOLERANCE -> AXIS_TOLERANCE, ...
        key.rsplit(".", 1)[1]: value
        for key, value in cache_guard.FROZEN_CONSTANTS.items()
        if key != "layout.FINGERPRINT"  # the layouts: every offset is checked against them
    }
    for name in COMPILED_MODULES:
        module = _compiled_module(name)
        tree = ast.parse(inspect.getsource(module))
        own = {
            target.id
            for node in tree.body
            if isinstance(node, ast.Assign)
            for target in ast.walk(node)
            if isinstance(target, ast.Name) and isinstance(target.ctx, ast.Store)
        }
        for function in cache_guard.compiled_functions(vars(module)):
            for global_name in function.py_func.__code__.co_names:
                value = vars(module).get(global_name)
                if isinstance(value, (bool, int, float, str)):
                    assert (
                        global_name in own
                        or getattr(layout, global_name, None) == value
                        or frozen.get(global_name) == value
                        or (global_name, value) == ("FINGERPRINT", cache_guard.FINGERPRINT)
                    ), (name, function, global_name)


GUARDED_MODULE = """
import os

from hexapod_env.compiled import cache_guard

if os.environ.get("FAKE_FINGERPRINT"):  # as if the layer's sources or layouts had changed
    cache_guard.FINGERPRINT = os.environ["FAKE_FINGERPRINT"]
from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit


@jit
def answer():
    return 42


@jit
def _cache_fingerprint():
    return FINGERPRINT


DROPPED = drop_stale_cache(globals())
assert answer() == 42
"""


@pytest.mark.slow
def test_the_cache_guard_drops_a_cache_built_for_another_fingerprint(tmp_path):
    """A module's cache built under one fingerprint is dropped (once) under another, as after a
    change to the layouts, a frozen constant or another file of the layer."""
    import os
    import subprocess
    import sys

    # written once: numba itself drops the cache of a file whose timestamp changed
    (tmp_path / "guarded.py").write_text(GUARDED_MODULE, encoding="utf-8")

    def dropped(fake=""):
        result = subprocess.run(
            [sys.executable, "-c", "import guarded; print(guarded.DROPPED)"],
            cwd=tmp_path,
            env={**os.environ, "FAKE_FINGERPRINT": fake},
            capture_output=True,
            text=True,
            check=True,
        )
        return result.stdout.strip() == "True"

    assert not dropped()  # first build: nothing cached yet
    assert not dropped()  # the same fingerprint: the cache is used
    assert dropped("other sources")  # built for the real fingerprint: dropped, rebuilt
    assert not dropped("other sources")
    assert dropped()  # and back


KERNEL_NAMES = {
    "controller_tick": (
        "FEED_FORWARD_MEASURED",
        "FEED_FORWARD_NONE",
        "FEED_FORWARD_PLAN",
        "FORCED_THRESHOLD",
        "LAWS",
        "MODE_BLEND",
        "MODE_DECIDE",
        "MODE_TORQUE",
        "controller_tick",
        "make_config",
        "reset_state",
    ),
    "body_layer": ("body_row",),
    "world_loop": (
        "STATUS_NONFINITE",
        "STATUS_OK",
        "STATUS_WARNING",
        "mj_step_function",
        "simulate",
    ),
    "observation": ("leg_observation",),
}


def test_the_old_kernel_path_gives_the_same_objects():
    """``hexapod_env.controllers.kernel`` (split into hexapod_env.compiled) works for one release:
    every public name it had is the same object as at its new home."""
    import sys
    import warnings

    with warnings.catch_warnings():  # its warning is checked below, on a fresh import
        warnings.simplefilter("ignore", DeprecationWarning)
        from hexapod_env.controllers import kernel

    assert set(kernel.__all__) == {name for names in KERNEL_NAMES.values() for name in names}
    for module, names in KERNEL_NAMES.items():
        for name in names:
            assert getattr(kernel, name) is getattr(_compiled_module(module), name), name
    # the column offsets it re-exported (kernel.R_POS, kernel.L_TAU, kernel.WORK_SIZE, ...)
    names = [n for n in vars(layout) if n.isupper() and n[:2] in ("S_", "R_", "L_", "C_", "A_")]
    assert len(names) > 40 and set(names) <= set(kernel.LAYOUT_NAMES)
    for name in (*kernel.LAYOUT_NAMES, "WORK_SIZE", "REF_SIZE", "OBSERVATION_SIZE"):
        assert getattr(kernel, name) == getattr(layout, name), name
    # importing it warns, naming the new place
    saved = sys.modules.pop("hexapod_env.controllers.kernel")
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            again = importlib.import_module("hexapod_env.controllers.kernel")
    finally:  # the one module object again, for the rest of the session
        sys.modules["hexapod_env.controllers.kernel"] = saved
        importlib.import_module("hexapod_env.controllers").kernel = saved
    moved = [w for w in caught if issubclass(w.category, DeprecationWarning)]
    assert len(moved) == 1 and "moved to hexapod_env.compiled" in str(moved[0].message)
    assert again.simulate is kernel.simulate


def test_controller_state_is_read_through_the_named_columns():
    ctl = HybridController()
    ref = JointReference.from_rows(np.zeros((1, layout.REF_SIZE)))
    ctl.tick(np.zeros((1, 3)), np.zeros((1, 3)), [0.0], [0.5], ref)
    state = ctl.state[0]
    assert state[layout.STATE.slice("masses")].sum() == pytest.approx(1.0)
    assert state[layout.S_BLEND] == 0.0  # homing (phase 0): the kinematic law
    assert layout.STATE["kin_pos"].size == 3 and layout.LOG["q"].offset == layout.L_Q
    with pytest.raises(KeyError, match="fields"):
        layout.STATE["nope"]
