"""How closely the pure math matches MuJoCo, and what one call of each costs.

    python -m hexapod_env.eval.studies.physics_report [--samples 500] [--json PATH]

Prints the maximum errors of the kinematics and dynamics (:mod:`hexapod_env.kinematics`,
:mod:`hexapod_env.dynamics`) against MuJoCo (site positions, ``mj_jacSite``, ``mj_fullM``,
``qfrc_bias``) and finite differences, over seeded random postures within the joint ranges,
and the wall time of one ``mj_step`` of each scene and one call of each math function for a
single leg and a batch of six. Times are medians of repeated runs on this machine; compare them
with each other, not across machines.
"""

from __future__ import annotations

import argparse
import json
import timeit

import mujoco
import numpy as np

from hexapod_env import dynamics as D
from hexapod_env import kinematics as K
from hexapod_env.assets import load_hexapod, load_leg
from hexapod_env.readouts import LegReadout

JOINT_RANGE = np.array([[-1.5708, 1.5708], [-2.0944, 2.0944], [-0.35, 2.8]])


def _postures(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(JOINT_RANGE[:, 0] + 0.05, JOINT_RANGE[:, 1] - 0.05, size=(n, 3))


def accuracy(samples: int = 500, seed: int = 0) -> dict[str, float]:
    """Maximum absolute errors over ``samples`` random states."""
    rng = np.random.default_rng(seed)
    model = load_leg()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    leg = LegReadout(model)
    err = dict.fromkeys(
        [
            "fk_vs_site_m",
            "jacobian_vs_mj_jacSite",
            "jacobian_vs_finite_diff",
            "ik_round_trip_rad",
            "H_vs_mj_fullM",
            "bias_vs_qfrc_bias_Nm",
        ],
        0.0,
    )
    full = np.zeros((3, 3))
    jacp = np.zeros((3, model.nv))
    h = 1e-6
    for q in _postures(rng, samples):
        qd = rng.normal(scale=2.0, size=3)
        data.qpos[leg.qpos_adr] = q
        data.qvel[leg.dof_adr] = qd
        mujoco.mj_forward(model, data)
        err["fk_vs_site_m"] = max(
            err["fk_vs_site_m"], np.abs(leg.foot_position(data) - K.forward_kinematics(q)).max()
        )
        jacp[:] = 0.0
        jac = K.jacobian(q)
        err["jacobian_vs_mj_jacSite"] = max(
            err["jacobian_vs_mj_jacSite"], np.abs(leg.foot_jacobian(data) - jac).max()
        )
        fd = np.column_stack(
            [
                (K.forward_kinematics(q + h * e) - K.forward_kinematics(q - h * e)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        err["jacobian_vs_finite_diff"] = max(err["jacobian_vs_finite_diff"], np.abs(fd - jac).max())
        mujoco.mj_fullM(model, data, full)
        err["H_vs_mj_fullM"] = max(err["H_vs_mj_fullM"], np.abs(full - D.inertia_matrix(q)).max())
        bias = D.coriolis_matrix(q, qd) @ qd + D.gravity_vector(q)
        err["bias_vs_qfrc_bias_Nm"] = max(
            err["bias_vs_qfrc_bias_Nm"], np.abs(data.qfrc_bias - bias).max()
        )
        rho = 0.5 * np.sin(q[1]) + 0.7 * np.sin(q[1] + q[2])
        if abs(rho) > 1e-3 and abs(q[2]) > 1e-3:
            knee = 1 if q[2] > 0 else -1
            back = K.inverse_kinematics(K.forward_kinematics(q), knee=knee)
            err["ik_round_trip_rad"] = max(err["ik_round_trip_rad"], np.abs(back - q).max())
    return {k: float(v) for k, v in err.items()}


def _median_us(fn, number: int, repeat: int = 7) -> float:
    return float(np.median(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6)


def timings(number: int = 2000) -> dict[str, float]:
    """Microseconds per call: mj_step of each scene, each math function (1 leg, 6 legs)."""
    out: dict[str, float] = {}
    for name, model in (("leg", load_leg()), ("hexapod", load_hexapod())):
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        out[f"mj_step_{name}_us"] = _median_us(lambda m=model, d=data: mujoco.mj_step(m, d), number)
    rng = np.random.default_rng(1)
    for n in (1, 6):
        q = _postures(rng, n)[0] if n == 1 else _postures(rng, n)
        qd = rng.normal(size=q.shape)
        target = K.forward_kinematics(q) + 0.01
        # reachable IK targets: the same postures with the knee bent (q3 >= 0.3)
        ik_target = K.forward_kinematics(np.abs(q) * [1, 1, 0] + [0, 0, 0.3])
        calls = {
            "forward_kinematics": lambda q=q: K.forward_kinematics(q),
            "jacobian": lambda q=q: K.jacobian(q),
            "inverse_kinematics": lambda p=ik_target: K.inverse_kinematics(p),
            "jacobian_transpose_step": lambda q=q, t=target: K.jacobian_transpose_step(q, t),
            "inertia_matrix": lambda q=q: D.inertia_matrix(q),
            "coriolis_matrix": lambda q=q, qd=qd: D.coriolis_matrix(q, qd),
            "gravity_vector": lambda q=q: D.gravity_vector(q),
        }
        for fname, fn in calls.items():
            out[f"{fname}_{n}leg_us"] = _median_us(fn, number)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=500, help="random states for accuracy")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="also write the numbers to this JSON file")
    args = parser.parse_args(argv)
    acc = accuracy(args.samples, args.seed)
    tim = timings()
    print(f"max errors over {args.samples} random states (MuJoCo {mujoco.__version__})")
    for k, v in acc.items():
        print(f"  {k:28s} {v:.2e}")
    print("time per call, microseconds (median)")
    for k, v in tim.items():
        print(f"  {k:36s} {v:8.2f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"max_errors": acc, "timings_us": tim}, fh, indent=2)


if __name__ == "__main__":
    main()
