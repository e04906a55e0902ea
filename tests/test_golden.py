"""Golden hashes of seeded trajectories: proof that a refactor left the behaviour bit for bit.

Each case of :data:`CASES` builds an env (``HexapodLeg-v1`` or ``Hexapod-v0``, through
``gymnasium.make``) with its kwargs, resets it with fixed seeds, steps it with a deterministic
action sequence and hashes (sha256) what came out, one hash per stream: the spaces, the reset
observations and infos, the step observations, the actions fed, the rewards, the
terminated/truncated flags, every ``info`` entry (also one hash per key) and the 1 kHz record
``env.unwrapped.last_step_ticks()``; plus a few readable sanity values (steps, reward sum as a
float repr, ...). :data:`PAPER_CASES` do the same for the paper's experiment
(``hexapod_env.eval.studies.reproduce_paper``: its ``main`` as ``python -m
hexapod_env.eval.studies.reproduce_paper`` runs it, whose metrics are stored in full, and
``run_paper_experiment``'s per-tick arrays). The stored values are
``tests/golden/trajectories.json`` and ``tests/golden/reproduce_paper.json``; the same function,
:func:`trajectory_digest`, writes them and checks them, so the test only compares.

A behaviour-neutral change (a refactor, a code move) must leave every hash as it is; a failure
names the case and the streams that changed. Regenerate only when a behaviour change is
intended, and say so (and why) in the commit that changes the goldens:

    python tests/test_golden.py --update            # every case
    python tests/test_golden.py --update CASE_ID    # only these cases (ids as in pytest)

The hashes are exact floating-point bytes: they hold for one machine and one set of library
versions (numpy, MuJoCo, numba: their SIMD code paths depend on the CPU). The JSON records the
versions it was made with and a failure prints them; on another machine or after an upgrade,
regenerate at the commit before the refactor, then refactor. Under versions other than the
goldens' the test holds only the readable values (to 1e-6) and says so in a failure.

The file runs in about 20 s on 2 cores with numba's cache warm (40 s with a cold cache, the
kernels compiled); ``-m "not slow"`` leaves out the one case over 2 s.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import platform
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
TRAJECTORIES_JSON = GOLDEN_DIR / "trajectories.json"
PAPER_JSON = GOLDEN_DIR / "reproduce_paper.json"
LEG = "hexapod_env:HexapodLeg-v1"
HEXAPOD = "hexapod_env:Hexapod-v0"
# safety cap of a case that runs to the episode's end ("steps": None)
MAX_STEPS = 5_000
# short hexapod episodes: 0.2 s standing, then walking (100 agent steps to truncation)
SHORT_WALK = {"stand_time": 0.2, "walk_time": 1.8}


def _case(env, steps, actions=("zero",), seeds=(0,), **kwargs):
    """One env case: env id, its kwargs, the reset seeds (one episode each; None continues the
    env's generator), agent steps per episode (None: to the episode's end) and the actions:
    ``("zero",)`` or ``("uniform", seed, low, high)`` (float32, drawn per step from
    ``np.random.default_rng(seed)``; beyond [-1, 1] the env clips)."""
    return {
        "env": env,
        "kwargs": kwargs,
        "seeds": list(seeds),
        "steps": steps,
        "actions": list(actions),
    }


def _uniform(seed, scale=1.0):
    return ("uniform", seed, -scale, scale)


REALISM = {
    "mass_error": 0.2,
    "inertia_error": 0.2,
    "length_error": 0.05,
    "payload_range": (0.0, 2.0),
    "joint_friction": (0.0, 0.5),
    "joint_damping": (0.0, 0.5),
}
SIGNAL_CHAIN = {
    "actuator_lag": 0.01,
    "actuator_delay_ticks": 2,
    "sensor_latency_ticks": 1,
    "encoder_resolution": 0.001,
    "ground_stiffness_range": (3000.0, 8000.0),
    "ground_damping_range": (100.0, 200.0),
}

CASES = {
    # --- HexapodLeg-v1, compiled backend ---------------------------------------------------------
    # the paper's controller through the env, a whole episode (1150 steps, to truncation)
    "leg-gains-zero-full": _case(LEG, None),
    "leg-gains-uniform": _case(LEG, 200, _uniform(1), seeds=(1,)),
    "leg-gains-clipped": _case(LEG, 150, _uniform(2, 2.0), seeds=(2,), gain_range=2.0),
    "leg-residual-uniform": _case(LEG, 200, _uniform(3), seeds=(3,), control_mode="residual"),
    "leg-switch-uniform": _case(LEG, 200, _uniform(4), seeds=(4,), control_mode="switch"),
    "leg-torque-uniform": _case(LEG, 200, _uniform(5, 0.3), seeds=(5,), control_mode="torque"),
    # no torque: the leg drops, the episode terminates with its penalty
    "leg-torque-zero": _case(LEG, 200, seeds=(6,), control_mode="torque"),
    "leg-improved-gains-uniform": _case(LEG, 200, _uniform(7, 0.5), seeds=(7,), variant="improved"),
    "leg-improved-switch-uniform": _case(
        LEG, 200, _uniform(8), seeds=(8,), variant="improved", control_mode="switch"
    ),
    "leg-improved-paper-shape": _case(
        LEG, 150, seeds=(9,), variant="improved", reference_shape="paper", control_mode="residual"
    ),
    "leg-paper-smooth-shape-gait": _case(
        LEG,
        150,
        _uniform(10, 0.3),
        seeds=(10,),
        reference_shape="smooth",
        step_length=0.2,
        lift_height=0.15,
        reset_noise_scale=0.05,
    ),
    "leg-rail-payload-push": _case(
        LEG,
        200,
        _uniform(11, 0.5),
        seeds=(11,),
        mount="rail",
        payload_kg=10.0,
        push_force=50.0,
        push_probability=2.0,
        push_target="platform",
    ),
    "leg-rail-default-payload-residual": _case(
        LEG, 150, _uniform(12), seeds=(12,), mount="rail", control_mode="residual"
    ),
    "leg-rough-noise": _case(
        LEG,
        200,
        _uniform(13),
        seeds=(13,),
        control_mode="residual",
        terrain="rough",
        roughness=0.02,
        force_noise_std=2.0,
        proximity_noise_std=0.002,
        proximity_error_amplitude=0.003,
    ),
    "leg-step-terrain-contact": _case(
        LEG,
        200,
        seeds=(14,),
        terrain="step",
        step_height=0.04,
        ground_stiffness=8000.0,
        ground_damping=200.0,
        ground_friction=0.7,
    ),
    "leg-randomization-pushes": _case(
        LEG,
        200,
        _uniform(15, 0.5),
        seeds=(15,),
        mass_randomization=0.2,
        friction_randomization=0.3,
        push_force=30.0,
        push_probability=2.0,
        push_duration=0.05,
    ),
    "leg-model-error": _case(LEG, 200, _uniform(16, 0.5), seeds=(16,), **REALISM),
    "leg-signal-chain": _case(
        LEG, 200, _uniform(17), seeds=(17,), control_mode="residual", **SIGNAL_CHAIN
    ),
    "leg-law-kinematic": _case(LEG, 150, _uniform(18), seeds=(18,), law="kinematic"),
    "leg-law-dynamic": _case(
        LEG, 150, _uniform(19), seeds=(19,), law="dynamic", control_mode="residual"
    ),
    "leg-law-threshold-rail": _case(
        LEG, 150, seeds=(20,), law="threshold", mount="rail", payload_kg=5.0
    ),
    "leg-rule-pcr5": _case(
        LEG, 150, _uniform(0, 0.5), switching_rule="pcr5", contradiction_delay=0.05
    ),
    "leg-rule-dempster-switch": _case(
        LEG, 150, _uniform(1), seeds=(1,), switching_rule="dempster", control_mode="switch"
    ),
    # frame_skip 7, one step after homing, to truncation (1286 steps); other reward weights
    "leg-frame-skip-one-step-full": _case(
        LEG,
        None,
        _uniform(2, 0.2),
        seeds=(2,),
        frame_skip=7,
        n_steps=1,
        tracking_weight=2.0,
        energy_weight=0.05,
        switch_weight=0.5,
        residual_fraction=0.1,
        control_mode="residual",
    ),
    # a tight max_tracking_error: random gains terminate early
    "leg-early-termination": _case(
        LEG, 200, _uniform(3), seeds=(3,), max_tracking_error=0.02, gain_range=8.0
    ),
    # three episodes in one env: seeded, continued (seed None), seeded again
    "leg-three-episodes": _case(LEG, 60, _uniform(4, 0.5), seeds=(5, None, 6)),
    # --- HexapodLeg-v1, Python backend (the numpy reference controller, ~100x slower) ----------
    "leg-python-gains-uniform": _case(LEG, 100, _uniform(1), seeds=(1,), backend="python"),
    "leg-python-residual-uniform": _case(
        LEG, 100, _uniform(3), seeds=(3,), backend="python", control_mode="residual"
    ),
    "leg-python-switch-uniform": _case(
        LEG, 100, _uniform(4), seeds=(4,), backend="python", control_mode="switch"
    ),
    "leg-python-torque-uniform": _case(
        LEG, 100, _uniform(5, 0.3), seeds=(5,), backend="python", control_mode="torque"
    ),
    "leg-python-improved-rail-realism": _case(
        LEG,
        100,
        _uniform(6, 0.5),
        seeds=(6,),
        backend="python",
        variant="improved",
        mount="rail",
        payload_kg=10.0,
        terrain="rough",
        force_noise_std=1.0,
        **REALISM,
        **SIGNAL_CHAIN,
    ),
    "leg-numpy-synonym-law-dynamic": _case(
        LEG, 40, _uniform(7), seeds=(7,), backend="numpy", law="dynamic"
    ),
    # --- Hexapod-v0, compiled backend -------------------------------------------------------------
    # the built-in walk, to truncation (100 steps)
    "hex-gains-zero-full": _case(HEXAPOD, None, **SHORT_WALK),
    "hex-gains-uniform": _case(HEXAPOD, 100, _uniform(1, 0.3), seeds=(1,), **SHORT_WALK),
    "hex-per-leg-gains-uniform": _case(
        HEXAPOD, 100, _uniform(2, 0.3), seeds=(2,), per_leg_gains=True, **SHORT_WALK
    ),
    "hex-residual-uniform": _case(
        HEXAPOD, 100, _uniform(3, 0.5), seeds=(3,), control_mode="residual", **SHORT_WALK
    ),
    "hex-switch-uniform": _case(
        HEXAPOD, 100, _uniform(4), seeds=(4,), control_mode="switch", **SHORT_WALK
    ),
    "hex-torque-uniform": _case(
        HEXAPOD, 100, _uniform(5, 0.3), seeds=(5,), control_mode="torque", **SHORT_WALK
    ),
    # no torque: the body falls, the episode terminates with its penalty
    "hex-torque-zero": _case(HEXAPOD, 100, seeds=(6,), control_mode="torque", **SHORT_WALK),
    "hex-improved-gains-zero": _case(HEXAPOD, 150, seeds=(7,), variant="improved", walk_time=3.0),
    "hex-improved-rough-residual": _case(
        HEXAPOD,
        100,
        _uniform(8, 0.3),
        seeds=(8,),
        variant="improved",
        terrain="rough",
        roughness=0.02,
        control_mode="residual",
        **SHORT_WALK,
    ),
    "hex-paper-rough-switch": _case(
        HEXAPOD, 100, _uniform(9), seeds=(9,), terrain="rough", control_mode="switch", **SHORT_WALK
    ),
    "hex-wave-command-ranges": _case(
        HEXAPOD,
        100,
        seeds=(10,),
        gait="wave",
        forward_speed_range=(0.0, 0.06),
        lateral_speed_range=(-0.02, 0.02),
        yaw_rate_range=(-0.02, 0.02),
        **SHORT_WALK,
    ),
    "hex-ripple-yaw-lateral": _case(
        HEXAPOD,
        100,
        _uniform(11, 0.2),
        seeds=(11,),
        gait="ripple",
        forward_speed=0.05,
        lateral_speed=0.02,
        yaw_rate=0.05,
        period=2.5,
        duty_factor=0.8,
        lift_height=0.06,
        reference_shape="smooth",
        **SHORT_WALK,
    ),
    "hex-step-payload-push-noise": _case(
        HEXAPOD,
        100,
        _uniform(12, 0.2),
        seeds=(12,),
        terrain="step",
        step_height=0.04,
        payload_kg=10.0,
        push_force=40.0,
        push_probability=2.0,
        force_noise_std=2.0,
        proximity_noise_std=0.002,
        mass_randomization=0.1,
        friction_randomization=0.2,
        **SHORT_WALK,
    ),
    "hex-realism": _case(
        HEXAPOD,
        100,
        _uniform(13, 0.3),
        seeds=(13,),
        control_mode="residual",
        **REALISM,
        **SIGNAL_CHAIN,
        **SHORT_WALK,
    ),
    "hex-law-dynamic-options": _case(
        HEXAPOD,
        100,
        _uniform(14, 0.3),
        seeds=(14,),
        law="dynamic",
        gain_scale=1.5,
        load_feed_forward="none",
        switching_rule="pcr5",
        contradiction_delay=0.05,
        terminate_on_foot_error=True,
        max_tracking_error=0.05,
        velocity_weight=0.2,
        height_weight=0.3,
        attitude_weight=0.05,
        tracking_weight=0.5,
        **SHORT_WALK,
    ),
    "hex-law-kinematic-improved-plan-feed-forward": _case(
        HEXAPOD,
        100,
        seeds=(15,),
        law="kinematic",
        variant="improved",
        load_feed_forward="plan",
        frame_skip=13,
        **SHORT_WALK,
    ),
    "hex-two-episodes": _case(HEXAPOD, 40, _uniform(16, 0.3), seeds=(16, None), **SHORT_WALK),
    # --- Hexapod-v0, Python backend -------------------------------------------------------------
    "hex-python-torque-uniform": _case(
        HEXAPOD,
        30,
        _uniform(5, 0.3),
        seeds=(5,),
        backend="python",
        control_mode="torque",
        **SHORT_WALK,
    ),
    "hex-python-gains-zero": _case(HEXAPOD, 50, backend="python", **SHORT_WALK),
    "hex-python-residual-uniform": _case(
        HEXAPOD,
        50,
        _uniform(3, 0.5),
        seeds=(3,),
        backend="python",
        control_mode="residual",
        **SHORT_WALK,
    ),
    "hex-python-improved-rough-switch": _case(
        HEXAPOD,
        50,
        _uniform(4),
        seeds=(4,),
        backend="python",
        variant="improved",
        terrain="rough",
        control_mode="switch",
        **SHORT_WALK,
    ),
}

PAPER_CASES = {
    # python -m hexapod_env.eval.studies.reproduce_paper --ablation: both variants and the two mixed
    # runs
    "paper-main-ablation": {"reproduce_paper_main": ["--ablation"]},
    "paper-main-rail": {"reproduce_paper_main": ["--mount", "rail", "--payload-kg", "10"]},
    "paper-main-noise-pcr5-loaded": {
        "reproduce_paper_main": [
            "--rule",
            "pcr5",
            "--seed",
            "3",
            "--force-noise",
            "0.5",
            "--proximity-noise",
            "0.001",
            "--force-profile",
            "loaded",
        ]
    },
    # the per-tick arrays behind the metrics
    "paper-run-paper": {"run_paper_experiment": {"variant": "paper"}},
    "paper-run-improved": {"run_paper_experiment": {"variant": "improved"}},
    "paper-run-paper-python": {"run_paper_experiment": {"variant": "paper", "backend": "python"}},
}

# cases over 2 s with numba's cache warm, on 2 cores (the others take 0.02-1.4 s; the first
# compiled case of each env also compiles the kernels when the cache is cold: 4-9 s)
SLOW = {"paper-run-paper-python"}


# --- hashing -------------------------------------------------------------------------------------
def _feed(h, value) -> None:
    """Add ``value`` to the hash ``h``: numbers and arrays by their dtype, shape and exact bytes,
    dicts by their sorted keys, lists and tuples item by item, anything else (None, strings) by
    its repr."""
    if isinstance(value, dict):
        h.update(b"{")
        for key in sorted(value):
            h.update(repr(key).encode() + b":")
            _feed(h, value[key])
        h.update(b"}")
        return
    if isinstance(value, (list, tuple)):  # element by element (ragged and mixed ones too)
        h.update(b"[")
        for v in value:
            _feed(h, v)
        h.update(b"]")
        return
    array = np.asarray(value) if value is not None else None
    if array is not None and array.dtype.kind in "biufc":
        h.update(f"{array.dtype.str}{array.shape}".encode())
        h.update(np.ascontiguousarray(array).tobytes())
    else:
        h.update(b"repr:" + repr(value).encode())


def _sha(*values) -> str:
    h = hashlib.sha256()
    for value in values:
        _feed(h, value)
    return h.hexdigest()


def _jsonable(case: dict) -> dict:
    """The case as JSON stores it (tuples as lists)."""
    return json.loads(json.dumps(case))


def _action_source(spec, space):
    kind = spec[0]
    if kind == "zero":
        return lambda: np.zeros(space.shape, dtype=np.float32)
    if kind == "uniform":
        _, seed, low, high = spec
        rng = np.random.default_rng(seed)
        return lambda: rng.uniform(low, high, space.shape).astype(np.float32)
    raise ValueError(f"unknown action pattern {spec!r}")


def _env_digest(case: dict) -> dict:
    env = gym.make(case["env"], **case["kwargs"])
    try:
        unwrapped = env.unwrapped
        next_action = _action_source(case["actions"], env.action_space)
        spaces = [
            (s.dtype.str, s.shape, s.low, s.high) for s in (env.action_space, env.observation_space)
        ]
        reset_obs, reset_info = [], []
        obs, actions, rewards, flags, infos, ticks, lengths = [], [], [], [], [], [], []
        for seed in case["seeds"]:
            o, info = env.reset(seed=seed)
            reset_obs.append(o)
            reset_info.append(info)
            limit = MAX_STEPS if case["steps"] is None else case["steps"]
            n = 0
            terminated = truncated = False
            while n < limit and not (terminated or truncated):
                action = next_action()
                o, reward, terminated, truncated, info = env.step(action)
                actions.append(action)
                obs.append(o)
                rewards.append(reward)
                flags.append((terminated, truncated))
                infos.append(info)
                ticks.append(unwrapped.last_step_ticks())
                n += 1
            if case["steps"] is None:
                assert terminated or truncated, f"no episode end within {MAX_STEPS} steps"
            lengths.append(n)
        obs_array = np.stack(obs)
        reward_array = np.asarray(rewards, dtype=np.float64)
        info_keys = sorted({key for info in infos for key in info})
        return {
            "hashes": {
                "spaces": _sha(spaces, unwrapped.episode_steps),
                "reset_obs": _sha(np.stack(reset_obs)),
                "reset_info": _sha(reset_info),
                "actions": _sha(np.stack(actions)),
                "obs": _sha(obs_array),
                "reward": _sha(reward_array),
                "flags": _sha(np.asarray(flags, dtype=bool)),
                "info": _sha(infos),
                "ticks": _sha(ticks),
            },
            "info_by_key": {
                key: _sha([info.get(key, "<missing>") for info in infos]) for key in info_keys
            },
            "sanity": {
                "episode_lengths": lengths,
                "last_terminated": bool(flags[-1][0]),
                "last_truncated": bool(flags[-1][1]),
                "reward_sum": repr(float(reward_array.sum())),
                "obs_sum": repr(float(obs_array.astype(np.float64).sum())),
                "final_time": repr(float(infos[-1]["time"])),
            },
        }
    finally:
        env.close()


def _paper_digest(case: dict) -> dict:
    from hexapod_env.eval.studies import reproduce_paper

    if "reproduce_paper_main" in case:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            metrics = reproduce_paper.main(list(case["reproduce_paper_main"]))
        metrics = json.loads(json.dumps(metrics))  # as the --json file holds them
        return {
            "hashes": {"metrics": _sha(metrics), "stdout": _sha(out.getvalue())},
            "metrics": metrics,
        }
    run = reproduce_paper.run_paper_experiment(**case["run_paper_experiment"])
    arrays = ("t", "reference", "foot", "phase", "dynamic", "masses", "torque")
    return {
        "hashes": {
            **{name: _sha(getattr(run, name)) for name in arrays},
            "metrics": _sha(run.metrics),
        },
        "sanity": {
            "label": run.label,
            "status": run.status,
            "ticks": len(run.t),
            "error_3d_mean_mm": repr(run.metrics["error_3d_mean_mm"]),
            "switches": run.metrics["switches"],
        },
    }


def trajectory_digest(case: dict) -> dict:
    """Run ``case`` (one of :data:`CASES` or :data:`PAPER_CASES`) and return its hashes, and
    the readable values stored beside them; the goldens are this function's output."""
    digest = _paper_digest(case) if _is_paper(case) else _env_digest(case)
    return {"case": _jsonable(case), **digest}


def _is_paper(case: dict) -> bool:
    return "reproduce_paper_main" in case or "run_paper_experiment" in case


# --- the stored goldens ---------------------------------------------------------------------
def _versions() -> dict:
    import mujoco
    import numba

    return {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "numpy": np.__version__,
        "mujoco": mujoco.__version__,
        "numba": numba.__version__,
        "gymnasium": gym.__version__,
    }


def _load(path: Path) -> dict:
    if not path.exists():
        return {"versions": {}, "cases": {}}
    return json.loads(path.read_text())


def _flatten(value, prefix: str = "") -> dict:
    if isinstance(value, dict):
        out = {}
        for key, v in value.items():
            out.update(_flatten(v, f"{prefix}{key}."))
        return out
    return {prefix[:-1]: json.dumps(value)}


def _numbers(text: str | None):
    """The numbers in a flattened golden value (a JSON text), or None if it holds other data."""
    try:
        value = json.loads(text)
        return np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return None


def _same(want: str | None, have: str | None, relaxed: bool) -> bool:
    """Equal, or (``relaxed``: other library versions than the goldens') equal to 1e-6."""
    if want == have:
        return True
    if not relaxed:
        return False
    a, b = _numbers(want), _numbers(have)
    return a is not None and b is not None and a.shape == b.shape and np.allclose(a, b, 1e-6, 0)


def _compare(case_id: str, path: Path) -> None:
    golden = _load(path)
    stored = golden["cases"].get(case_id)
    assert stored is not None, (
        f"no golden for {case_id} in {path.name}: python tests/test_golden.py --update {case_id}"
    )
    cases = {**CASES, **PAPER_CASES}
    got = json.loads(json.dumps(trajectory_digest(cases[case_id])))
    if got == stored:
        return
    want, have = _flatten(stored), _flatten(got)
    versions = _versions()
    relaxed = golden["versions"] != versions
    if relaxed:
        # other library versions or another CPU: floating-point bytes may differ, so only the
        # readable values are held, to 1e-6 (the hashes prove refactors where they were made)
        want = {k: v for k, v in want.items() if not k.startswith(("hashes.", "info_by_key."))}
        have = {k: v for k, v in have.items() if not k.startswith(("hashes.", "info_by_key."))}
    changed = sorted(
        k for k in want.keys() | have.keys() if not _same(want.get(k), have.get(k), relaxed)
    )
    if not changed:
        return
    lines = [f"  {k}: stored {want.get(k, '<none>')}, now {have.get(k, '<none>')}" for k in changed]
    note = (
        ""
        if golden["versions"] == versions
        else f"\n(goldens made with {golden['versions']}, running {versions}: readable values "
        "compared to 1e-6, hashes not compared)"
    )
    pytest.fail(
        f"{case_id}: {len(changed)} golden value(s) changed ("
        + ", ".join(k for k in changed if k.startswith("hashes."))
        + "):\n"
        + "\n".join(lines)
        + note,
        pytrace=False,
    )


def _params(cases: dict) -> list:
    return [
        pytest.param(case_id, id=case_id, marks=[pytest.mark.slow] if case_id in SLOW else [])
        for case_id in cases
    ]


@pytest.mark.parametrize("case_id", _params(CASES))
def test_trajectory_matches_golden(case_id):
    _compare(case_id, TRAJECTORIES_JSON)


@pytest.mark.parametrize("case_id", _params(PAPER_CASES))
def test_reproduce_paper_matches_golden(case_id):
    _compare(case_id, PAPER_JSON)


def test_goldens_cover_exactly_the_cases():
    """No case without its golden and no golden left over from a removed case."""
    assert sorted(_load(TRAJECTORIES_JSON)["cases"]) == sorted(CASES)
    assert sorted(_load(PAPER_JSON)["cases"]) == sorted(PAPER_CASES)


def test_cases_cover_every_control_mode_backend_and_variant():
    from hexapod_env.controllers.hybrid import VARIANTS, canonical_backend
    from hexapod_env.envs import CONTROL_MODES
    from hexapod_env.simulation import SIM_BACKENDS

    for env_id in (LEG, HEXAPOD):
        kwargs = [c["kwargs"] for c in CASES.values() if c["env"] == env_id]
        covered = {
            (canonical_backend(k.get("backend", "numba")), k.get("control_mode", "gains"))
            for k in kwargs
        }
        backends = {canonical_backend(b) for b in SIM_BACKENDS}
        assert covered == {(b, m) for b in backends for m in CONTROL_MODES}, env_id
        assert {k.get("variant", "paper") for k in kwargs} == set(VARIANTS), env_id
    assert {c["kwargs"].get("backend", "numba") for c in CASES.values()} == set(SIM_BACKENDS)


# --- regeneration ---------------------------------------------------------------------------
def _update(case_ids: list[str]) -> None:
    # the warnings pytest turns into errors (pyproject.toml) fail the regeneration too
    warnings.filterwarnings("error", category=RuntimeWarning, module=r"hexapod_env\..*")
    unknown = set(case_ids) - set(CASES) - set(PAPER_CASES)
    if unknown:
        raise SystemExit(f"unknown case ids: {sorted(unknown)}")
    GOLDEN_DIR.mkdir(exist_ok=True)
    for path, cases in ((TRAJECTORIES_JSON, CASES), (PAPER_JSON, PAPER_CASES)):
        golden = _load(path)
        todo = [c for c in cases if not case_ids or c in case_ids]
        if not todo:
            continue
        for case_id in todo:
            golden["cases"][case_id] = digest = trajectory_digest(cases[case_id])
            print(case_id, digest.get("sanity", {}))
        # drop removed cases, keep the file in the cases' order
        golden["cases"] = {c: golden["cases"][c] for c in cases if c in golden["cases"]}
        golden["versions"] = _versions()
        path.write_text(json.dumps(golden, indent=1) + "\n")
        print(f"wrote {path.relative_to(GOLDEN_DIR.parent.parent)}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--update", action="store_true", help="rewrite the goldens")
    parser.add_argument("case_ids", nargs="*", help="only these cases (default: all)")
    args = parser.parse_args()
    if not args.update:
        sys.exit(pytest.main([__file__, "-q"]))
    _update(args.case_ids)
