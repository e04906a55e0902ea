"""Reproduce issue 9's numbers: the hexapod under per-leg FootReference tracking.

python repro_issue.py [--gain-scale 4] [--stand]
"""

import argparse

SHAPE = "paper"
import math

import numpy as np

from hexapod_env.assets import HEXAPOD_LEG_PREFIXES, load_hexapod
from hexapod_env.controllers import kernel
from hexapod_env.controllers.hybrid import HybridController
from hexapod_env.reference import FootReference, GaitParams, tripod_phase_offsets
from hexapod_env.simulation import LegSimulation


def tilt_deg(quat):
    w, x, y, z = quat
    # angle between body z and world z
    zz = 1 - 2 * (x * x + y * y)
    return math.degrees(math.acos(max(-1.0, min(1.0, zz))))


def run(variant, gain_scale, stand, checkpoints):
    model = load_hexapod()
    ctl = HybridController(n_legs=6, variant=variant)
    sim = LegSimulation(model, list(HEXAPOD_LEG_PREFIXES), ctl)
    gait = GaitParams(shape=SHAPE)
    refs = [FootReference(gait, phase_offset=o) for o in tripod_phase_offsets()]
    sim.reset(model.key_qpos[0], np.zeros(model.nv), refs)
    if stand:
        home = model.key_qpos[0][7:10]
        sim.table[:, :, kernel.R_POS : kernel.R_POS + 3] = [0.0, 0.0, 1.1]
        sim.table[:, :, kernel.R_Q : kernel.R_Q + 3] = home
        sim.table[:, :, kernel.R_QD : kernel.R_QDD + 3] = 0.0
        sim.table[:, :, kernel.R_PHASE] = 2.0
    gs = None if gain_scale == 1 else np.full((6, 9), float(gain_scale))
    t = 0.0
    out = []
    for tc in checkpoints:
        n = round((tc - t) / sim.dt)
        ticks, status, _ = sim.advance(n, np.zeros((n, 6, 2)), gain_scale=gs)
        t += ticks * sim.dt
        d = sim.data
        out.append((tc, d.qpos[2], tilt_deg(d.qpos[3:7]), d.qpos[0], status))
        if status != "ok":
            break
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--gain-scale", type=float, default=1.0)
    ap.add_argument("--stand", action="store_true")
    ap.add_argument("--shape", default="paper")
    a = ap.parse_args()
    SHAPE = a.shape
    cps = [4.0] if a.stand else [4.0, 8.0, 11.0, 15.0, 19.0, 23.0]
    for variant in ("paper", "improved"):
        for tc, z, tilt, x, st in run(variant, a.gain_scale, a.stand, cps):
            print(
                f"{variant:9s} t={tc:5.1f}s torso_z={z:.3f} m tilt={tilt:5.1f} deg x={x:+.3f} m {st}"
            )
