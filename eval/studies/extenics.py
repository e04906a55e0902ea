"""Extenics from data: measure each law, rebuild the matter elements, rerun the decision.

    python -m hexapod_env.eval.studies.extenics [--json PATH] [--quick]

The paper's offline stage (Sec. 3) grades the kinematic (R1) and dynamic (R2) laws by hand and
says the result "could be reiterated for future datasets". This script measures, in MuJoCo,
each law alone on the leg:

* ``computation_time_us``: one compiled controller tick of the law, per leg;
* ``tracking_time_s``: from 5 cm off, the time until the foot stays within 2 mm of a target
  (free leg in the air, the paper's "reference tracking time");
* ``tracking_error_mm``: mean 3-D foot error over the paper's experiment (fixed mount);
* ``payload_error_mm``: the same on the rail mount carrying a 10 kg platform;
* ``push_error_mm``: the same with random 60 N pushes on the foot;

grades them (:func:`hexapod_env.decision.extenics.matter_elements_from_measurements`), prints
them beside the paper's qualitative R1 and R2 and reruns the phase decision with both sets.
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import mujoco
import numpy as np

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.assets import load_leg
from hexapod_env.baselines import DynamicOnlyPolicy, KinematicOnlyPolicy
from hexapod_env.controllers import HybridController, JointReference
from hexapod_env.decision import extenics
from hexapod_env.eval.evaluate import episode_metrics, run_episode
from hexapod_env.eval.timing import controller_tick_us
from hexapod_env.kinematics import forward_kinematics, inverse_kinematics
from hexapod_env.readouts import LegReadout

__all__ = ["main", "measure_law"]

LAWS = {"kinematic": (0.0, KinematicOnlyPolicy), "dynamic": (1.0, DynamicOnlyPolicy)}


def computation_time_us(weight: float, iterations: int = 50_000) -> float:
    """Compiled cost of one tick of the law with dynamic weight ``weight`` (0 or 1), per leg."""
    return controller_tick_us(HybridController(), iterations, blend=weight)


def tracking_time_s(weight: float, tolerance: float = 0.002, offset: float = 0.05) -> float:
    """Time until the foot stays within ``tolerance`` of a target ``offset`` away (free leg)."""
    model = load_leg()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    leg = LegReadout(model)
    target = np.array([0.05, 0.0, 0.98])
    data.qpos[:] = inverse_kinematics(target + np.array([offset, 0.0, 0.0]))
    q_t = inverse_kinematics(target)
    ref = JointReference(
        target[None], q_t[None], np.zeros((1, 3)), np.zeros((1, 3)), np.array([1.0])
    )
    c = HybridController()
    inside_since = None
    for k in range(5000):
        q, qd = leg.joint_angles(data), leg.joint_velocities(data)
        data.ctrl[:] = c.tick(q, qd, [0.0], [0.1], ref, blend=[weight])[0]
        mujoco.mj_step(model, data)
        if np.linalg.norm(forward_kinematics(leg.joint_angles(data)) - target) < tolerance:
            inside_since = k if inside_since is None else inside_since
            if k - inside_since >= 200:
                return (inside_since + 1) * model.opt.timestep
        else:
            inside_since = None
    return 5.0


def _episode_error_mm(weight: float, policy_cls, seed: int, **env_kwargs) -> float:
    env = gym.make("HexapodLeg-v1", control_mode="switch", **env_kwargs)
    record = run_episode(env, policy_cls(env), seed)
    env.close()
    return episode_metrics(record, 0.001)["error_3d_mean_mm"]


def measure_law(name: str, seed: int = 0, quick: bool = False) -> dict[str, float]:
    """The five raw characteristics of law ``name`` ("kinematic" or "dynamic")."""
    weight, policy_cls = LAWS[name]
    scenario = {"n_steps": 1} if quick else {}
    return {
        "computation_time_us": computation_time_us(weight, 5_000 if quick else 50_000),
        "tracking_time_s": tracking_time_s(weight),
        "tracking_error_mm": _episode_error_mm(weight, policy_cls, seed, **scenario),
        "payload_error_mm": _episode_error_mm(
            weight, policy_cls, seed, mount="rail", payload_kg=10.0, **scenario
        ),
        "push_error_mm": _episode_error_mm(
            weight, policy_cls, seed, push_force=60.0, push_probability=2.0, **scenario
        ),
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", help="write the measurements and decisions to this file")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="one step instead of three")
    args = parser.parse_args(argv)
    raw = {name: measure_law(name, args.seed, args.quick) for name in LAWS}
    rebuilt = extenics.matter_elements_from_measurements(raw)
    paper = {"kinematic": extenics.R1, "dynamic": extenics.R2}
    print("measured characteristics (lower is better)")
    print(f"  {'':24s}{'kinematic':>14s}{'dynamic':>14s}")
    for key in raw["kinematic"]:
        print(f"  {key:24s}{raw['kinematic'][key]:14.3f}{raw['dynamic'][key]:14.3f}")
    print("\nmatter elements: paper (Eq. 4-5) vs rebuilt from the measurements")
    columns = ("R1 paper", "R1 data", "R2 paper", "R2 data")
    print(f"  {'characteristic':24s}" + "".join(f"{c:>12s}" for c in columns))
    for c in extenics.CHARACTERISTICS:
        print(
            f"  {c:24s}{paper['kinematic'].qualitative()[c]:>12s}"
            f"{rebuilt['kinematic'].qualitative()[c]:>12s}"
            f"{paper['dynamic'].qualitative()[c]:>12s}{rebuilt['dynamic'].qualitative()[c]:>12s}"
        )
    decision_paper = extenics.decide()
    decision_data = extenics.decide(candidates=(rebuilt["kinematic"], rebuilt["dynamic"]))
    print("\ndecision with the paper's matter elements\n" + decision_paper.format_table())
    print("\ndecision with the measured matter elements\n" + decision_data.format_table())
    result = {
        "measurements": raw,
        "grades": {k: dict(v.values) for k, v in rebuilt.items()},
        "decision_paper": decision_paper.choice,
        "decision_measured": decision_data.choice,
        "degrees_paper": decision_paper.degrees,
        "degrees_measured": decision_data.degrees,
    }
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)
    return result


if __name__ == "__main__":
    main()
