"""The evaluation protocol, declared once: seed ranges, the built-in controller's name, the
scenario grid and the fixed controllers that are tuned and tested on it.

Everything that trains, tunes, selects or tests reads its seeds from here, so no two of them can
drift onto the same episodes:

| seeds | used for | by |
|---|---|---|
| below ``HELD_OUT_SEED`` (0, 1, 2 ...) | training | ``train.train`` |
| ``HELD_OUT_SEED`` + k (10000 ...) | a training run's model selection | ``train.train`` |
| ``TEST_SEED`` + k (20000 ...) | the final test of every study and table | evaluation, studies |
| ``TUNING_TRAIN_SEEDS`` (30000 ...) | a gain search's trials | ``train.tune_baselines`` |
| ``TUNING_VALIDATION_SEEDS`` (31000 ...) | its best, re-scored | ``train.tune_baselines`` |
| ``RESERVED_SEED`` and above (80000 ...) | independent checks only: nothing here uses them | -- |

(``train.*``: ``hexapod_env.train.*``.)
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "BASE_SCENARIO",
    "BUILTIN",
    "CONTROLLERS",
    "DYNAMIC_GAINS",
    "HELD_OUT_SEED",
    "KINEMATIC_GAINS",
    "LEG_ENV_ID",
    "NOISE",
    "RESERVED_SEED",
    "SCENARIOS",
    "STUDY_SCENARIOS",
    "TEST_SEED",
    "TUNED_DIR",
    "TUNING_GAIN_RANGE",
    "TUNING_TRAIN_SEEDS",
    "TUNING_VALIDATION_SEEDS",
    "UNRANKED_SCENARIOS",
    "controller_env_kwargs",
    "controller_feed_forward",
    "gains_source",
    "scenario_env_kwargs",
    "tuned_path",
]

# --- seed ranges (see the table above) -----------------------------------------------------------
HELD_OUT_SEED = 10_000
TEST_SEED = 20_000
TUNING_TRAIN_SEEDS = [30_000, 30_001, 30_002]
TUNING_VALIDATION_SEEDS = {"start": 31_000, "count": 10}
RESERVED_SEED = 80_000

# the built-in controller as a policy name: gains mode, zero action
BUILTIN = "builtin"

# --- the scenario grid of the law study and the tuning -------------------------------------------
LEG_ENV_ID = "HexapodLeg-v1"
TUNED_DIR = Path(__file__).resolve().parent.parent / "baselines" / "tuned"

# the leg on the rail carrying 10 kg: support bears load, which is what the paper's dynamic law
# is for (on the fixed mount the foot carries nothing in support)
BASE_SCENARIO = {"mount": "rail", "payload_kg": 10.0}
NOISE = {"force_noise_std": 0.5, "proximity_noise_std": 0.001}
# Model error comes in two kinds. Dynamics error (the paper's case: the model-based law's
# model is wrong, the kinematic law needs none): the controller's link masses and bar moments
# x (1 + U(-e, e)) per link and episode, and an unknown point mass U(lo, hi) kg at the foot (the
# plant only). Calibration error: the controller's link lengths x (1 + U(-e, e)); every law then
# computes its joint reference with wrong lengths, which leaves an error no controller can see
# (the metrics' calibration_floor_mm, 1-14 mm at 2 %), so laws are not ranked on it
# (UNRANKED_SCENARIOS). model_error_small / _large mix both and are dominated by their lengths
# (a 5 / 26 mm floor on average); they stay defined for the tuned files that name them.
SCENARIOS: dict[str, dict] = {
    "nominal": {},
    "dynamics_error_small": {
        "mass_error": 0.1,
        "inertia_error": 0.1,
        "payload_range": [0.0, 0.5],
    },
    "dynamics_error_large": {
        "mass_error": 0.3,
        "inertia_error": 0.3,
        "payload_range": [0.0, 2.0],
    },
    "calibration_error": {"length_error": 0.02},
    "model_error_small": {"mass_error": 0.1, "inertia_error": 0.1, "length_error": 0.01},
    "model_error_large": {
        "mass_error": 0.3,
        "inertia_error": 0.3,
        "length_error": 0.05,
        "payload_range": [0.0, 2.0],
    },
    "friction": {"joint_friction": [1.0, 3.0], "joint_damping": [0.5, 2.0]},
    "actuator_lag": {"actuator_lag": 0.005, "actuator_delay_ticks": 2},
    "payload": {"payload_kg": 20.0},
    "rough": {"terrain": "rough"},
    "sensor_noise": {**NOISE, "sensor_latency_ticks": 2, "encoder_resolution": 0.001},
    # the scenario the agents are trained on (README "Learning on top")
    "readme": {"terrain": "rough", **NOISE},
}
# the law study's default grid (the length-dominated model_error_* left out), and the scenarios
# it reports without ranking the laws on them
STUDY_SCENARIOS = tuple(s for s in SCENARIOS if not s.startswith("model_error_"))
UNRANKED_SCENARIOS = ("calibration_error",)

# the fixed controllers, all acting in ``gains`` mode with constant factors; a forced law runs
# with the improved variant's integrator handling and feed-forwards, and only its own gains are
# searched (the other law's factors stay 1: they have no effect). The load feed-forward (the
# leg's ``load_feed_forward``) is the variant's unless a controller names it in its env kwargs
# (controller_feed_forward): ``dynamic-noff`` is the dynamic law without the measured-force
# feed-forward, run with the dynamic law's tuned factors (``gains_from``) until it has its own
# files, so the law is studied apart from its feed-forward
KINEMATIC_GAINS = ("position_kp", "position_ki", "speed_kp", "speed_ki")
DYNAMIC_GAINS = ("lambda1", "lambda2", "kv", "k_switch", "phi")
CONTROLLERS: dict[str, dict] = {
    "kinematic": {
        "env_kwargs": {"variant": "improved", "law": "kinematic"},
        "gains": KINEMATIC_GAINS,
    },
    "dynamic": {"env_kwargs": {"variant": "improved", "law": "dynamic"}, "gains": DYNAMIC_GAINS},
    "dynamic-noff": {
        "env_kwargs": {"variant": "improved", "law": "dynamic", "load_feed_forward": "none"},
        "gains": DYNAMIC_GAINS,
        "gains_from": "dynamic",
    },
    "paper": {"env_kwargs": {"variant": "paper"}, "gains": KINEMATIC_GAINS + DYNAMIC_GAINS},
    "improved": {"env_kwargs": {"variant": "improved"}, "gains": KINEMATIC_GAINS + DYNAMIC_GAINS},
    "threshold": {
        "env_kwargs": {"variant": "improved", "law": "threshold"},
        "gains": KINEMATIC_GAINS + DYNAMIC_GAINS,
    },
}
TUNING_GAIN_RANGE = 8.0  # factors searched over [1/8, 8], wider than the gains action's x4


def scenario_env_kwargs(scenario: str) -> dict:
    """The env kwargs of a scenario of the grid (the base scenario plus its changes)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {list(SCENARIOS)}")
    return {**BASE_SCENARIO, **SCENARIOS[scenario]}


def controller_env_kwargs(controller: str, scenario: str) -> dict:
    """The env kwargs a fixed controller is tuned and tested with in a scenario."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; choose from {list(CONTROLLERS)}")
    return {
        **scenario_env_kwargs(scenario),
        **CONTROLLERS[controller]["env_kwargs"],
        "control_mode": "gains",
        "gain_range": TUNING_GAIN_RANGE,
    }


def controller_feed_forward(controller: str) -> str:
    """The load feed-forward a fixed controller runs with: its env kwargs' ``load_feed_forward``,
    else its variant's (``"measured"`` for ``improved``, ``"none"`` for ``paper``)."""
    kwargs = CONTROLLERS[controller]["env_kwargs"]
    default = "measured" if kwargs.get("variant", "paper") == "improved" else "none"
    return kwargs.get("load_feed_forward") or default


def gains_source(controller: str) -> str:
    """The controller whose tuned files a controller without its own runs (itself, or its
    ``gains_from``)."""
    return CONTROLLERS[controller].get("gains_from", controller)


def tuned_path(controller: str, scenario: str, folder: Path = TUNED_DIR) -> Path:
    """Where the tuned factors of a controller in a scenario are kept."""
    return Path(folder) / f"{controller}-{scenario}.yaml"
