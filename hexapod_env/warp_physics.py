"""The hexapod's physics for many worlds at once under MuJoCo Warp, checked against MuJoCo C.

The first measured piece of the GPU path (``docs/gpu.md``): a model is copied to a Warp device
(``"cpu"`` here, ``"cuda:0"`` on a GPU), stepped for ``n_worlds`` worlds in one batch, and the
result compared world by world with ``mujoco.mj_step`` from the same initial state and ctrl.
MuJoCo Warp computes in float32, so it matches MuJoCo C (float64) to a few 1e-5 in qpos over
200 steps of the hexapod, not bitwise (the numbers and their caveats: ``docs/gpu.md``).

Needs the ``gpu`` extra (``pip install "hexapod_env[gpu]"``: ``mujoco-warp`` and ``warp-lang``);
nothing here imports it before it is called. Warp compiles its kernels on first use (about a
minute on two CPU cores) and keeps them in its kernel cache (Warp's default folder, or
``kernel_cache_dir``), so later runs load them in about a second.

    >>> from hexapod_env.assets import load_hexapod
    >>> model = load_hexapod()
    >>> result = compare_with_mujoco(model, n_worlds=16, n_steps=200)  # doctest: +SKIP
    >>> result.max_abs_qpos_diff  # doctest: +SKIP
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from types import ModuleType

import mujoco
import numpy as np

from hexapod_env.assets import HEXAPOD_LEG_PREFIXES
from hexapod_env.readouts import LegReadout

__all__ = [
    "INSTALL_HINT",
    "WarpComparison",
    "compare_with_mujoco",
    "initial_states",
    "standing_ctrl",
    "step_worlds",
    "step_worlds_mujoco",
]

INSTALL_HINT = 'pip install "hexapod_env[gpu]"'


def _import_warp(kernel_cache_dir: str | None, quiet: bool) -> tuple[ModuleType, ModuleType]:
    """(warp, mujoco_warp), imported on first use, the cache folder and the log level set
    before MuJoCo Warp initialises Warp (which reads the cache folder once)."""
    try:
        import warp as wp

        if kernel_cache_dir is not None:
            wp.config.kernel_cache_dir = str(kernel_cache_dir)
        if quiet and hasattr(wp.config, "log_level"):  # the banner, a line per kernel module
            wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)
        import mujoco_warp as mjw
    except ImportError as exc:
        raise ImportError(
            "hexapod_env.warp_physics needs MuJoCo Warp, which comes with the optional 'gpu' "
            f"extra (mujoco-warp, Python >= 3.11): {INSTALL_HINT}"
        ) from exc
    return wp, mjw


def initial_states(
    model: mujoco.MjModel,
    n_worlds: int,
    keyframe: str = "home",
    qvel_scale: float = 0.0,
    seed: int = 0,
    lower_by: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """(qpos0 (n_worlds, nq), qvel0 (n_worlds, nv)): the keyframe's state in every world.

    Args:
        model: the compiled model.
        n_worlds: number of worlds.
        keyframe: name of the keyframe to start from.
        qvel_scale: standard deviation of Gaussian noise added to every velocity (rad/s or m/s
            per dof), drawn from ``seed``, so that the worlds follow different trajectories.
        seed: seed of that noise.
        lower_by: lower every free joint by this much, m. The hexapod's ``home`` keyframe has
            its feet exactly on the floor (distance 0), which float32 (Warp) rounds into
            contact and float64 (C) does not; lowered by 1e-6 m both see the six contacts.
    """
    if n_worlds < 1:
        raise ValueError(f"n_worlds must be >= 1, got {n_worlds}")
    key = model.key(keyframe)
    qpos0 = np.tile(key.qpos, (n_worlds, 1))
    qvel0 = np.tile(key.qvel, (n_worlds, 1))
    free = model.jnt_qposadr[model.jnt_type == mujoco.mjtJoint.mjJNT_FREE]
    qpos0[:, free + 2] -= lower_by
    if qvel_scale:
        qvel0 = qvel0 + np.random.default_rng(seed).normal(0.0, qvel_scale, qvel0.shape)
    return qpos0, qvel0


def standing_ctrl(model: mujoco.MjModel, qpos: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Motor torques (nu,) that hold the hexapod at ``qpos`` with ``scale`` times its weight
    shared equally over the six feet: per leg tau = b - J^T f, with b the joints' bias forces
    (gravity at rest), J (3, nv) the foot site's positional Jacobian and f = (0, 0, scale * m g
    / 6) the floor's push on the foot (world frame, N). Other actuators get 0."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    legs = [LegReadout(model, prefix) for prefix in HEXAPOD_LEG_PREFIXES]
    weight = -model.opt.gravity[2] * model.body_subtreemass[model.body("torso").id]
    push = np.array([0.0, 0.0, scale * weight / len(legs)])
    ctrl = np.zeros(model.nu)
    jacp = np.zeros((3, model.nv))
    for leg in legs:
        mujoco.mj_jacSite(model, data, jacp, None, leg.foot_site)
        ctrl[leg.actuator_ids] = data.qfrc_bias[leg.dof_adr] - (jacp.T @ push)[leg.dof_adr]
    return ctrl


def _per_world(value, n_worlds: int, width: int, name: str) -> np.ndarray:
    """``value`` (width,) or (n_worlds, width) as (n_worlds, width) float64; None is zeros."""
    if value is None:
        return np.zeros((n_worlds, width))
    out = np.asarray(value, dtype=np.float64)
    if out.shape == (width,):
        out = np.tile(out, (n_worlds, 1))
    if out.shape != (n_worlds, width):
        raise ValueError(
            f"{name} must have shape ({width},) or ({n_worlds}, {width}), got {out.shape}"
        )
    return out


def step_worlds(
    model: mujoco.MjModel,
    qpos0: np.ndarray,
    qvel0: np.ndarray,
    n_steps: int,
    ctrl: np.ndarray | None = None,
    *,
    device: str = "cpu",
    kernel_cache_dir: str | None = None,
    quiet: bool = True,
) -> np.ndarray:
    """Step ``model`` under MuJoCo Warp for ``n_steps`` steps in a batch of worlds.

    Args:
        model: the compiled MuJoCo model (e.g. :func:`hexapod_env.assets.load_hexapod`).
        qpos0: initial joint positions, (n_worlds, nq) (see :func:`initial_states`).
        qvel0: initial joint velocities, (n_worlds, nv).
        n_steps: physics steps (``model.opt.timestep`` each).
        ctrl: actuator inputs held for all steps, (nu,) or (n_worlds, nu); None: zero.
        device: the Warp device, ``"cpu"`` or e.g. ``"cuda:0"``.
        kernel_cache_dir: Warp's kernel cache folder (None: Warp's default, or the
            ``WARP_CACHE_PATH`` environment variable); it takes effect only before Warp
            initialises in this process.
        quiet: silence Warp's informational messages (its banner, a line per kernel module).

    Returns:
        qpos after ``n_steps`` steps, (n_worlds, nq), float64 (computed in float32).

    Raises:
        ImportError: without the ``gpu`` extra, naming it and its install line.
        RuntimeError: if a world overflowed MuJoCo Warp's contact or constraint buffers.
    """
    qpos0 = np.atleast_2d(np.asarray(qpos0, dtype=np.float64))
    n_worlds = len(qpos0)
    qpos0 = _per_world(qpos0, n_worlds, model.nq, "qpos0")
    qvel0 = _per_world(qvel0, n_worlds, model.nv, "qvel0")
    ctrl = _per_world(ctrl, n_worlds, model.nu, "ctrl")
    if n_steps < 0:
        raise ValueError(f"n_steps must be >= 0, got {n_steps}")
    wp, mjw = _import_warp(kernel_cache_dir, quiet)
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos0[0], qvel0[0]
    mujoco.mj_forward(model, data)  # sizes the contact buffers from the first world's contacts
    with wp.ScopedDevice(device):
        m = mjw.put_model(model)
        d = mjw.put_data(model, data, nworld=n_worlds)
        d.qpos.assign(qpos0.astype(np.float32))
        d.qvel.assign(qvel0.astype(np.float32))
        d.ctrl.assign(ctrl.astype(np.float32))
        for _ in range(n_steps):
            mjw.step(m, d)
        wp.synchronize_device(device)
        overflow = d.overflow.numpy()
        if overflow.any():
            worlds = np.flatnonzero(overflow).tolist()
            raise RuntimeError(
                f"MuJoCo Warp overflowed its contact or constraint buffers (mujoco_warp."
                f"OverflowType bits {sorted(set(overflow[worlds].tolist()))}) in worlds {worlds}: "
                "this model needs more than mujoco_warp.put_data's default nconmax / njmax"
            )
        return d.qpos.numpy().astype(np.float64)


def step_worlds_mujoco(
    model: mujoco.MjModel,
    qpos0: np.ndarray,
    qvel0: np.ndarray,
    n_steps: int,
    ctrl: np.ndarray | None = None,
) -> np.ndarray:
    """The reference for :func:`step_worlds`: each world stepped by ``mujoco.mj_step`` (float64)
    from the same state with the same held ctrl; qpos (n_worlds, nq)."""
    qpos0 = np.atleast_2d(np.asarray(qpos0, dtype=np.float64))
    n_worlds = len(qpos0)
    qvel0 = _per_world(qvel0, n_worlds, model.nv, "qvel0")
    ctrl = _per_world(ctrl, n_worlds, model.nu, "ctrl")
    data = mujoco.MjData(model)
    out = np.empty((n_worlds, model.nq))
    for w in range(n_worlds):
        mujoco.mj_resetData(model, data)
        data.qpos[:], data.qvel[:], data.ctrl[:] = qpos0[w], qvel0[w], ctrl[w]
        for _ in range(n_steps):
            mujoco.mj_step(model, data)
        out[w] = data.qpos
    return out


@dataclass(frozen=True)
class WarpComparison:
    """MuJoCo Warp against MuJoCo C over the same worlds (see :func:`compare_with_mujoco`).

    Attributes:
        qpos_warp: qpos after the steps under MuJoCo Warp, (n_worlds, nq).
        qpos_mujoco: the same under ``mujoco.mj_step``, (n_worlds, nq).
        warp_s: wall time of the Warp call (model upload, kernel compile or cache load on the
            first call in a process, and the steps), s.
        mujoco_s: wall time of the MuJoCo C loops, s.
    """

    qpos_warp: np.ndarray
    qpos_mujoco: np.ndarray
    warp_s: float
    mujoco_s: float

    @property
    def abs_qpos_diff(self) -> np.ndarray:
        """max |qpos_warp - qpos_mujoco| per world, (n_worlds,)."""
        return np.abs(self.qpos_warp - self.qpos_mujoco).max(axis=1)

    @property
    def max_abs_qpos_diff(self) -> float:
        """max |qpos_warp - qpos_mujoco| over all worlds and coordinates."""
        return float(self.abs_qpos_diff.max())


def compare_with_mujoco(
    model: mujoco.MjModel,
    n_worlds: int,
    n_steps: int = 200,
    ctrl: np.ndarray | None = None,
    *,
    keyframe: str = "home",
    qvel_scale: float = 0.0,
    seed: int = 0,
    lower_by: float = 0.0,
    device: str = "cpu",
    kernel_cache_dir: str | None = None,
) -> WarpComparison:
    """Step ``n_worlds`` worlds from ``keyframe`` (velocities perturbed by ``qvel_scale``, free
    joints lowered by ``lower_by``: see :func:`initial_states`) for ``n_steps`` steps with
    ``ctrl`` held, under MuJoCo Warp (:func:`step_worlds`) and under MuJoCo C
    (:func:`step_worlds_mujoco`)."""
    qpos0, qvel0 = initial_states(model, n_worlds, keyframe, qvel_scale, seed, lower_by)
    start = time.perf_counter()
    warp_qpos = step_worlds(
        model, qpos0, qvel0, n_steps, ctrl, device=device, kernel_cache_dir=kernel_cache_dir
    )
    warp_s = time.perf_counter() - start
    start = time.perf_counter()
    c_qpos = step_worlds_mujoco(model, qpos0, qvel0, n_steps, ctrl)
    return WarpComparison(warp_qpos, c_qpos, warp_s, time.perf_counter() - start)
