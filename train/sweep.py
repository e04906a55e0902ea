"""Sweeps on Ray Tune: many seeds, scenarios, hyperparameters and gain searches from one YAML.

    python -m train.sweep --config train/sweeps/smoke.yaml --out runs/smoke
    python -m train.sweep --config train/sweeps/smoke.yaml --out runs/smoke --resume
    python -m train.sweep --config train/sweeps/ppo_seeds.yaml --out runs/ppo_seeds --address auto

A sweep file (``train/sweeps/*.yaml``, see ``docs/sweeps.md``) names a trainable and a search
space:

* ``trainable: train`` -- each trial is one :func:`train.train.train` run (same configs, same
  held-out evaluation beside the built-in controller), reported to Tune at every evaluation with
  a complete checkpoint; space keys ``env_id``, ``control_mode``, ``algo``, ``seed``,
  ``timesteps``, ``eval_freq``, ``eval_episodes``, ``n_envs``, ``env_kwargs``,
  ``hyperparameters`` (merged over ``train/configs/<env>_<mode>_<algo>.yaml``).
* ``trainable: gains`` -- black-box tuning of the fixed controller: the 9 gain factors (default:
  each log-uniform over [1 / gain_range, gain_range]) and any env kwargs, scored on
  ``train_seeds`` with :func:`eval.scoring.score_gain_factors`; the best is re-scored on
  ``validation_seeds`` and written with :func:`baselines.tuned.save_tuned` to
  ``<out>/tuned/<name>.yaml`` (``eval.evaluate --policy tuned:<file>`` runs it).

Values in the space are constants or Tune's samplers spelled as one-key mappings:
``{grid_search: [...]}``, ``{choice: [...]}``, ``{uniform: [lo, hi]}``,
``{loguniform: [lo, hi]}``, ``{quniform: [lo, hi, q]}``, ``{qloguniform: [lo, hi, q]}``,
``{randint: [lo, hi]}``, ``{qrandint: [lo, hi, q]}``, ``{lograndint: [lo, hi]}``,
``{randn: [mean, sd]}``. ``search.algorithm`` is ``grid`` / ``random`` (Tune's
``BasicVariantGenerator``), ``tpe`` or ``cmaes`` (Optuna's samplers through Tune's
``OptunaSearch``); ``scheduler: {type: asha, ...}`` adds Tune's ``ASHAScheduler``.

The whole file is checked before Ray starts: unknown keys, an empty search space, unknown
algorithms, control modes, hyperparameters or env kwargs (every candidate env is constructed
once) are a :class:`SweepError` that says what is allowed.

``--out`` holds ``sweep.yaml`` (the file as run), ``tune/`` (Ray Tune's experiment: results,
checkpoints, state for ``--resume``), ``trials/<trial id>/`` (each trial's ``trial.json``,
``starts.jsonl`` and, for ``train``, its :mod:`train.train` run folder ``run/``), and at the end
``tuned/<name>.yaml`` (gains) or ``aggregate/`` (train: :mod:`eval.aggregate`).
"""

from __future__ import annotations

import argparse
import copy
import importlib
import inspect
import math
import os
import shlex
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

__all__ = [
    "SAMPLERS",
    "SEARCH_ALGORITHMS",
    "TRAINABLES",
    "Sweep",
    "SweepError",
    "load_sweep",
    "main",
    "run_sweep",
    "to_tune_space",
]

TRAINABLES = ("train", "gains")
SEARCH_ALGORITHMS = ("grid", "random", "tpe", "cmaes")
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
TOP_KEYS = {
    "name": "label of the sweep (default: the file's stem)",
    "description": "free text",
    "trainable": f"one of {TRAINABLES}",
    "metric": "the flattened metric Tune optimises (default: return)",
    "mode": "max or min (default: max)",
    "num_samples": "trials (random / tpe / cmaes) or repeats of the grid (default 1)",
    "max_concurrent": "trials at once (default: as many as the CPUs allow)",
    "cpus_per_trial": "CPUs each trial declares (default 1; >= n_envs)",
    "max_failures": "restarts of a failed trial from its last checkpoint (default 2)",
    "checkpoints_to_keep": "Tune checkpoints kept per trial (default 2)",
    "search": "{algorithm: grid|random|tpe|cmaes, seed: int}",
    "scheduler": "null or {type: asha, grace_period, reduction_factor, max_t}",
    "space": "the search space",
    "train_seeds": "gains: episode seeds each trial is scored on",
    "validation_seeds": "gains: episode seeds the best trial is re-scored on",
    "aggregate": "train: {episodes, seed, model, tuned} for eval.aggregate at the end",
}
TRAIN_SPACE = (
    "env_id",
    "control_mode",
    "algo",
    "seed",
    "timesteps",
    "eval_freq",
    "eval_episodes",
    "n_envs",
    "env_kwargs",
    "hyperparameters",
)
GAINS_SPACE = ("env_id", "env_kwargs", "gain_factors")
AGGREGATE_KEYS = ("episodes", "seed", "model", "tuned", "reps", "task_bootstrap")
DEFAULT_ENV = "HexapodLeg-v1"
DEFAULT_GAIN_RANGE = 4.0  # the envs' default gain_range
EXPERIMENT = "tune"  # Ray Tune's experiment folder inside --out


class SweepError(ValueError):
    """A sweep file or command that cannot run as asked (the message says what is allowed)."""


@dataclass
class Sweep:
    """A checked sweep file (see the module docstring for the keys)."""

    name: str
    trainable: str
    space: dict
    metric: str = "return"
    mode: str = "max"
    num_samples: int = 1
    max_concurrent: int | None = None
    cpus_per_trial: float = 1
    max_failures: int = 2
    checkpoints_to_keep: int = 2
    search: dict = field(default_factory=lambda: {"algorithm": "grid"})
    scheduler: dict | None = None
    train_seeds: list[int] = field(default_factory=list)
    validation_seeds: list[int] = field(default_factory=list)
    aggregate: dict = field(default_factory=dict)
    description: str = ""
    source: str = ""

    def to_dict(self) -> dict:
        """The sweep as the YAML mapping it was read from (``source`` left out)."""
        out = {
            "name": self.name,
            "description": self.description,
            "trainable": self.trainable,
            "metric": self.metric,
            "mode": self.mode,
            "num_samples": self.num_samples,
            "max_concurrent": self.max_concurrent,
            "cpus_per_trial": self.cpus_per_trial,
            "max_failures": self.max_failures,
            "checkpoints_to_keep": self.checkpoints_to_keep,
            "search": self.search,
            "scheduler": self.scheduler,
            "space": self.space,
        }
        if self.trainable == "gains":
            out["train_seeds"] = self.train_seeds
            out["validation_seeds"] = self.validation_seeds
        else:
            out["aggregate"] = self.aggregate
        return out


# --- the search space spelled in YAML -------------------------------------------------------------
def _sampler(node) -> str | None:
    """The sampler name if ``node`` is a one-key ``{sampler: args}`` mapping, else None."""
    if isinstance(node, dict) and len(node) == 1:
        (key,) = node
        if key in SAMPLERS:
            return key
    return None


def _number(value, where: str) -> float:
    # YAML 1.1 reads 1e-4 (no dot) as a string: accept it as the number it means
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SweepError(f"{where}: expected a number, got {value!r}")
    return value


def _check_sampler(node: dict, where: str) -> None:
    kind = _sampler(node)
    args = node[kind]
    if kind in ("grid_search", "choice"):
        if not isinstance(args, list) or not args:
            raise SweepError(f"{where}: {kind} needs a non-empty list of values, got {args!r}")
        return
    n = _N_ARGS[kind]
    if not isinstance(args, list) or len(args) != n:
        raise SweepError(f"{where}: {kind} needs a list of {n} numbers, got {args!r}")
    values = [_number(a, where) for a in args]
    if kind != "randn" and not values[0] < values[1]:
        raise SweepError(f"{where}: {kind} needs lower < upper, got {args!r}")
    if kind.startswith(("log", "qlog")) and values[0] <= 0:
        raise SweepError(f"{where}: {kind} needs a positive lower bound, got {args!r}")
    if kind == "randn" and values[1] <= 0:
        raise SweepError(f"{where}: randn needs a positive sd, got {args!r}")


def _sampler_args(node: dict) -> list:
    kind = _sampler(node)
    args = node[kind]
    if kind in ("grid_search", "choice"):
        return list(args)
    values = [_number(a, kind) for a in args]
    if kind in ("randint", "qrandint", "lograndint"):
        values = [int(v) for v in values]
    return values


def to_tune_space(node):
    """A YAML space (constants and one-key sampler mappings, nested) as Tune's param space."""
    kind = _sampler(node)
    if kind is not None:
        return _tune_sampler(kind, _sampler_args(node))
    if isinstance(node, dict):
        return {k: to_tune_space(v) for k, v in node.items()}
    return copy.deepcopy(node)


def _tune_sampler(kind: str, args: list):
    from ray import tune

    if kind in ("grid_search", "choice"):
        return getattr(tune, kind)(args)
    return getattr(tune, kind)(*args)


def _walk(node, path: str = ""):
    """(path, sampler node) for every sampler in a YAML space."""
    if _sampler(node) is not None:
        yield path, node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, f"{path}.{k}" if path else str(k))


def candidates(node) -> list:
    """Values a space node can take, for checking before any trial: a constant, every
    ``grid_search`` / ``choice`` value, a numeric sampler's bounds (``randn``: its mean)."""
    kind = _sampler(node)
    if kind is None:
        return [node]
    args = _sampler_args(node)
    if kind in ("grid_search", "choice"):
        return args
    if kind == "randn":
        return [args[0]]
    if kind in ("randint", "qrandint"):
        return [args[0], args[1] - 1]  # upper bound exclusive
    return args[:2]


# --- loading and checking a sweep file ------------------------------------------------------------
def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file (everything that can be checked without Ray).

    Raises :class:`SweepError` for a missing or malformed file, unknown keys, an empty search
    space, an unknown trainable, search algorithm, scheduler, algorithm, control mode,
    hyperparameter or env kwarg, or env kwargs the env rejects.
    """
    path = Path(path)
    if not path.is_file():
        shipped = sorted(p.name for p in (Path(__file__).parent / "sweeps").glob("*.yaml"))
        raise SweepError(f"no sweep file {path}; the shipped ones are {shipped} in train/sweeps")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise SweepError(f"{path} is not valid YAML: {exc}") from None
    try:
        return parse_sweep(data, default_name=path.stem, source=str(path))
    except SweepError as exc:
        raise SweepError(f"{path}: {exc}") from None


def parse_sweep(data, default_name: str = "sweep", source: str = "") -> Sweep:
    """Check a sweep mapping (the parsed YAML) and return it as a :class:`Sweep`."""
    if not isinstance(data, dict):
        raise SweepError(f"a sweep file holds a mapping with keys {sorted(TOP_KEYS)}")
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        allowed = "\n".join(f"  {k}: {v}" for k, v in TOP_KEYS.items())
        raise SweepError(f"unknown keys {unknown}; a sweep file may hold:\n{allowed}")
    trainable = data.get("trainable", "train")
    if trainable not in TRAINABLES:
        raise SweepError(f"trainable must be one of {TRAINABLES}, got {trainable!r}")
    space = data.get("space")
    if not space:
        raise SweepError(
            "empty search space: 'space' must map "
            f"{list(TRAIN_SPACE if trainable == 'train' else GAINS_SPACE)} to values or samplers"
        )
    if not isinstance(space, dict):
        raise SweepError(f"space must be a mapping, got {space!r}")
    sweep = Sweep(
        name=str(data.get("name") or default_name),
        trainable=trainable,
        space=copy.deepcopy(space),
        description=str(data.get("description") or ""),
        source=source,
    )
    sweep.metric = data.get("metric", "return")
    if not isinstance(sweep.metric, str) or not sweep.metric:
        raise SweepError(f"metric must be a metric name such as 'return', got {sweep.metric!r}")
    sweep.mode = data.get("mode", "max")
    if sweep.mode not in ("max", "min"):
        raise SweepError(f"mode must be 'max' or 'min', got {sweep.mode!r}")
    sweep.num_samples = _positive_int(data, "num_samples", 1)
    sweep.max_concurrent = _positive_int(data, "max_concurrent", None)
    sweep.max_failures = _positive_int(data, "max_failures", 2, minimum=0)
    sweep.checkpoints_to_keep = _positive_int(data, "checkpoints_to_keep", 2)
    cpus = data.get("cpus_per_trial", 1)
    if isinstance(cpus, bool) or not isinstance(cpus, (int, float)) or cpus <= 0:
        raise SweepError(f"cpus_per_trial must be a positive number, got {cpus!r}")
    sweep.cpus_per_trial = cpus
    default_search = {"algorithm": "grid" if trainable == "train" else "random"}
    sweep.search = _check_search(data.get("search") or default_search)
    sweep.scheduler = _check_scheduler(data.get("scheduler"), trainable)
    for where, node in _walk(space):
        _check_sampler(node, f"space.{where}")
    if trainable == "train":
        _check_train_space(sweep)
        agg = data.get("aggregate") or {}
        if not isinstance(agg, dict) or set(agg) - set(AGGREGATE_KEYS):
            raise SweepError(f"aggregate must be a mapping with keys from {list(AGGREGATE_KEYS)}")
        sweep.aggregate = agg
        for key in ("train_seeds", "validation_seeds"):
            if key in data:
                raise SweepError(f"{key} belongs to trainable 'gains', not 'train'")
    else:
        if "aggregate" in data:
            raise SweepError("aggregate belongs to trainable 'train', not 'gains'")
        sweep.train_seeds = _seeds(data, "train_seeds")
        sweep.validation_seeds = _seeds(data, "validation_seeds")
        overlap = sorted(set(sweep.train_seeds) & set(sweep.validation_seeds))
        if overlap:
            raise SweepError(f"train_seeds and validation_seeds share seeds {overlap}")
        _check_gains_space(sweep)
    if sweep.search["algorithm"] in ("tpe", "cmaes"):
        for where, node in _walk(sweep.space):
            if _sampler(node) == "grid_search":
                raise SweepError(
                    f"space.{where}: grid_search cannot be combined with the Optuna sampler "
                    f"{sweep.search['algorithm']!r}; use choice, or search.algorithm grid / random"
                )
            if _sampler(node) == "choice" and any(
                not isinstance(v, (str, int, float, bool, type(None))) for v in node["choice"]
            ):
                raise SweepError(
                    f"space.{where}: Optuna's choices must be plain values (str, number, bool, "
                    "null), not mappings or lists"
                )
    if sweep.search["algorithm"] == "grid":
        randoms = [w for w, n in _walk(sweep.space) if _sampler(n) != "grid_search"]
        if randoms:
            raise SweepError(
                f"search.algorithm 'grid' takes grid_search and constants only; {randoms} are "
                "random samplers: use search.algorithm random (grid and random mix), tpe or cmaes"
            )
    _check_envs(sweep)
    return sweep


def _positive_int(data: dict, key: str, default, minimum: int = 1):
    value = data.get(key, default)
    if value is None and default is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise SweepError(f"{key} must be an integer >= {minimum}, got {value!r}")
    return value


def _seeds(data: dict, key: str) -> list[int]:
    seeds = data.get(key)
    if isinstance(seeds, dict) and set(seeds) == {"start", "count"}:
        seeds = list(range(int(seeds["start"]), int(seeds["start"]) + int(seeds["count"])))
    if (
        not isinstance(seeds, list)
        or not seeds
        or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)
    ):
        raise SweepError(
            f"{key} must be a non-empty list of integer seeds or {{start: int, count: int}}, "
            f"got {seeds!r}"
        )
    return seeds


def _check_search(search) -> dict:
    if not isinstance(search, dict) or set(search) - {"algorithm", "seed"}:
        raise SweepError(f"search must be a mapping {{algorithm: {SEARCH_ALGORITHMS}, seed: int}}")
    algorithm = search.get("algorithm", "grid")
    if algorithm not in SEARCH_ALGORITHMS:
        raise SweepError(f"search.algorithm must be one of {SEARCH_ALGORITHMS}, got {algorithm!r}")
    seed = search.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise SweepError(f"search.seed must be an integer, got {seed!r}")
    return {"algorithm": algorithm, "seed": seed}


def _check_scheduler(scheduler, trainable: str) -> dict | None:
    if scheduler is None:
        return None
    allowed = {"type", "grace_period", "reduction_factor", "max_t", "brackets"}
    if not isinstance(scheduler, dict) or scheduler.get("type") != "asha":
        raise SweepError(f"scheduler must be null or {{type: asha, ...}}, got {scheduler!r}")
    if set(scheduler) - allowed:
        raise SweepError(f"scheduler keys must be from {sorted(allowed)}, got {sorted(scheduler)}")
    if trainable != "train":
        raise SweepError(
            "scheduler (ASHA early stopping) needs trainable 'train': gains trials report once"
        )
    for key in ("grace_period", "max_t", "brackets"):
        if key in scheduler:
            _positive_int(scheduler, key, None)
    if "reduction_factor" in scheduler and not _number(scheduler["reduction_factor"], "x") > 1:
        raise SweepError("scheduler.reduction_factor must be > 1")
    return dict(scheduler)


def _check_train_space(sweep: Sweep) -> None:
    from baselines.models import ALGORITHMS, NON_ALGORITHM_KEYS
    from hexapod_env.envs import CONTROL_MODES
    from train.train import TRAIN_KEYS, TrainingError, load_config

    space = sweep.space
    unknown = sorted(set(space) - set(TRAIN_SPACE))
    if unknown:
        raise SweepError(
            f"space: unknown keys {unknown} for trainable 'train'; allowed {list(TRAIN_SPACE)}"
        )
    if "timesteps" not in space:
        raise SweepError("space.timesteps is required for trainable 'train'")
    space.setdefault("env_id", DEFAULT_ENV)
    space.setdefault("control_mode", "gains")
    space.setdefault("algo", "ppo")
    space.setdefault("seed", 0)
    _check_env_ids(space)
    for key in ("timesteps", "eval_freq", "eval_episodes", "n_envs", "seed"):
        for value in candidates(space.get(key, 1)):
            if isinstance(value, bool) or not isinstance(value, int) or value < (key != "seed"):
                raise SweepError(f"space.{key} must be integers >= 1, got {value!r}")
    algos = candidates(space["algo"])
    for algo in algos:
        if algo not in ALGORITHMS:
            raise SweepError(
                f"space.algo: unknown algorithm {algo!r}; allowed {sorted(ALGORITHMS)}"
            )
    for mode in candidates(space["control_mode"]):
        if mode not in CONTROL_MODES:
            raise SweepError(f"space.control_mode: unknown mode {mode!r}; allowed {CONTROL_MODES}")
    hyper = space.get("hyperparameters") or {}
    if not isinstance(hyper, dict) or _sampler(hyper) is not None:
        raise SweepError("space.hyperparameters must map hyperparameter names to values/samplers")
    for algo in algos:
        accepted = set(inspect.signature(ALGORITHMS[algo].__init__).parameters) - {
            "self",
            "env",
            "policy_kwargs",
        }
        accepted |= set(NON_ALGORITHM_KEYS) | set(TRAIN_KEYS)
        bad = sorted(set(hyper) - accepted)
        if bad:
            raise SweepError(
                f"space.hyperparameters: {bad} are not hyperparameters of {algo}; allowed "
                f"{sorted(accepted)}"
            )
    for env_id in candidates(space["env_id"]):
        for mode in candidates(space["control_mode"]):
            for algo in algos:
                try:
                    load_config(env_id, mode, algo)
                except TrainingError as exc:
                    raise SweepError(
                        f"space: no training config for {env_id}/{mode}/{algo}: {exc}"
                    ) from None
    cpus_needed = max(candidates(space.get("n_envs", 1)))
    if cpus_needed > sweep.cpus_per_trial:
        raise SweepError(
            f"space.n_envs reaches {cpus_needed} worker processes but cpus_per_trial is "
            f"{sweep.cpus_per_trial}: declare cpus_per_trial >= n_envs"
        )


def _check_gains_space(sweep: Sweep) -> None:
    from hexapod_env.controllers import GAIN_NAMES

    space = sweep.space
    unknown = sorted(set(space) - set(GAINS_SPACE))
    if unknown:
        raise SweepError(
            f"space: unknown keys {unknown} for trainable 'gains'; allowed {list(GAINS_SPACE)}"
        )
    space.setdefault("env_id", DEFAULT_ENV)
    _check_env_ids(space)
    env_kwargs = space.setdefault("env_kwargs", {})
    if not isinstance(env_kwargs, dict) or _sampler(env_kwargs) is not None:
        raise SweepError("gains: space.env_kwargs must map env kwargs to values or samplers")
    mode = env_kwargs.get("control_mode", "gains")
    if mode != "gains":
        raise SweepError(f"gains: the controller acts in control_mode 'gains', got {mode!r}")
    gain_range = env_kwargs.get("gain_range", DEFAULT_GAIN_RANGE)
    if _sampler(gain_range) is not None:
        raise SweepError(
            "gains: env_kwargs.gain_range must be a constant (it sets the factors' "
            "range); search the factors instead"
        )
    gain_range = _number(gain_range, "env_kwargs.gain_range")
    if gain_range <= 1:
        raise SweepError(f"gains: env_kwargs.gain_range must be > 1, got {gain_range}")
    factors = space.get("gain_factors", "auto")
    if factors == "auto" or factors is None:
        factors = {}
    if not isinstance(factors, dict) or _sampler(factors) is not None:
        raise SweepError(
            "gains: space.gain_factors must be 'auto' or map gain names to values or samplers; "
            f"names {list(GAIN_NAMES)}"
        )
    bad = sorted(set(factors) - set(GAIN_NAMES))
    if bad:
        raise SweepError(f"gains: unknown gain names {bad}; allowed {list(GAIN_NAMES)}")
    full = {}
    for name in GAIN_NAMES:
        node = factors.get(name, {"loguniform": [1.0 / gain_range, gain_range]})
        if _sampler(node) is not None:
            _check_sampler(node, f"space.gain_factors.{name}")
        for value in candidates(node):
            value = _number(value, f"space.gain_factors.{name}")
            if not (1.0 / gain_range - 1e-12 <= value <= gain_range + 1e-12):
                raise SweepError(
                    f"space.gain_factors.{name}: {value} lies outside [1/{gain_range}, "
                    f"{gain_range}], which the gains action reaches; raise env_kwargs.gain_range"
                )
        full[name] = node
    space["gain_factors"] = full
    if not any(_walk(space)):
        raise SweepError("empty search space: every gain factor and env kwarg is a constant")


def _check_env_ids(space: dict) -> None:
    import hexapod_env

    for env_id in candidates(space["env_id"]):
        if env_id not in hexapod_env.ENV_IDS:
            raise SweepError(
                f"space.env_id: unknown env id {env_id!r}; the project's envs are "
                f"{list(hexapod_env.ENV_IDS)}"
            )


def _env_class(env_id: str):
    import gymnasium as gym

    import hexapod_env  # registers the envs

    try:
        spec = gym.spec(env_id)
    except Exception:
        raise SweepError(
            f"unknown env id {env_id!r}; registered: {list(hexapod_env.ENV_IDS)}"
        ) from None
    entry = spec.entry_point
    if callable(entry):
        return entry
    module, _, name = entry.partition(":")
    return getattr(importlib.import_module(module), name)


def env_kwarg_names(env_id: str) -> list[str]:
    """The keyword arguments ``env_id``'s constructor names."""
    params = inspect.signature(_env_class(env_id).__init__).parameters
    return [
        p.name
        for p in params.values()
        if p.name != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)
    ]


def _env_options(sweep: Sweep) -> tuple[list, list[tuple[str, list]]]:
    """Env ids and (kwarg, candidate values) of the space, control_mode included."""
    space = sweep.space
    env_kwargs = space.get("env_kwargs") or {}
    options: list[tuple[str, list]] = []
    scenarios = candidates(env_kwargs) if _sampler(env_kwargs) is not None else [env_kwargs]
    for scenario in scenarios:
        if not isinstance(scenario, dict):
            raise SweepError(f"space.env_kwargs must be mappings of env kwargs, got {scenario!r}")
        for where, node in _walk(scenario):
            _check_sampler(node, f"space.env_kwargs.{where}")
    if len(scenarios) > 1:
        options.append(("__scenario__", scenarios))
    else:
        for key, node in scenarios[0].items():
            options.append((key, candidates(node)))
    if sweep.trainable == "train":
        options.append(("control_mode", candidates(space["control_mode"])))
    return candidates(space["env_id"]), options


def _check_envs(sweep: Sweep) -> None:
    """Construct every candidate env once (one option changed at a time) before any trial."""
    import gymnasium as gym

    env_ids, options = _env_options(sweep)
    for env_id in env_ids:
        names = env_kwarg_names(env_id)
        base = {}
        for key, values in options:
            if key == "__scenario__":
                for scenario in values:
                    for k in scenario:
                        _check_name(k, names, env_id)
                base.update({k: candidates(v)[0] for k, v in values[0].items()})
            else:
                _check_name(key, names, env_id)
                base[key] = values[0]
        if sweep.trainable == "gains":
            base["control_mode"] = "gains"
        trials = [base]
        for key, values in options:
            for value in values[1:]:
                if key == "__scenario__":
                    trials.append(base | {k: candidates(v)[0] for k, v in value.items()})
                else:
                    trials.append(base | {key: value})
        for kwargs in trials:
            try:
                env = gym.make(env_id, **kwargs)
            except Exception as exc:
                raise SweepError(f"{env_id} rejects env kwargs {kwargs}: {exc}") from None
            env.close()


def _check_name(key: str, names: list[str], env_id: str) -> None:
    if key not in names:
        raise SweepError(f"env kwarg {key!r} is not accepted by {env_id}; it accepts {names}")


# --- running --------------------------------------------------------------------------------------
def _search_alg(sweep: Sweep):
    algorithm, seed = sweep.search["algorithm"], sweep.search.get("seed")
    if algorithm in ("grid", "random"):
        from ray.tune.search.basic_variant import BasicVariantGenerator

        # Tune applies max_concurrent_trials to a Searcher only, not to a generator passed in
        return BasicVariantGenerator(random_state=seed, max_concurrent=sweep.max_concurrent or 0)
    import optuna
    from ray.tune.search.optuna import OptunaSearch

    if algorithm == "tpe":
        sampler = optuna.samplers.TPESampler(seed=seed)
    else:
        sampler = optuna.samplers.CmaEsSampler(seed=seed)
    return OptunaSearch(sampler=sampler)


def _scheduler(sweep: Sweep):
    if sweep.scheduler is None:
        return None
    from ray.tune.schedulers import ASHAScheduler

    kwargs = {k: v for k, v in sweep.scheduler.items() if k != "type"}
    kwargs.setdefault("max_t", max(candidates(sweep.space["timesteps"])))
    kwargs.setdefault("grace_period", max(1, kwargs["max_t"] // 4))
    return ASHAScheduler(time_attr="timesteps", **kwargs)


def _trainable(sweep: Sweep, out: Path):
    from ray import tune

    from train import trainables

    if sweep.trainable == "train":
        fn = tune.with_parameters(trainables.train_trial, out=str(out))
    else:
        fn = tune.with_parameters(
            trainables.gains_trial, out=str(out), train_seeds=list(sweep.train_seeds)
        )
    return tune.with_resources(fn, {"cpu": sweep.cpus_per_trial})


def _init_ray(address: str | None) -> bool:
    """Start a local Ray runtime (loopback, usage stats off: :mod:`train.ray_runtime`) or attach
    to ``address``; True if this call did."""
    from train.ray_runtime import start_ray

    return start_ray(address)


def run_sweep(
    config: str | Path | None,
    out: str | Path,
    address: str | None = None,
    num_samples: int | None = None,
    max_concurrent: int | None = None,
    resume: bool = False,
    aggregate: bool = True,
    command: str | None = None,
):
    """Run (or with ``resume`` continue) a sweep; returns Tune's ``ResultGrid``.

    Args:
        config: the sweep file (with ``resume`` optional: the copy in ``out`` is used).
        out: the sweep folder; its absolute path is Ray's ``storage_path``.
        address: a running Ray cluster (``"auto"`` or ``host:port``); None starts a local one
            on 127.0.0.1 with Ray's usage stats off (:mod:`train.ray_runtime`; an explicit
            ``RAY_USAGE_STATS_ENABLED=1`` turns them back on). Attaching changes nothing.
        num_samples, max_concurrent: override the file's values.
        resume: continue the sweep in ``out`` with ``Tuner.restore``: finished trials are kept,
            unfinished and errored ones continue from their last checkpoint.
        aggregate: for ``train`` sweeps, run :mod:`eval.aggregate` at the end.
        command: the command line recorded as provenance of a tuned-baseline file.
    """
    from train.ray_runtime import local_runtime_environment

    local_runtime_environment(address)  # before the first import of Ray (it reads it then)
    out = Path(out).resolve()
    saved = out / "sweep.yaml"
    experiment = out / EXPERIMENT
    if resume:
        if not saved.exists():
            raise SweepError(f"--resume: {out} holds no sweep (no sweep.yaml)")
        sweep = parse_sweep(yaml.safe_load(saved.read_text()), source=str(saved))
        if config is not None:
            asked = load_sweep(config)
            if asked.to_dict() != sweep.to_dict():
                raise SweepError(
                    f"--resume: {config} differs from the sweep in {saved}; resume without "
                    "--config or with the same file, or use another --out"
                )
    else:
        if config is None:
            raise SweepError("--config is required (unless --resume)")
        sweep = load_sweep(config)
        if experiment.exists() or saved.exists():
            raise SweepError(f"{out} already holds a sweep; pass --resume or choose another --out")
    if num_samples is not None:
        sweep.num_samples = num_samples
    if max_concurrent is not None:
        sweep.max_concurrent = max_concurrent
    if not resume:
        out.mkdir(parents=True, exist_ok=True)
        saved.write_text(yaml.safe_dump(sweep.to_dict(), sort_keys=False))
    from ray import tune

    started = _init_ray(address)
    try:
        trainable = _trainable(sweep, out)
        if resume:
            if not tune.Tuner.can_restore(str(experiment)):
                raise SweepError(f"--resume: no Tune experiment state in {experiment}")
            tuner = tune.Tuner.restore(
                str(experiment), trainable, resume_unfinished=True, resume_errored=True
            )
        else:
            tuner = tune.Tuner(
                trainable,
                param_space=to_tune_space(sweep.space),
                tune_config=tune.TuneConfig(
                    metric=sweep.metric,
                    mode=sweep.mode,
                    search_alg=_search_alg(sweep),
                    scheduler=_scheduler(sweep),
                    num_samples=sweep.num_samples,
                    max_concurrent_trials=sweep.max_concurrent,
                ),
                run_config=tune.RunConfig(
                    name=EXPERIMENT,
                    storage_path=str(out),
                    failure_config=tune.FailureConfig(max_failures=sweep.max_failures),
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=sweep.checkpoints_to_keep),
                    verbose=1,
                ),
            )
        results = tuner.fit()
    finally:
        if started:
            import ray

            ray.shutdown()
    errors = [r.error for r in results if r.error is not None]
    if errors:
        print(f"{len(errors)} of {len(results)} trials failed: {errors[0]}", file=sys.stderr)
    if sweep.trainable == "gains":
        write_tuned(sweep, results, out, command)
    elif aggregate and not errors:
        from eval.aggregate import aggregate_sweep

        agg = sweep.aggregate
        aggregate_sweep(
            out,
            episodes=int(agg.get("episodes", 20)),
            seed=int(agg.get("seed", 20_000)),
            model=agg.get("model", "best"),
            tuned=agg.get("tuned"),
            reps=int(agg.get("reps", 2000)),
            task_bootstrap=bool(agg.get("task_bootstrap", False)),
        )
    return results


def write_tuned(sweep: Sweep, results, out: Path, command: str | None = None) -> Path:
    """Re-score the best gains trial on the validation seeds and write ``tuned/<name>.yaml``."""
    from baselines.tuned import TunedBaseline, save_tuned
    from eval.scoring import score_gain_factors

    finished = [r for r in results if r.error is None and r.metrics.get(sweep.metric) is not None]
    if not finished:
        raise SweepError("no gains trial finished: nothing to write")
    best = results.get_best_result(metric=sweep.metric, mode=sweep.mode, filter_nan_and_inf=True)
    config = best.config
    env_kwargs = {**config["env_kwargs"], "control_mode": "gains"}
    factors = {k: float(v) for k, v in config["gain_factors"].items()}
    validation = score_gain_factors(config["env_id"], env_kwargs, factors, sweep.validation_seeds)
    baseline = TunedBaseline(
        name=sweep.name,
        env_id=config["env_id"],
        env_kwargs=env_kwargs,
        gain_factors=factors,
        search={
            "sampler": sweep.search["algorithm"],
            "sampler_seed": sweep.search.get("seed"),
            "trials": len(finished),
            "train_seeds": list(sweep.train_seeds),
            "validation_seeds": list(sweep.validation_seeds),
            "objective": {"metric": sweep.metric, "mode": sweep.mode},
            "train_score": float(best.metrics[sweep.metric]),
            "engine": "ray.tune",
        },
        validation=validation,
        provenance={
            "command": command or f"python -m train.sweep --out {out.name}",
            "commit": _commit(),
        },
    )
    path = save_tuned(baseline, out / "tuned" / f"{sweep.name}.yaml")
    print(
        f"best of {len(finished)} trials: {sweep.metric} {best.metrics[sweep.metric]:.4g} on "
        f"train seeds, {validation.get(sweep.metric, float('nan')):.4g} on validation seeds; "
        f"wrote {path}"
    )
    return path


def _commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str] | None = None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", help="sweep file (train/sweeps/<name>.yaml)")
    parser.add_argument("--out", type=Path, required=True, help="sweep folder (storage_path)")
    parser.add_argument(
        "--address",
        help="attach to a running Ray cluster ('auto', host:port); without it a local runtime "
        "starts on 127.0.0.1 with Ray's usage stats off (RAY_USAGE_STATS_ENABLED=1 turns them on)",
    )
    parser.add_argument("--num-samples", type=int, help="override the file's num_samples")
    parser.add_argument("--max-concurrent", type=int, help="trials at once (override)")
    parser.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    parser.add_argument("--no-aggregate", action="store_true", help="no eval.aggregate at the end")
    args = parser.parse_args(argv)
    from train.ray_runtime import local_runtime_environment

    local_runtime_environment(args.address)  # loopback, no usage stats, before Ray is imported
    for flag in ("num_samples", "max_concurrent"):
        if getattr(args, flag) is not None and getattr(args, flag) < 1:
            parser.error(f"--{flag.replace('_', '-')} must be >= 1")
    argv_used = sys.argv[1:] if argv is None else argv
    command = "python -m train.sweep " + " ".join(shlex.quote(a) for a in argv_used)
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    try:
        results = run_sweep(
            args.config,
            args.out,
            address=args.address,
            num_samples=args.num_samples,
            max_concurrent=args.max_concurrent,
            resume=args.resume,
            aggregate=not args.no_aggregate,
            command=command,
        )
    except SweepError as exc:
        parser.exit(2, f"error: {exc}\n")
    if any(r.error is not None for r in results):
        parser.exit(1, "error: some trials failed (see above)\n")
    return results


if __name__ == "__main__":
    main()
