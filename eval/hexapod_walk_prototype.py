"""Prototype: the hexapod walking with the body layer (hexapod_env.gait) feeding the existing
hybrid controller (compiled kernel, one LegSimulation.advance per 1 kHz tick).

python walk.py --variant paper --seconds 5 [--seed 0] [--no-posture] [--ff plan|none]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import mujoco
import numpy as np

from hexapod_env.assets import HEXAPOD_LEG_PREFIXES, hexapod_spec
from hexapod_env.controllers import kernel
from hexapod_env.controllers.gains import ControllerGains
from hexapod_env.controllers.hybrid import HybridController
from hexapod_env.gait import (
    GaitGenerator,
    PostureController,
    PostureParams,
    WalkParams,
    attitude_from_quaternion,
    body_height_from_feet,
    nominal_body_height,
    robot_weight,
    share_load,
)
from hexapod_env.kinematics import forward_kinematics, jacobian, joint_space_reference
from hexapod_env.robot import BodyParams, LegParams
from hexapod_env.simulation import LegSimulation
from hexapod_env.terrain import TerrainParams, add_terrain, randomize_terrain

TERRAIN = TerrainParams(extent=(5.0, 1.6), x_offset=1.2)


def build_model(terrain: str, payload: float):
    spec = hexapod_spec()
    if payload > 0:
        torso = spec.body("torso")
        torso.mass = payload
        torso.ipos = [0.0, 0.0, 0.05]
        # a 1.0 x 0.5 x 0.1 m slab
        torso.inertia = [
            payload * (0.25 + 0.01) / 12,
            payload * (1.0 + 0.01) / 12,
            payload * (1.0 + 0.25) / 12,
        ]
        torso.explicitinertial = True
    add_terrain(spec, terrain, TERRAIN)
    return spec.compile()


def tilt_deg(quat):
    w, x, y, z = quat
    return math.degrees(math.acos(max(-1.0, min(1.0, 1 - 2 * (x * x + y * y)))))


def run(args, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    model = build_model(args.terrain, args.payload)
    if args.terrain != "flat":
        randomize_terrain(model, args.terrain, rng, TERRAIN)
    gains = ControllerGains()
    ctl = HybridController(n_legs=6, variant=args.variant, gains=gains)
    sim = LegSimulation(model, list(HEXAPOD_LEG_PREFIXES), ctl)
    walk = WalkParams(
        gait=args.gait,
        forward_speed=args.speed,
        yaw_rate=args.yaw,
        period=args.period,
        duty_factor=args.duty,
        lift_height=args.lift,
        shape="smooth"
        if (args.shape == "auto" and args.variant == "improved") or args.shape == "smooth"
        else "paper",
        stand_time=args.stand,
    )
    body, leg = BodyParams(), LegParams()
    gen = GaitGenerator(walk, body, leg)
    h_nom = nominal_body_height(walk.foot_depth, body, leg)
    posture = PostureController(
        PostureParams(
            kp_height=args.kp_h,
            ki_height=args.ki_h,
            kp_pitch=args.kp_a,
            ki_pitch=args.ki_a,
            kd_pitch=args.kd_a,
            kp_roll=args.kp_r,
            ki_roll=args.ki_r,
            kd_roll=args.kd_r,
        ),
        gen.hips,
        h_nom,
    )
    weight = robot_weight(body, leg, args.payload)
    qpos = model.key_qpos[0].copy()
    qpos[2] += args.lift0
    qpos[7:] += rng.normal(0.0, args.noise, 18)
    qvel = rng.normal(0.0, args.noise, model.nv)
    n_total = round((args.stand + args.seconds) / sim.dt) + 2
    sim.reset(qpos, qvel, []) if False else None
    mujoco.mj_resetData(model, sim.data)
    sim.data.qpos[:] = qpos
    sim.data.qvel[:] = qvel
    mujoco.mj_forward(model, sim.data)
    sim.table = np.zeros((n_total, 6, kernel.REF_SIZE))
    sim.rail_schedule = np.zeros((n_total, 3))
    sim.controller.reset()
    sim.tick = 0
    gs = None if args.gain_scale == 1.0 else np.full((6, 9), args.gain_scale)
    if args.scale_kin != 1.0 or args.scale_smc != 1.0:
        gs = np.ones((6, 9)) * args.gain_scale
        gs[:, 0:4] *= args.scale_kin
        gs[:, 4:9] *= args.scale_smc
    quat_adr = model.sensor("imu_quat").adr[0]
    gyro_adr = model.sensor("imu_gyro").adr[0]
    qadr = sim.qpos_adr
    d = sim.data
    dt = sim.dt
    log = []
    status = "ok"
    command = np.zeros((6, 3))
    noise = np.zeros((1, 6, 2))
    t0 = time.time()
    fell = False
    diag = []
    foot_sites = [model.site(p + "foot").id for p in HEXAPOD_LEG_PREFIXES]
    n_ticks = n_total - 2
    for k in range(n_ticks):
        tg = gen.step(dt)
        q_meas = d.qpos[qadr]
        roll, pitch, _ = attitude_from_quaternion(d.sensordata[quat_adr : quat_adr + 4])
        foot_leg = forward_kinematics(q_meas)
        if args.height_source == "feet":
            h = body_height_from_feet(foot_leg, tg.stance, roll, pitch, gen.hips)
        else:
            h = d.qpos[2]
        gyro = d.sensordata[gyro_adr : gyro_adr + 3]
        shift = (
            posture.update(dt, h, roll, pitch, gyro[0], gyro[1]) if args.posture else np.zeros(6)
        )
        pos = tg.position.copy()
        pos[:, 2] += shift
        q, qd, qdd = joint_space_reference(pos, tg.velocity, tg.acceleration)
        row = sim.table[sim.tick]
        row[:, kernel.R_POS : kernel.R_POS + 3] = pos
        row[:, kernel.R_Q : kernel.R_Q + 3] = q
        row[:, kernel.R_QD : kernel.R_QD + 3] = qd
        row[:, kernel.R_QDD : kernel.R_QDD + 3] = qdd
        row[:, kernel.R_PHASE] = np.where(tg.stance, 2.0, 1.0)
        row[:, kernel.R_CYCLE] = tg.cycle_phase
        if args.ff == "plan":
            forces = share_load(weight, tg.load_weight, tg.position_body[:, :2])
            jac = jacobian(q_meas)
            command = forces[:, None] * jac[:, 2, :]
        ticks, status, lg = sim.advance(1, noise, command=command, gain_scale=gs)
        if status != "ok":
            break
        if args.diag:
            diag.append(
                (
                    sim.tick * dt,
                    tg.stance.copy(),
                    lg[0, :, kernel.L_LAW].copy(),
                    lg[0, :, kernel.L_FORCE].copy(),
                    lg[0, :, kernel.L_GAP].copy(),
                    (pos - lg[0, :, kernel.L_FOOT : kernel.L_FOOT + 3]).copy(),
                    d.site_xpos[foot_sites].copy(),
                )
            )
        if k % 10 == 0:
            log.append(
                (sim.tick * dt, d.qpos[0], d.qpos[1], d.qpos[2], tilt_deg(d.qpos[3:7]), roll, pitch)
            )
        if d.qpos[2] < 0.6 or tilt_deg(d.qpos[3:7]) > 45:
            fell = True
            break
    arr = np.array(log)
    walk_part = arr[arr[:, 0] > args.stand + 0.0]
    t_end = arr[-1, 0]
    res = {
        "seed": seed,
        "status": status,
        "fell": fell,
        "t_end": round(t_end, 3),
        "x_end": round(float(d.qpos[0]), 4),
        "mean_speed": round(
            float((arr[-1, 1] - walk_part[0, 1]) / max(t_end - walk_part[0, 0], 1e-9)), 4
        ),
        "height_min": round(float(walk_part[:, 3].min() - h_nom), 4),
        "height_max": round(float(walk_part[:, 3].max() - h_nom), 4),
        "tilt_max": round(float(walk_part[:, 4].max()), 2),
        "y_end": round(float(d.qpos[1]), 4),
        "wall_s": round(time.time() - t0, 1),
        "switches": int(ctl.state[:, kernel.S_SWITCHES].sum()),
    }
    if args.diag:
        import pickle

        pickle.dump(diag, open(args.diag, "wb"))
    if args.trace:
        for r in arr[:: max(1, len(arr) // 20)]:
            print("  t=%.2f x=%.3f y=%.3f z=%.3f tilt=%.1f roll=%.3f pitch=%.3f" % tuple(r))
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--variant", default="paper")
    ap.add_argument("--gait", default="tripod")
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--stand", type=float, default=1.0)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--speed", type=float, default=0.1)
    ap.add_argument("--yaw", type=float, default=0.0)
    ap.add_argument("--period", type=float, default=2.0)
    ap.add_argument("--duty", type=float, default=None)
    ap.add_argument("--lift", type=float, default=0.08)
    ap.add_argument("--shape", default="auto")
    ap.add_argument("--no-posture", dest="posture", action="store_false")
    P = PostureParams()
    ap.add_argument("--kp-h", type=float, default=P.kp_height)
    ap.add_argument("--ki-h", type=float, default=P.ki_height)
    ap.add_argument("--kp-a", type=float, default=P.kp_pitch)
    ap.add_argument("--ki-a", type=float, default=P.ki_pitch)
    ap.add_argument("--kd-a", type=float, default=P.kd_pitch)
    ap.add_argument("--kp-r", type=float, default=P.kp_roll)
    ap.add_argument("--ki-r", type=float, default=P.ki_roll)
    ap.add_argument("--kd-r", type=float, default=P.kd_roll)
    ap.add_argument("--height-source", default="feet", choices=["feet", "truth"])
    ap.add_argument("--ff", default="none", choices=["none", "plan"])
    ap.add_argument("--gain-scale", type=float, default=1.0)
    ap.add_argument("--scale-kin", type=float, default=1.0)
    ap.add_argument("--scale-smc", type=float, default=1.0)
    ap.add_argument("--terrain", default="flat")
    ap.add_argument("--payload", type=float, default=0.0)
    ap.add_argument("--noise", type=float, default=0.01)
    ap.add_argument("--lift0", type=float, default=0.0)
    ap.add_argument("--trace", action="store_true")
    ap.add_argument("--diag", default=None)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    results = [run(args, s) for s in args.seeds]
    for r in results:
        print(json.dumps(r))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), "results": results}, f, indent=1)


if __name__ == "__main__":
    main()
