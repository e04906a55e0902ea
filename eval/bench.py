"""Benchmarks, side by side in one run (these machines are noisy: compare ratios, not runs).

    python -m eval.bench [--json PATH] [--quick] [--only SECTION ...]

Sections:

* ``controller``: one hybrid-controller tick (sensor beliefs -> DSmT -> Table 4 -> law ->
  torque) per leg, for 1 leg and a batch of 6: the compiled kernel alone (in a compiled loop),
  through ``HybridController.tick`` from Python, and the numpy reference;
* ``physics``: the 1 kHz loop, ``LegSimulation.advance`` with the controller in the loop,
  against a bare ``mujoco.mj_step`` loop over the same model (and the hexapod model);
* ``envs``: env steps/s and physics ticks/s of every registered env in every control mode,
  the same model's bare ``mj_step``, Gymnasium's ``Ant-v5`` for scale, and ``SubprocVecEnv``
  with 2 workers against 1.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
import timeit

import mujoco
import numba
import numpy as np

from hexapod_env.controllers import HybridController, JointReference, kernel
from hexapod_env.reference import Phase

__all__ = ["bench_controller", "bench_physics", "main"]

HOME = np.array([0.0, -0.7074832118, 1.1902491351])


def _best_us(fn, number: int, repeat: int = 5) -> float:
    """Best of ``repeat`` runs of ``number`` calls, microseconds per call."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


@numba.njit
def _tick_loop(n_iter, cfg, gains, state, q, qd, force, gap, ref, blend, command, tau):
    for k in range(n_iter):
        # alternate contact and air every 500 ticks so both laws and the switch logic run
        f = force[0] if (k // 500) % 2 == 0 else 0.0
        for leg in range(force.shape[0]):
            force[leg] = f
        kernel.controller_tick(
            cfg, gains, state, q, qd, force, gap, ref, kernel.MODE_DECIDE, blend, command, tau
        )


def _controller_inputs(n: int):
    ref = np.zeros((n, kernel.REF_SIZE))
    ref[:, kernel.R_POS : kernel.R_POS + 3] = [0.01, 0.0, 1.09]
    ref[:, kernel.R_Q : kernel.R_Q + 3] = HOME + 0.01
    ref[:, kernel.R_PHASE] = Phase.SUPPORT
    return (
        np.tile(HOME, (n, 1)),
        np.full((n, 3), 0.1),
        np.full(n, 30.0),
        np.full(n, 0.001),
        ref,
    )


def bench_controller(quick: bool = False) -> dict[str, float]:
    """Microseconds per leg-tick of the controller, compiled and reference."""
    out: dict[str, float] = {}
    n_iter = 20_000 if quick else 200_000
    for n_legs in (1, 6):
        for variant in ("paper", "improved"):
            c = HybridController(variant=variant, n_legs=n_legs)
            q, qd, force, gap, ref = _controller_inputs(n_legs)
            gains = c.effective_gains()
            blend, command, tau = np.zeros(n_legs), np.zeros((n_legs, 3)), np.zeros((n_legs, 3))
            args = (c.config, gains, c.state, q, qd, force, gap, ref, blend, command, tau)
            _tick_loop(10, *args)  # compile
            t = min(timeit.repeat(lambda a=args: _tick_loop(n_iter, *a), number=1, repeat=3))
            out[f"kernel_{variant}_{n_legs}leg_us_per_leg_tick"] = t / n_iter / n_legs * 1e6
        c = HybridController(n_legs=n_legs)
        q, qd, force, gap, ref = _controller_inputs(n_legs)
        jref = JointReference(
            ref[:, 0:3], ref[:, 3:6], ref[:, 6:9], ref[:, 9:12], ref[:, kernel.R_PHASE]
        )
        out[f"tick_from_python_{n_legs}leg_us"] = _best_us(
            lambda c=c, a=(q, qd, force, gap, jref): c.tick(*a), 2000 if quick else 20000
        )
        slow = HybridController(n_legs=n_legs, backend="numpy")
        out[f"tick_numpy_reference_{n_legs}leg_us"] = _best_us(
            lambda c=slow, a=(q, qd, force, gap, jref): c.tick(*a), 200 if quick else 1000
        )
    return out


def bench_physics(quick: bool = False) -> dict[str, float]:
    """The 1 kHz loop with the controller against a bare mj_step loop on the same model."""
    from hexapod_env.assets import load_hexapod, load_leg
    from hexapod_env.kinematics import inverse_kinematics
    from hexapod_env.reference import FootReference, GaitParams
    from hexapod_env.simulation import LegSimulation

    n = 5000 if quick else 23000
    out: dict[str, float] = {}
    for variant in ("paper", "improved"):
        model = load_leg()
        sim = LegSimulation(model, [""], HybridController(variant=variant))
        ref = FootReference(GaitParams(shape="paper" if variant == "paper" else "smooth"))

        def run(sim=sim, ref=ref, model=model):
            sim.reset(inverse_kinematics(ref.start), np.zeros(model.nv), [ref])
            sim.advance(n, np.zeros((n, 1, 2)))

        run()
        out[f"leg_loop_{variant}_us_per_tick"] = (
            min(timeit.repeat(run, number=1, repeat=3)) / n * 1e6
        )
    for name, model in (("leg", load_leg()), ("hexapod", load_hexapod())):
        data = mujoco.MjData(model)

        def bare(model=model, data=data):
            mujoco.mj_resetDataKeyframe(model, data, 0)
            for _ in range(n):
                mujoco.mj_step(model, data)

        out[f"{name}_bare_mj_step_us"] = min(timeit.repeat(bare, number=1, repeat=3)) / n * 1e6
    for variant in ("paper", "improved"):
        out[f"leg_loop_{variant}_ratio_to_bare_mj_step"] = (
            out[f"leg_loop_{variant}_us_per_tick"] / out["leg_bare_mj_step_us"]
        )
    return out


SECTIONS = {"controller": bench_controller, "physics": bench_physics}


def machine() -> dict[str, str]:
    import os

    return {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": str(os.cpu_count()),
        "mujoco": mujoco.__version__,
        "numba": numba.__version__,
        "numpy": np.__version__,
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", help="write the results to this JSON file")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (smoke test)")
    parser.add_argument("--only", nargs="+", choices=sorted(SECTIONS), help="sections to run")
    args = parser.parse_args(argv)
    result: dict = {"machine": machine(), "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    for name in args.only or list(SECTIONS):
        result[name] = SECTIONS[name](args.quick)
        print(f"[{name}]")
        for key, value in result[name].items():
            print(f"  {key:52s} {value:10.3f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)
    return result


if __name__ == "__main__":
    main()
