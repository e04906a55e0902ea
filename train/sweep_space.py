"""The search space of a sweep file as YAML spells it (see :mod:`hexapod_env.train.sweep_file`).

A node of the space is a constant, a mapping of nodes, or one of Ray Tune's samplers spelled as
a one-key mapping (``{loguniform: [1e-4, 1e-3]}``, ``{grid_search: [...]}``, ...: the names in
:data:`SAMPLERS`). This module says what each sampler needs (:func:`check_sampler`), which values
a node can take, so that they can be checked before any trial (:func:`candidates`), and turns a
space into Tune's param space (:func:`to_tune_space`, which imports Ray when it is called).
Both the file's checks and the Ray Tune driver :mod:`hexapod_env.train.sweep` read the space through
it.
"""

from __future__ import annotations

import copy
import math

__all__ = [
    "SAMPLERS",
    "SweepError",
    "as_number",
    "candidates",
    "check_sampler",
    "sampler_args",
    "sampler_name",
    "samplers_in",
    "to_tune_space",
]


SAMPLERS = (
    "grid_search",
    "choice",
    "uniform",
    "loguniform",
    "quniform",
    "qloguniform",
    "randint",
    "qrandint",
    "lograndint",
    "randn",
)
_N_ARGS = {
    "uniform": 2,
    "loguniform": 2,
    "quniform": 3,
    "qloguniform": 3,
    "randint": 2,
    "qrandint": 3,
    "lograndint": 2,
    "randn": 2,
}


class SweepError(ValueError):
    """A sweep file or command that cannot run as asked (the message says what is allowed)."""


def sampler_name(node) -> str | None:
    """The sampler name if ``node`` is a one-key ``{sampler: args}`` mapping, else None."""
    if isinstance(node, dict) and len(node) == 1:
        (key,) = node
        if key in SAMPLERS:
            return key
    return None


def as_number(value, where: str) -> float:
    # YAML 1.1 reads 1e-4 (no dot) as a string: accept it as the number it means
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SweepError(f"{where}: expected a number, got {value!r}")
    return value


def check_sampler(node: dict, where: str) -> None:
    kind = sampler_name(node)
    args = node[kind]
    if kind in ("grid_search", "choice"):
        if not isinstance(args, list) or not args:
            raise SweepError(f"{where}: {kind} needs a non-empty list of values, got {args!r}")
        return
    n = _N_ARGS[kind]
    if not isinstance(args, list) or len(args) != n:
        raise SweepError(f"{where}: {kind} needs a list of {n} numbers, got {args!r}")
    values = [as_number(a, where) for a in args]
    if kind != "randn" and not values[0] < values[1]:
        raise SweepError(f"{where}: {kind} needs lower < upper, got {args!r}")
    if kind.startswith(("log", "qlog")) and values[0] <= 0:
        raise SweepError(f"{where}: {kind} needs a positive lower bound, got {args!r}")
    if kind == "randn" and values[1] <= 0:
        raise SweepError(f"{where}: randn needs a positive sd, got {args!r}")


def sampler_args(node: dict) -> list:
    kind = sampler_name(node)
    args = node[kind]
    if kind in ("grid_search", "choice"):
        return list(args)
    values = [as_number(a, kind) for a in args]
    if kind in ("randint", "qrandint", "lograndint"):
        values = [int(v) for v in values]
    return values


def to_tune_space(node):
    """A YAML space (constants and one-key sampler mappings, nested) as Tune's param space."""
    kind = sampler_name(node)
    if kind is not None:
        return _tune_sampler(kind, sampler_args(node))
    if isinstance(node, dict):
        return {k: to_tune_space(v) for k, v in node.items()}
    return copy.deepcopy(node)


def _tune_sampler(kind: str, args: list):
    from ray import tune

    if kind in ("grid_search", "choice"):
        return getattr(tune, kind)(args)
    return getattr(tune, kind)(*args)


def samplers_in(node, path: str = ""):
    """(path, sampler node) for every sampler in a YAML space."""
    if sampler_name(node) is not None:
        yield path, node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield from samplers_in(v, f"{path}.{k}" if path else str(k))


def candidates(node) -> list:
    """Values a space node can take, for checking before any trial: a constant, every
    ``grid_search`` / ``choice`` value, a numeric sampler's bounds (``randn``: its mean)."""
    kind = sampler_name(node)
    if kind is None:
        return [node]
    args = sampler_args(node)
    if kind in ("grid_search", "choice"):
        return args
    if kind == "randn":
        return [args[0]]
    if kind in ("randint", "qrandint"):
        return [args[0], args[1] - 1]  # upper bound exclusive
    return args[:2]
