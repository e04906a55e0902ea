"""The contact term of the reward (``reward_contact``, hexapod_env.envs.tasks.TrackingTask):
hand-built feet (one that never lands, one that never lifts, one that bounces N times, one that
carries exactly its load) against the formula, then the ranking it must give on test seeds: the
stiff dynamic file that chatters at contact (today's ``dynamic-readme.yaml``, kept in
tests/data) scores below the smooth tuned kinematic file, although it tracks better."""

from __future__ import annotations

import types
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import layout
from hexapod_env.baselines.tuned import load_tuned
from hexapod_env.envs.tasks import (
    CONTACT_BREAK_COST,
    CONTACT_LOAD_SCALE,
    MAX_CONTACT_DEVIATION,
    TrackingTask,
)
from hexapod_env.eval.contact_metrics import contact_metrics
from hexapod_env.eval.protocol import TEST_SEED
from hexapod_env.reference import Phase

DATA = Path(__file__).parent / "data"
CHATTERING = DATA / "dynamic-readme-chattering.yaml"  # baselines/tuned/dynamic-readme.yaml, kept
SMOOTH = "kinematic-readme"  # the shipped tuned kinematic law
WEIGHT = 0.25
TICKS = 20  # per step


class _Stub:
    """What the contact term reads from an env: the reference table (phase, planned load), the
    step's per-tick log (the true contact force) and the simulation's tick."""

    def __init__(self, phase: np.ndarray, load: np.ndarray):
        n = len(phase)
        table = np.zeros((n, 1, layout.REF_SIZE))
        table[:, 0, layout.R_PHASE] = phase
        table[:, 0, layout.R_LOAD] = load
        self.sim = types.SimpleNamespace(table=table, tick=0, n_ticks=n)
        self.n_legs = 1
        self._diverged = False
        self._last_log = np.zeros((0, 1, layout.LOG_SIZE))


def _task(stub: _Stub, weight: float = WEIGHT) -> TrackingTask:
    arguments = types.SimpleNamespace(
        tracking_weight=1.0,
        contact_weight=weight,
        energy_weight=0.01,
        switch_weight=0.1,
        max_tracking_error=0.5,
    )
    task = TrackingTask(stub, arguments)
    task.reset()
    return task


def _episode(phase, load, force, ticks: int = TICKS) -> list[float]:
    """The contact term of every step of a hand-built run."""
    stub = _Stub(phase, load)
    task = _task(stub)
    terms = []
    for start in range(0, len(force), ticks):
        n = min(ticks, len(force) - start)
        log = np.zeros((n, 1, layout.LOG_SIZE))
        log[:, 0, layout.L_CONTACT] = force[start : start + n]
        stub._last_log, stub.sim.tick = log, start + n
        terms.append(task.contact_term(n))
    return terms


def _run(support: int = 400, swing: int = 200, weight_n: float = 130.0):
    """A planned stride: homing, support carrying ``weight_n``, swing, support again."""
    phase = np.r_[
        np.full(100, Phase.HOMING),
        np.full(support, Phase.SUPPORT),
        np.full(swing, Phase.SWING),
        np.full(support, Phase.SUPPORT),
    ]
    load = np.where(phase == Phase.SUPPORT, weight_n, 0.0)
    return phase, load


def test_a_foot_carrying_exactly_its_load_costs_nothing():
    phase, load = _run()
    force = np.where(phase == Phase.HOMING, 80.0, load)  # homing counts for nothing
    assert _episode(phase, load, force) == [-0.0] * 55
    assert all(np.signbit(_episode(phase, load, force)))  # -0.0: adds nothing to a sum


def test_a_foot_that_never_lands_pays_its_load_at_every_support_tick():
    phase, load = _run()
    terms = _episode(phase, load, np.zeros(len(phase)))
    support_steps = 2 * 400 // TICKS
    expected = -WEIGHT * 130.0 / CONTACT_LOAD_SCALE
    assert sum(t == pytest.approx(expected, rel=1e-12) for t in terms) == support_steps
    assert sum(t == 0.0 for t in terms) == len(terms) - support_steps
    # no landing, so no break
    assert sum(terms) == pytest.approx(support_steps * expected, rel=1e-12)


def test_a_foot_that_never_lifts_pays_its_force_in_swing():
    phase, load = _run()
    force = np.where(phase == Phase.HOMING, 0.0, 130.0)  # carries through swing too
    terms = np.array(_episode(phase, load, force))
    swing = slice((100 + 400) // TICKS, (100 + 400 + 200) // TICKS)
    np.testing.assert_allclose(terms[swing], -WEIGHT * 130.0 / CONTACT_LOAD_SCALE, rtol=1e-12)
    assert np.all(terms[: swing.start] == 0.0) and np.all(terms[swing.stop :] == 0.0)


@pytest.mark.parametrize("bounces", [1, 3, 7])
def test_a_foot_that_bounces_n_times_pays_n_breaks(bounces):
    """Landed at the support's start; then ``bounces`` times off the ground for 3 ticks, one
    bounce across a step boundary; a hover between 0 and 1 N is no break (hysteresis)."""
    phase, load = _run()
    force = load.copy()
    starts = 130 + 30 * np.arange(bounces)
    starts[0] = 138  # ticks 138-140: across the boundary of steps 6 and 7
    for k in starts:
        force[k : k + 3] = 0.0
    force[460:470] = 0.5  # hovering above the release force: still on the ground
    terms = _episode(phase, load, force)
    deviation = np.abs(force - load)[phase != Phase.HOMING].sum() / len(force)
    total = -WEIGHT * (
        deviation * len(force) / TICKS / CONTACT_LOAD_SCALE + CONTACT_BREAK_COST * bounces
    )
    assert sum(terms) == pytest.approx(total, rel=1e-12)
    ground = np.zeros((len(force), 2))  # the metric counts the same breaks
    assert contact_metrics(phase, force, ground, 0.001, load)["contact_breaks"] == bounces


def test_an_impact_peak_costs_its_force_above_the_load_and_a_spike_is_clipped():
    phase, load = _run()
    force = load.copy()
    force[200:205] = 500.0  # a 5 ms peak of 500 N in support
    force[300] = 1e5  # a penetrating foot's one-tick spike
    terms = np.array(_episode(phase, load, force))
    assert terms[10] == pytest.approx(-WEIGHT * 5 * 370.0 / TICKS / CONTACT_LOAD_SCALE)
    assert terms[15] == pytest.approx(-WEIGHT * MAX_CONTACT_DEVIATION / TICKS / 100.0)


def test_a_step_recomputed_gives_the_same_term():
    phase, load = _run()
    stub = _Stub(phase, load)
    task = _task(stub)
    force = load.copy()
    force[139:141] = 0.0  # a break at the end of step 6
    for start in range(100, 160, TICKS):
        log = np.zeros((TICKS, 1, layout.LOG_SIZE))
        log[:, 0, layout.L_CONTACT] = force[start : start + TICKS]
        stub._last_log, stub.sim.tick = log, start + TICKS
        assert task.contact_term(TICKS) == task.contact_term(TICKS)


def test_weight_zero_leaves_the_term_out_of_the_reward_and_info():
    old = gym.make("HexapodLeg-v1").unwrapped
    new = gym.make("HexapodLeg-v2").unwrapped
    assert "reward_contact" not in old.REWARD_TERMS and "reward_contact" in new.REWARD_TERMS
    for env in (old, new):
        _, info = env.reset(seed=TEST_SEED)
        assert ("reward_contact" in info) == (env is new)
        _, reward, *_, info = env.step(np.zeros(env.action_space.shape))
        assert ("reward_contact" in info) == (env is new)
        assert reward == sum(info[k] for k in env.REWARD_TERMS)


def _returns(baseline, seeds) -> dict[str, float]:
    """Mean return, mean per term and mean 3-D foot error (mm) on HexapodLeg-v2, the current
    reward, with the file's own env kwargs."""
    env = gym.make("HexapodLeg-v2", **baseline.make_env_kwargs())
    action = baseline.action()
    sums: dict[str, float] = {}
    errors = []
    for seed in seeds:
        env.reset(seed=seed)
        while True:
            _, reward, terminated, truncated, info = env.step(action)
            sums["return"] = sums.get("return", 0.0) + reward
            for key in env.unwrapped.REWARD_TERMS:
                sums[key] = sums.get(key, 0.0) + info[key]
            ticks = env.unwrapped.last_step_ticks()
            errors.append(np.linalg.norm(ticks["reference"] - ticks["foot"], axis=-1).ravel())
            if terminated or truncated:
                break
    env.close()
    out = {k: v / len(seeds) for k, v in sums.items()}
    out["error_mm"] = float(np.concatenate(errors).mean() * 1e3)
    return out


def test_the_chattering_file_scores_below_the_smooth_kinematic_law_on_test_seeds():
    chattering = load_tuned(CHATTERING)
    assert chattering.env_kwargs["law"] == "dynamic"  # the stiff dynamic law, as shipped
    seeds = [TEST_SEED + k for k in range(3)]
    stiff = _returns(chattering, seeds)
    smooth = _returns(load_tuned(SMOOTH), seeds)
    # it tracks better (what the previous reward ranked it first for) ...
    assert stiff["error_mm"] < smooth["error_mm"]
    assert stiff["reward_tracking"] > smooth["reward_tracking"]
    # ... and the contact term sees its chatter: below the smooth law in the return
    assert stiff["return"] < smooth["return"]
    assert stiff["reward_contact"] < 3 * smooth["reward_contact"]
    # without swamping the smooth law's return: tracking stays its largest term
    assert smooth["reward_tracking"] < smooth["reward_contact"] < 0


def test_the_compiled_term_is_the_numpy_one():
    """The numba backend's twin (hexapod_env.compiled.contact_term) against the numpy oracle,
    step by step with the hysteresis carried over: chatter, hovering, NaN, spikes, homing."""
    rng = np.random.default_rng(0)
    phase, load = _run()
    force = np.where(rng.random(len(phase)) < 0.2, 0.0, load + rng.normal(0, 40, len(phase)))
    force[rng.random(len(phase)) < 0.1] = 0.5  # between release and landing
    force[333] = np.nan
    force[444] = 5e4
    results = []
    for backend in ("python", "numba"):
        stub = _Stub(phase, load)
        stub.backend = backend
        task = _task(stub)
        terms = []
        for start in range(0, len(force), 7):  # steps of 7 ticks, the last one shorter
            n = min(7, len(force) - start)
            log = np.zeros((n, 1, layout.LOG_SIZE))
            log[:, 0, layout.L_CONTACT] = force[start : start + n]
            stub._last_log, stub.sim.tick = log, start + n
            terms.append(task.contact_term(n))
        results.append(np.array(terms))
    np.testing.assert_allclose(results[1], results[0], rtol=1e-12, atol=1e-15)
    assert np.isnan(force).any() and np.all(np.isfinite(results[0]))  # NaN: the worst case
    assert results[0][333 // 7] <= -WEIGHT * MAX_CONTACT_DEVIATION / CONTACT_LOAD_SCALE


def test_evaluate_runs_a_tuned_file_on_another_version_of_its_env_only():
    from hexapod_env.eval.policy_specs import policy_env_kwargs

    spec = f"tuned:{CHATTERING}"
    kwargs = policy_env_kwargs(spec, "HexapodLeg-v2", {}, "gains")
    assert kwargs["law"] == "dynamic" and kwargs["control_mode"] == "gains"
    with pytest.raises(ValueError, match="tuned on HexapodLeg-v1"):
        policy_env_kwargs(spec, "Hexapod-v1", {}, "gains")
