"""What a ``--policy`` spec is: a baseline, ``builtin``, ``tuned:<file>`` or a kept model;
the policy it builds on an env, the control mode it acts in and the env kwargs it brings
(:mod:`hexapod_env.eval.evaluate`'s command line and every study that evaluates).

Shipped files by name, from any folder (:func:`resolve_policy_spec`): ``tuned:<name>`` is a
shipped tuned file (``tuned:dynamic-readme``; a path that exists wins), and ``model:<name>`` or
the bare ``<name>`` a kept model by its folder's name (``model:ppo_gains_s1``; a bare name that
is also an existing path is the path). Paths work as before: ``tuned:<file>`` and a model's
``.zip`` (the suffix optional)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hexapod_env.baselines import POLICIES, make_policy
from hexapod_env.baselines.models import (
    ModelError,
    find_kept_model,
    kept_model_names,
    load_trained_policy,
    run_metadata,
)
from hexapod_env.eval.protocol import BUILTIN
from hexapod_env.registration import ENTRY_POINTS

__all__ = [
    "BASELINE_MODE",
    "MODEL_PREFIX",
    "TUNED_CONTROLLER_KWARGS",
    "is_baseline",
    "load_policy",
    "load_tuned_spec",
    "policy_env_kwargs",
    "policy_mode",
    "resolve_policy_spec",
]

BASELINE_MODE = {
    "kinematic": "switch",
    "dynamic": "switch",
    "threshold": "switch",
    BUILTIN: "gains",
}


# a kept model by name: model:<folder name of baselines/trained>
MODEL_PREFIX = "model:"

# env kwargs that define a tuned controller: the command line may not change them
TUNED_CONTROLLER_KWARGS = ("control_mode", "variant", "law", "gain_range")


def is_baseline(spec: str) -> bool:
    return spec in POLICIES or spec == BUILTIN or spec.startswith("constant:")


def resolve_policy_spec(spec: str) -> str:
    """``spec`` with a shipped file's name replaced by its path: ``tuned:<name>`` ->
    ``tuned:<shipped file>``, ``model:<name>`` (or a bare kept model's name that is no existing
    path) -> the kept model's ``model.zip``. Anything else, and a name that names nothing (its
    loading then says what exists), is returned unchanged."""
    from hexapod_env.baselines.tuned import TunedBaselineError, find_tuned

    if is_baseline(spec):
        return spec
    if spec.startswith("tuned:"):
        try:
            return f"tuned:{find_tuned(spec.split(':', 1)[1])}" if spec != "tuned:" else spec
        except TunedBaselineError:
            return spec
    name = spec.removeprefix(MODEL_PREFIX)
    bare = name == spec
    if bare and (Path(spec).exists() or Path(spec).with_suffix(".zip").exists()):
        return spec
    if name in kept_model_names():
        return str(find_kept_model(name))
    return spec


def load_tuned_spec(spec: str):
    """The :class:`hexapod_env.baselines.tuned.TunedBaseline` of a ``tuned:<file>`` spec."""
    from hexapod_env.baselines.tuned import load_tuned

    path = resolve_policy_spec(spec).split(":", 1)[1]
    if not path:
        raise ValueError("--policy tuned:<file> needs the file of a tuned baseline")
    return load_tuned(path)


def load_policy(spec: str, env) -> object:
    """A baseline by name, ``builtin``, ``tuned:<file or name>``, or a model saved by
    :mod:`hexapod_env.train.train` by path (or a kept one by name), acting in ``env`` (a model is
    loaded without unpickling)."""
    spec = resolve_policy_spec(spec)
    if spec == BUILTIN:
        if env.unwrapped.control_mode not in ("gains", "residual"):
            raise ValueError(
                "builtin is the zero action of 'gains' / 'residual' mode, the env is in "
                f"{env.unwrapped.control_mode!r}"
            )
        return make_policy("paper", env)
    if spec.startswith("constant:"):
        _check_constant(spec, env)
        return make_policy(spec, env)
    if spec in POLICIES:
        return make_policy(spec, env)
    if spec.startswith("tuned:"):
        return load_tuned_spec(spec).policy(env)
    path = Path(spec)
    if not path.exists() and path.with_suffix(".zip").exists():
        path = path.with_suffix(".zip")
    if spec.startswith(MODEL_PREFIX):
        find_kept_model(spec.removeprefix(MODEL_PREFIX))  # a ModelError naming the kept ones
    if not path.is_file():
        raise ValueError(
            f"--policy {spec!r} is neither a baseline ({', '.join([*POLICIES, BUILTIN])}, "
            "constant:..., tuned:<file or name>), a model file nor a kept model "
            f"(model:<name>: {', '.join(kept_model_names())})"
        )
    return load_trained_policy(path, env)


def _check_constant(spec: str, env) -> None:
    try:
        values = np.array([float(v) for v in spec.split(":", 1)[1].split(",")])
    except ValueError:
        raise ValueError(f"constant policy needs numbers, got {spec!r}") from None
    low, high = env.action_space.low, env.action_space.high
    if values.size not in (1, low.size):
        raise ValueError(f"{spec!r}: give 1 or {low.size} values (the action has {low.size})")
    if not np.all(np.isfinite(values)) or np.any(values < low) or np.any(values > high):
        raise ValueError(
            f"{spec!r}: every value must lie in the action space's [{low.min():g}, "
            f"{high.max():g}] (values outside would be clipped)"
        )


def policy_mode(spec: str, explicit: str | None) -> str | None:
    """The control mode a policy acts in (None: the env's default)."""
    spec = resolve_policy_spec(spec)
    if spec == BUILTIN or spec.startswith("tuned:"):
        if explicit not in (None, "gains"):
            raise ValueError(f"--policy {spec} acts in 'gains' mode, --control-mode {explicit}")
        return "gains"
    if explicit is not None:
        return explicit
    if is_baseline(spec):
        return BASELINE_MODE.get(spec)
    mode = run_metadata(Path(spec)).get("env_kwargs", {}).get("control_mode")
    if mode is not None and not isinstance(mode, str):
        raise ModelError(f"the run.json of {spec}: control_mode must be a string, got {mode!r}")
    return mode


def policy_env_kwargs(spec: str, env_id: str, env_kwargs: dict, mode: str | None) -> dict:
    """The env kwargs a policy runs with: ``env_kwargs`` and its mode; a tuned baseline's file
    kwargs under them (see :mod:`hexapod_env.eval.evaluate`'s docstring for which wins)."""
    spec = resolve_policy_spec(spec)
    kwargs = dict(env_kwargs)
    if spec.startswith("tuned:"):
        tuned = load_tuned_spec(spec)
        # another version of the same env runs it (e.g. today's files under the current
        # version's reward); another env does not
        if ENTRY_POINTS.get(tuned.env_id) != ENTRY_POINTS.get(env_id):
            raise ValueError(f"{spec} was tuned on {tuned.env_id}, this evaluation runs {env_id}")
        file_kwargs = tuned.make_env_kwargs()
        for key in TUNED_CONTROLLER_KWARGS:
            if key in kwargs and key in file_kwargs and kwargs[key] != file_kwargs[key]:
                raise ValueError(
                    f"{spec} defines {key}={file_kwargs[key]!r}; the command line asks for "
                    f"{kwargs[key]!r}: a tuned controller runs with its own {key}"
                )
        kwargs = {**file_kwargs, **kwargs}
    return kwargs | ({"control_mode": mode} if mode else {})
