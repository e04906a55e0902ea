"""What one tick of the compiled hybrid controller costs: :func:`controller_tick_us`.

A measurement the evaluation reports beside its metrics (``hexapod_env.eval.evaluate``) and the
benchmarks and the Extenics study read; it runs the compiled tick in a compiled loop, so no Python
is timed.
"""

from __future__ import annotations

import timeit

import numba
import numpy as np

from hexapod_env import layout
from hexapod_env.compiled.controller_tick import MODE_BLEND, MODE_DECIDE, controller_tick
from hexapod_env.controllers import HybridController
from hexapod_env.reference import Phase

__all__ = ["controller_inputs", "controller_tick_us"]

HOME = np.array([0.0, -0.7074832118, 1.1902491351])


@numba.njit
def _tick_loop(
    n_iter, cfg, gains, state, q, qd, force, gap, ref, blend, command, tau, mode=MODE_DECIDE
):
    """``n_iter`` controller ticks in a compiled loop (what one tick costs without Python)."""
    work = np.empty(layout.WORK_SIZE)
    for k in range(n_iter):
        # alternate contact and air every 500 ticks so both laws and the switch logic run
        f = force[0] if (k // 500) % 2 == 0 else 0.0
        for leg in range(force.shape[0]):
            force[leg] = f
        controller_tick(cfg, gains, state, q, qd, force, gap, ref, mode, blend, command, tau, work)


def controller_inputs(n: int):
    """Joint angles, speeds, foot forces, gaps and reference rows of ``n`` legs in support near
    the home posture: the inputs of one timed tick."""
    ref = np.zeros((n, layout.REF_SIZE))
    ref[:, layout.R_POS : layout.R_POS + 3] = [0.01, 0.0, 1.09]
    ref[:, layout.R_Q : layout.R_Q + 3] = HOME + 0.01
    ref[:, layout.R_PHASE] = Phase.SUPPORT
    return (
        np.tile(HOME, (n, 1)),
        np.full((n, 3), 0.1),
        np.full(n, 30.0),
        np.full(n, 0.001),
        ref,
    )


def controller_tick_us(
    controller: HybridController, iterations: int = 20_000, blend: float | None = None
) -> float:
    """Compiled cost of one tick of ``controller`` per leg, in microseconds (best of 3).

    ``blend=None`` runs the built-in decision; 0 or 1 runs only the kinematic or the dynamic
    law (``MODE_BLEND``). The controller's state is used and changed.
    """
    n = controller.n_legs
    q, qd, force, gap, ref = controller_inputs(n)
    mode = MODE_DECIDE if blend is None else MODE_BLEND
    args = (controller.config, controller.effective_gains(), controller.state, q, qd, force, gap)
    rest = (ref, np.full(n, 0.0 if blend is None else blend), np.zeros((n, 3)), np.zeros((n, 3)))
    _tick_loop(10, *args, *rest, mode)  # compile
    best = min(
        timeit.repeat(lambda: _tick_loop(iterations, *args, *rest, mode), number=1, repeat=3)
    )
    return best / iterations / n * 1e6
