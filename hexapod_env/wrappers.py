"""Observation wrappers for the entries that a scenario keeps (nearly) constant.

The paper's gait is planar: every foot reference lies in the leg's x-z plane and pushes act in
that plane, so the coxa angle q1, its speed and the foot's y error stay ~0. Without reset noise
they are 0 to 1e-18 over a whole episode of the built-in controller; what they carry is the decay
of the reset's random initial q1 (U(-0.01, 0.01) rad, ``reset_noise_scale``) and, on rough
ground, a small out-of-plane wobble: over an episode (seed 0, default env) their variances are
3.4e-7, 4.0e-7 and 3.5e-9 against >= 5.5e-6 for every other entry. A normaliser such as
Gymnasium's ``NormalizeObservation`` or SB3's ``VecNormalize`` divides each entry by its running
standard deviation and so blows these up to unit scale: the agent sees three inputs that say
nothing about the task. Two wrappers remove them without touching the env (its
``observation_space``, ``observation_structure`` and the offsets :mod:`baselines` read stay as
documented):

- :class:`DropConstantObservations` drops the entries (by default :data:`PLANAR_GAIT_ENTRIES`):
  a shorter ``Box``, for agents that only read the observation;
- :class:`FloorConstantObservations` keeps the layout and zeroes each listed entry while its
  magnitude is below a floor (by default :data:`PLANAR_GAIT_FLOORS`, above what the planar gait
  produces), so a normaliser sees an exact constant and anything that indexes the observation
  (the baselines) keeps working.

Entries are named after ``env.unwrapped.observation_structure`` (name -> number of entries,
Gymnasium v5's convention) and found through ``observation_slices`` (name -> indices, one row
per leg for a per-leg entry of several legs; an env without it has its entries one after the
other, as Gymnasium's): ``"joint_angles[0]"`` is q1, ``"foot_error"`` the whole group. In an env
with several legs (one block of entries per leg) a name selects that entry in every leg; the
hexapod's body entries and ``last_action`` are named the same way (``"gravity[2]"``). To
measure the variance of each entry over an episode of the built-in controller (how the
defaults were chosen)::

    python -m hexapod_env.wrappers
    # the floors: the largest |x| of each entry, seeds 0-19, in the README's training scenario
    KW="--env-kwarg mount=rail --env-kwarg payload_kg=10 --env-kwarg terrain=rough"
    KW="$KW --env-kwarg force_noise_std=0.5 --env-kwarg proximity_noise_std=0.001"
    for s in $(seq 0 19); do python -m hexapod_env.wrappers --seed $s $KW; done
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from hexapod_env.cli import check_seed, parse_env_kwarg

__all__ = [
    "PLANAR_GAIT_ENTRIES",
    "PLANAR_GAIT_FLOORS",
    "DropConstantObservations",
    "FloorConstantObservations",
    "main",
    "observation_indices",
    "observation_names",
    "observation_statistics",
]

# q1 (rad), q1' (rad/s) and the foot's y error (m): ~0 in the planar gait
PLANAR_GAIT_ENTRIES = ("joint_angles[0]", "joint_speeds[0]", "foot_error[1]")
# dead bands above the largest magnitude the built-in controller produces over an episode,
# seeds 0-19, in the default env (9.1 mrad, 0.040 rad/s, 0.95 mm) and in the README's training
# scenario, rail, 10 kg, rough ground, sensor noise (18 mrad, 0.12 rad/s, 1.4 mm)
PLANAR_GAIT_FLOORS = MappingProxyType(
    {"joint_angles[0]": 0.03, "joint_speeds[0]": 0.2, "foot_error[1]": 0.003}
)

_ENTRY = re.compile(r"^(?P<name>[A-Za-z_]\w*)(?:\[(?P<index>\d+)\])?$")


def _shape(space: spaces.Space) -> tuple[int, ...]:
    """The shape of a space that has one (a Box's)."""
    if space.shape is None:
        raise TypeError(f"{space} has no shape")
    return space.shape


def _layout(env: gym.Env) -> dict[str, np.ndarray]:
    """Name -> the flat indices of each entry of the observation, an int array of the entry's
    shape ((n_legs, size) for a per-leg entry of several legs, else (size,))."""
    unwrapped = env.unwrapped
    structure = getattr(unwrapped, "observation_structure", None)
    if not isinstance(structure, Mapping) or not structure:
        raise TypeError(
            f"{type(unwrapped).__name__} has no observation_structure: these wrappers need "
            "one of the project's envs (e.g. gymnasium.make('hexapod_env:HexapodLeg-v1'))"
        )
    for name, size in structure.items():
        if isinstance(size, (bool, np.bool_)) or not isinstance(size, (int, np.integer)):
            raise TypeError(
                "observation_structure must map each name to its number of entries (an int, "
                f"Gymnasium v5's convention), got {name!r}: {size!r}"
            )
    total = sum(int(size) for size in structure.values())
    shape = env.observation_space.shape
    if shape != (total,):
        raise ValueError(
            f"observation_structure describes {total} entries, the observation space has "
            f"shape {shape}: wrap the env before any wrapper that changes the observation"
        )
    given = getattr(unwrapped, "observation_slices", None)
    if given is None:  # Gymnasium's convention: the entries one after the other
        offsets = np.cumsum([0, *structure.values()])
        return {
            name: np.arange(start, start + size)
            for (name, size), start in zip(structure.items(), offsets.tolist(), strict=False)
        }
    slices = {name: np.asarray(given[name], dtype=np.intp) for name in structure}
    covered = np.sort(np.concatenate([index.reshape(-1) for index in slices.values()]))
    if not np.array_equal(covered, np.arange(total)):
        raise ValueError(
            f"observation_slices of {type(unwrapped).__name__} do not cover each of the "
            f"{total} entries once"
        )
    return slices


def observation_names(env: gym.Env) -> tuple[str, ...]:
    """The name of each entry of the flat observation of ``env``, in order.

    Args:
        env: one of the project's envs, possibly wrapped by wrappers that keep its observation.

    Returns:
        ``"joint_angles[0]"``, ``"joint_angles[1]"``, ... for one leg; with several legs
        ``"joint_angles[l,i]"`` for entry i of leg l (one block per leg); an entry that is not
        per leg (the hexapod's ``"gravity"``, ``"last_action"``) ``"gravity[i]"``.
    """
    slices = _layout(env)
    names = [""] * sum(index.size for index in slices.values())
    for name, index in slices.items():
        if index.ndim == 2:  # one row per leg
            for (leg, i), k in np.ndenumerate(index):
                names[k] = f"{name}[{leg},{i}]"
        else:
            for i, k in enumerate(index.tolist()):
                names[k] = f"{name}[{i}]"
    return tuple(names)


def observation_indices(env: gym.Env, entries: Sequence[str]) -> np.ndarray:
    """Sorted flat indices of the named ``entries`` (in every leg).

    Args:
        env: one of the project's envs, possibly wrapped by wrappers that keep its observation.
        entries: ``"group[i]"`` (entry i of a group of ``observation_structure``) or ``"group"``
            (the whole group).

    Returns:
        int array of the indices into the flat observation.

    Raises:
        ValueError: an entry that is not a group of the structure, or an index out of range.
    """
    if isinstance(entries, str):
        raise TypeError(f"entries must be a sequence of names, got the string {entries!r}")
    slices = _layout(env)
    selected: set[int] = set()
    for entry in entries:
        match = _ENTRY.match(str(entry))
        if match is None or match["name"] not in slices:
            raise ValueError(
                f"unknown observation entry {entry!r}: use 'group' or 'group[i]' with a group of "
                f"{tuple(slices)}"
            )
        name, index = match["name"], slices[match["name"]]
        size = index.shape[-1]  # per leg
        if match["index"] is None:
            selected.update(index.reshape(-1).tolist())
        elif int(match["index"]) < size:
            selected.update(np.atleast_1d(index[..., int(match["index"])]).tolist())
        else:
            raise ValueError(f"{entry!r}: {name} has {size} entries, index 0 ... {size - 1}")
    return np.array(sorted(selected), dtype=np.intp)


class DropConstantObservations(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Drop the named observation entries (by default the planar gait's constant ones).

    The new ``observation_space`` is the env's ``Box`` without those entries (same bounds and
    dtype for the others); ``kept_names`` / ``dropped_names`` say what is where. The env itself
    is unchanged: ``env.unwrapped.observation_space`` and ``observation_structure`` still describe
    the full observation, which the classical policies of :mod:`baselines` need (run those on
    the unwrapped env, or use :class:`FloorConstantObservations`, which keeps the layout).

    Args:
        env: one of the project's envs (``gymnasium.make("hexapod_env:HexapodLeg-v1")``),
            before any wrapper that changes the observation.
        entries: names of the entries to drop, see :func:`observation_indices`; at least one
            entry must remain.

    Example::

        env = DropConstantObservations(gym.make("hexapod_env:HexapodLeg-v1"))  # 18 entries
        venv = make_vec_env("hexapod_env:HexapodLeg-v1", wrapper_class=DropConstantObservations)
    """

    def __init__(self, env: gym.Env, entries: Sequence[str] = PLANAR_GAIT_ENTRIES):
        gym.utils.RecordConstructorArgs.__init__(self, entries=tuple(entries))
        gym.ObservationWrapper.__init__(self, env)
        names = observation_names(env)
        drop = observation_indices(env, entries)
        if len(drop) == 0:
            raise ValueError("entries is empty: name at least one observation entry to drop")
        if len(drop) == len(names):
            raise ValueError("entries names every observation entry: nothing would remain")
        self._keep = np.setdiff1d(np.arange(len(names)), drop)
        self.kept_names = tuple(names[i] for i in self._keep)
        self.dropped_names = tuple(names[i] for i in drop)
        box = env.observation_space
        assert isinstance(box, spaces.Box)  # _layout checked the env's spaces
        self.observation_space = spaces.Box(
            box.low[self._keep],
            box.high[self._keep],
            dtype=box.dtype,
        )

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """The observation without the dropped entries (a new array)."""
        return np.asarray(observation)[self._keep]


class FloorConstantObservations(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Zero the named entries while their magnitude is below a floor; keep the layout.

    Each listed entry reads exactly 0 while ``|value| < floor`` and passes unchanged otherwise (a
    dead band), so a normaliser sees a constant where the planar gait produces only noise, and
    a real out-of-plane excursion still shows. The shape, bounds and offsets of the observation
    stay those of the env, so :mod:`baselines` act through this wrapper.

    Args:
        env: one of the project's envs, before any wrapper that changes the observation.
        floors: entry name -> floor in the entry's unit (>= 0), see :func:`observation_indices`;
            by default :data:`PLANAR_GAIT_FLOORS` (q1 0.03 rad, q1' 0.2 rad/s, foot y error
            3 mm).
    """

    def __init__(self, env: gym.Env, floors: Mapping[str, float] = PLANAR_GAIT_FLOORS):
        if not isinstance(floors, Mapping) or not floors:
            raise ValueError(
                f"floors must be a non-empty mapping entry name -> floor, got {floors!r}"
            )
        gym.utils.RecordConstructorArgs.__init__(self, floors=dict(floors))
        gym.ObservationWrapper.__init__(self, env)
        floor = np.zeros(_shape(env.observation_space), dtype=np.float64)
        for entry, value in floors.items():
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"floor of {entry!r} must be a number, got {value!r}") from None
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"floor of {entry!r} must be finite and >= 0, got {value!r}")
            indices = observation_indices(env, [entry])
            floor[indices] = np.maximum(floor[indices], value)
        self._indices = np.flatnonzero(floor > 0)
        self._floor = floor[self._indices]

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """The observation with the listed entries inside their floor set to 0 (a new array)."""
        out = np.array(observation, copy=True)
        values = out[self._indices]
        out[self._indices] = np.where(np.abs(values) < self._floor, 0, values)
        return out


def observation_statistics(
    env_id: str = "hexapod_env:HexapodLeg-v1", seed: int = 0, **env_kwargs
) -> dict[str, dict[str, float]]:
    """Variance, mean and largest magnitude of each observation entry over one episode of the
    built-in controller (zero action in ``gains`` mode).

    Args:
        env_id: the env to measure.
        seed: the reset seed of the episode.
        **env_kwargs: passed to ``gymnasium.make``; ``control_mode`` must be ``"gains"`` or
            ``"residual"``, where zero action is the built-in controller.

    Returns:
        entry name (:func:`observation_names`) -> {"variance", "mean", "max_abs"}, over every
        observation of the episode, the reset's included.
    """
    mode = env_kwargs.setdefault("control_mode", "gains")
    if mode not in ("gains", "residual"):
        raise ValueError(
            f"control_mode {mode!r}: the built-in controller is zero action in 'gains' or "
            "'residual' only"
        )
    env = gym.make(env_id, **env_kwargs)
    try:
        obs, _ = env.reset(seed=seed)
        rows = [obs]
        zero = np.zeros(_shape(env.action_space), dtype=env.action_space.dtype)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, _ = env.step(zero)
            rows.append(obs)
        names = observation_names(env)
    finally:
        env.close()
    x = np.asarray(rows, dtype=np.float64)
    var, mean, peak = x.var(axis=0), x.mean(axis=0), np.abs(x).max(axis=0)
    return {
        name: {"variance": float(var[i]), "mean": float(mean[i]), "max_abs": float(peak[i])}
        for i, name in enumerate(names)
    }


def main(argv: list[str] | None = None) -> dict[str, dict[str, float]]:
    """Print :func:`observation_statistics` as a table (``python -m hexapod_env.wrappers``)."""
    parser = argparse.ArgumentParser(
        prog="python -m hexapod_env.wrappers",
        description="Variance of each observation entry over one episode of the built-in "
        "controller; entries below --threshold are marked.",
    )
    parser.add_argument("--env", default="hexapod_env:HexapodLeg-v1", help="env id")
    parser.add_argument("--seed", type=int, default=0, help="reset seed")
    parser.add_argument("--threshold", type=float, default=1e-6, help="variance to mark below")
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="env kwarg"
    )
    args = parser.parse_args(argv)
    kwargs: dict[str, Any] = dict(parse_env_kwarg(item, parser) for item in args.env_kwarg)
    check_seed(parser, "--seed", args.seed)
    try:  # a bad env id or kwarg is the user's: an argparse error, before the episode runs
        gym.make(args.env, **{"control_mode": "gains", **kwargs}).close()
    except (TypeError, ValueError, gym.error.Error) as exc:
        parser.error(f"--env {args.env} with --env-kwarg {kwargs}: {exc}")
    try:
        stats = observation_statistics(args.env, args.seed, **kwargs)
    except ValueError as exc:  # control_mode without the built-in controller
        parser.error(str(exc))
    print(f"{'entry':24s} {'variance':>10s} {'mean':>10s} {'max |x|':>10s}")
    for name, s in stats.items():
        mark = "  <- below threshold" if s["variance"] < args.threshold else ""
        print(f"{name:24s} {s['variance']:10.3g} {s['mean']:10.3g} {s['max_abs']:10.3g}{mark}")
    return stats


if __name__ == "__main__":
    main()
