"""The sweep file: its keys, their checks and the :class:`Sweep` a checked file becomes.

:func:`load_sweep` reads a YAML file (``train/sweeps/*.yaml``, see ``docs/sweeps.md`` and
:mod:`hexapod_env.train.sweep`) and :func:`parse_sweep` checks the mapping in it, everything that
can be checked without Ray: unknown keys, an empty search space, unknown trainables, search
algorithms, schedulers, algorithms, control modes, hyperparameters or env kwargs, and every
candidate env constructed once. A problem is a :class:`SweepError` that says what is allowed. The
samplers of the space are :mod:`hexapod_env.train.sweep_space`'s; running a checked sweep is
:mod:`hexapod_env.train.sweep`'s.
"""

from __future__ import annotations

import copy
import importlib
import inspect
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from hexapod_env.bounded_yaml import load_yaml
from hexapod_env.folder_files import FolderFileError, read_text_inside
from hexapod_env.train.sweep_space import (
    SweepError,
    as_number,
    candidates,
    check_sampler,
    sampler_name,
    samplers_in,
)

__all__ = [
    "AGGREGATE_KEYS",
    "DEFAULT_ENV",
    "DEFAULT_GAIN_RANGE",
    "GAINS_SPACE",
    "SEARCH_ALGORITHMS",
    "TOP_KEYS",
    "TRAINABLES",
    "TRAIN_SPACE",
    "Sweep",
    "SweepError",
    "env_kwarg_names",
    "load_sweep",
    "parse_sweep",
    "read_sweep_yaml",
]

TRAINABLES = ("train", "gains")
SEARCH_ALGORITHMS = ("grid", "random", "tpe", "cmaes")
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
    "aggregate": "train: {episodes, seed, model, tuned} for hexapod_env.eval.aggregate at the end",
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
SWEEP_FILE_BYTES = 2**20  # a sweep file is a few KB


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


# the shipped sweep files (package data), which --config also takes by name
SWEEPS_DIR = Path(__file__).resolve().parent / "sweeps"


# --- loading and checking a sweep file ------------------------------------------------------------
def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file (everything that can be checked without Ray): a path, or
    a shipped file's name (``smoke``, ``gains_tpe``, ...: :data:`SWEEPS_DIR`).

    Raises :class:`SweepError` for a missing or malformed file, unknown keys, an empty search
    space, an unknown trainable, search algorithm, scheduler, algorithm, control mode,
    hyperparameter or env kwarg, or env kwargs the env rejects.
    """
    path = Path(path)
    named = SWEEPS_DIR / f"{path.name.removesuffix('.yaml')}.yaml"
    if not path.exists() and len(path.parts) == 1 and named.is_file():
        path = named  # a shipped sweep file by name (``smoke``), from any folder
    if not path.is_file():
        shipped = sorted(p.name for p in SWEEPS_DIR.glob("*.yaml"))
        raise SweepError(f"no sweep file {path}; the shipped ones are {shipped} in train/sweeps")
    real = path.resolve()  # the user's file: a link to it is followed, as any path they name
    data = read_sweep_yaml(real.parent, real.name)
    try:
        return parse_sweep(data, default_name=path.stem, source=str(path))
    except SweepError as exc:
        raise SweepError(f"{path}: {exc}") from None


def read_sweep_yaml(folder: str | Path, name: str):
    """The YAML data of sweep file ``name`` of ``folder`` (a regular file of bounded size, not
    reached through a link; nesting and aliases bounded before the data is built)."""
    try:
        return load_yaml(read_text_inside(folder, name, SWEEP_FILE_BYTES))
    except FolderFileError as exc:
        raise SweepError(f"{exc}; not read as a sweep file") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise SweepError(f"{Path(folder) / name} is not valid YAML: {exc}") from None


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
    name = str(data.get("name") or default_name)
    if (
        name in (".", "..")
        or "/" in name
        or "\\" in name
        or not name.isprintable()
        or len(name) > 200
    ):
        raise SweepError(
            f"name must be a plain file name (it names tuned/<name>.yaml), got {name[:80]!r}"
        )
    sweep = Sweep(
        name=name,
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
    for where, node in samplers_in(space):
        check_sampler(node, f"space.{where}")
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
        for where, node in samplers_in(sweep.space):
            if sampler_name(node) == "grid_search":
                raise SweepError(
                    f"space.{where}: grid_search cannot be combined with the Optuna sampler "
                    f"{sweep.search['algorithm']!r}; use choice, or search.algorithm grid / random"
                )
            if sampler_name(node) == "choice" and any(
                not isinstance(v, (str, int, float, bool, type(None))) for v in node["choice"]
            ):
                raise SweepError(
                    f"space.{where}: Optuna's choices must be plain values (str, number, bool, "
                    "null), not mappings or lists"
                )
    if sweep.search["algorithm"] == "grid":
        randoms = [w for w, n in samplers_in(sweep.space) if sampler_name(n) != "grid_search"]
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
    if "reduction_factor" in scheduler and not as_number(scheduler["reduction_factor"], "x") > 1:
        raise SweepError("scheduler.reduction_factor must be > 1")
    return dict(scheduler)


def _check_train_space(sweep: Sweep) -> None:
    from hexapod_env.baselines.models import ALGORITHMS, NON_ALGORITHM_KEYS
    from hexapod_env.envs import CONTROL_MODES
    from hexapod_env.train.run_folder import TrainingError
    from hexapod_env.train.train import TRAIN_KEYS, load_config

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
    if not isinstance(hyper, dict) or sampler_name(hyper) is not None:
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
    if not isinstance(env_kwargs, dict) or sampler_name(env_kwargs) is not None:
        raise SweepError("gains: space.env_kwargs must map env kwargs to values or samplers")
    mode = env_kwargs.get("control_mode", "gains")
    if mode != "gains":
        raise SweepError(f"gains: the controller acts in control_mode 'gains', got {mode!r}")
    gain_range = env_kwargs.get("gain_range", DEFAULT_GAIN_RANGE)
    if sampler_name(gain_range) is not None:
        raise SweepError(
            "gains: env_kwargs.gain_range must be a constant (it sets the factors' "
            "range); search the factors instead"
        )
    gain_range = as_number(gain_range, "env_kwargs.gain_range")
    if gain_range <= 1:
        raise SweepError(f"gains: env_kwargs.gain_range must be > 1, got {gain_range}")
    factors = space.get("gain_factors", "auto")
    if factors == "auto" or factors is None:
        factors = {}
    if not isinstance(factors, dict) or sampler_name(factors) is not None:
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
        if sampler_name(node) is not None:
            check_sampler(node, f"space.gain_factors.{name}")
        for value in candidates(node):
            value = as_number(value, f"space.gain_factors.{name}")
            if not (1.0 / gain_range - 1e-12 <= value <= gain_range + 1e-12):
                raise SweepError(
                    f"space.gain_factors.{name}: {value} lies outside [1/{gain_range}, "
                    f"{gain_range}], which the gains action reaches; raise env_kwargs.gain_range"
                )
        full[name] = node
    space["gain_factors"] = full
    if not any(samplers_in(space)):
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
    scenarios = candidates(env_kwargs) if sampler_name(env_kwargs) is not None else [env_kwargs]
    for scenario in scenarios:
        if not isinstance(scenario, dict):
            raise SweepError(f"space.env_kwargs must be mappings of env kwargs, got {scenario!r}")
        for where, node in samplers_in(scenario):
            check_sampler(node, f"space.env_kwargs.{where}")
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
