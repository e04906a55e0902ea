"""Tuned fixed-gain baselines: the file format, and the controller it describes.

A *tuned baseline* is the built-in controller with its 9 scalable gains (``GAIN_NAMES``: the
kinematic law's position and speed PI gains, the sliding-mode law's lambda1, lambda2, Kv, K and
phi) multiplied by constant factors found by a black-box search, held fixed over the episode.
It is the classical controller a learned policy must beat: a learned gain schedule counts as
better only where it beats the best *constant* factors, not the untuned nominal ones.

It acts in ``control_mode="gains"``: factor f is the constant action a = log(f) / log(gain_range),
so the env's ``gain_range`` must be at least the largest factor (or 1 / the smallest); the file
stores the env kwargs it was tuned with (variant, forced ``law``, scenario) and :func:`load_tuned`
checks that the factors fit the range.

The file is small YAML, read as data only (``yaml.safe_load``, no code) and as untrusted input:
at most :data:`MAX_TUNED_BYTES`, a regular file (a FIFO is refused, not waited on), its nesting
and its size with aliases expanded bounded before anything is built
(:mod:`hexapod_env.bounded_yaml`), and every field checked against the schema below
(:class:`TunedBaseline` checks the same on every baseline made in code, so what
:func:`save_tuned` writes, atomically, :func:`load_tuned` reads back)::

    format: hexapod_env/tuned-baseline/1
    name: improved_hybrid-readme
    env_id: HexapodLeg-v1
    env_kwargs: {control_mode: gains, gain_range: 8.0, variant: improved, mount: rail, ...}
    gain_factors: {position_kp: 3.1, position_ki: 0.8, ...}   # all 9, multipliers of nominal
    search: {sampler: tpe, trials: 100, train_seeds: [...], validation_seeds: [...], ...}
    validation: {return: -190.0, error_3d_mean_mm: 1.7, ...}   # flattened metrics
    provenance: {command: "...", commit: "..."}

``hexapod_env.eval.evaluate --policy tuned:<file>`` runs it (``tuned:<name>``, e.g.
``tuned:dynamic-readme``, is a shipped file by name, from any folder: :data:`TUNED_DIR`,
:func:`tuned_names`, :func:`find_tuned`); the sweep engine's ``gains`` trainable and the
tuning scripts write it with :func:`save_tuned`; the scoring both use is
:func:`hexapod_env.eval.scoring.score_gain_factors`.

The schema: ``format`` the string above; ``name`` and ``env_id`` short one-line strings (the
env id a registered one); ``env_kwargs`` a mapping of the env's keyword arguments (names its
constructor declares) to plain values -- numbers, strings, booleans, null, and lists or mappings
of them at most :data:`PLAIN_DEPTH` deep -- with ``control_mode: gains`` and ``gain_range`` a
finite number > 1; ``gain_factors`` exactly the 9 names, each a positive finite number inside
[1 / gain_range, gain_range]; ``search`` a mapping of plain values whose known keys have their
types (``sampler`` / ``engine`` strings, ``sampler_seed`` an integer or null, ``trials`` an
integer >= 0, ``train_seeds`` / ``validation_seeds`` lists of integers, ``objective``
``{metric: <string>, mode: max|min}``, ``train_score`` a number); ``validation`` a mapping of
metric names to numbers or null; ``provenance`` a mapping of names to strings.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from hexapod_env.baselines.policies import ConstantActionPolicy
from hexapod_env.bounded_yaml import load_yaml
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.folder_files import FolderFileError, atomic_write_text, read_text_inside

__all__ = [
    "MAX_TUNED_BYTES",
    "PLAIN_DEPTH",
    "TUNED_DIR",
    "TUNED_FORMAT",
    "TunedBaseline",
    "TunedBaselineError",
    "find_tuned",
    "gains_action",
    "load_tuned",
    "save_tuned",
    "tuned_names",
]

TUNED_FORMAT = "hexapod_env/tuned-baseline/1"
# the shipped tuned files (package data: installed beside this module)
TUNED_DIR = Path(__file__).resolve().parent / "tuned"
_FIELDS = (
    "format",
    "name",
    "env_id",
    "env_kwargs",
    "gain_factors",
    "search",
    "validation",
    "provenance",
)
_DEFAULT_GAIN_RANGE = 4.0  # the envs' default gain_range
MAX_TUNED_BYTES = 256 * 2**10  # a tuned file is about 4 KB
PLAIN_DEPTH = 4  # nesting of lists / mappings inside a field (a camera config is 1 deep)
_MAX_ITEMS = 1000  # entries of one list or mapping
_MAX_TEXT = 4096  # characters of one string
_SEARCH_TYPES = {  # the known keys of ``search``: (check, what it must be)
    "sampler": (lambda v: isinstance(v, str), "a string"),
    "engine": (lambda v: isinstance(v, str), "a string"),
    "sampler_seed": (lambda v: v is None or _is_int(v), "an integer or null"),
    "trials": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "train_seeds": (lambda v: _is_list(v) and all(_is_int(x) for x in v), "a list of integers"),
    "validation_seeds": (
        lambda v: _is_list(v) and all(_is_int(x) for x in v),
        "a list of integers",
    ),
    "objective": (
        lambda v: (
            isinstance(v, dict)
            and set(v) <= {"metric", "mode"}
            and isinstance(v.get("metric", ""), str)
            and v.get("mode", "max") in ("max", "min")
        ),
        "{metric: <string>, mode: max|min}",
    ),
    "train_score": (lambda v: v is None or _is_number(v), "a number"),
}


class TunedBaselineError(ValueError):
    """A tuned-baseline file or object that is malformed (the message says what and where)."""


def gains_action(gain_factors: dict[str, float], gain_range: float) -> np.ndarray:
    """The constant ``gains`` action that applies ``gain_factors`` (a = log f / log range).

    Raises :class:`TunedBaselineError` if a factor is missing, unknown, not a positive finite
    number, or outside [1 / gain_range, gain_range] (the env would clip it silently).
    """
    unknown = sorted(set(gain_factors) - set(GAIN_NAMES))
    missing = [n for n in GAIN_NAMES if n not in gain_factors]
    if unknown or missing:
        raise TunedBaselineError(
            f"gain_factors must name exactly {list(GAIN_NAMES)}; unknown {unknown}, "
            f"missing {missing}"
        )
    if not (isinstance(gain_range, (int, float)) and math.isfinite(gain_range) and gain_range > 1):
        raise TunedBaselineError(f"gain_range must be a finite number > 1, got {gain_range!r}")
    action = np.empty(len(GAIN_NAMES))
    for i, name in enumerate(GAIN_NAMES):
        f = gain_factors[name]
        if (
            isinstance(f, bool)
            or not isinstance(f, (int, float))
            or not (math.isfinite(f) and f > 0)
        ):
            raise TunedBaselineError(f"gain factor {name} must be a positive number, got {f!r}")
        action[i] = math.log(f) / math.log(gain_range)
    if np.any(np.abs(action) > 1.0 + 1e-9):
        worst = GAIN_NAMES[int(np.argmax(np.abs(action)))]
        raise TunedBaselineError(
            f"gain factor {worst}={gain_factors[worst]} lies outside [1/{gain_range}, "
            f"{gain_range}]: raise env_kwargs['gain_range'] so the gains action can reach it"
        )
    return np.clip(action, -1.0, 1.0)


# --- the schema -----------------------------------------------------------------------------------
def _is_int(v) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, (bool, np.bool_))


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _is_list(v) -> bool:
    return isinstance(v, (list, tuple, np.ndarray))


def _check_text(value, where: str) -> None:
    if not isinstance(value, str) or not value or len(value) > 200 or not value.isprintable():
        raise TunedBaselineError(
            f"{where} must be a non-empty one-line string of at most 200 characters, got "
            f"{str(value)[:80]!r}"
        )


def _check_plain(value, where: str, depth: int = 0) -> None:
    """``value`` is plain data: numbers, strings, booleans, null, and lists / mappings (string
    keys) of them, at most :data:`PLAIN_DEPTH` deep and :data:`_MAX_ITEMS` wide."""
    if value is None or isinstance(value, (bool, np.bool_)) or _is_number(value):
        return
    if isinstance(value, str):
        if len(value) > _MAX_TEXT:
            raise TunedBaselineError(f"{where}: a string longer than {_MAX_TEXT} characters")
        return
    if isinstance(value, (dict, list, tuple, np.ndarray)):
        if depth >= PLAIN_DEPTH:
            raise TunedBaselineError(f"{where}: nested deeper than {PLAIN_DEPTH} levels")
        if len(value) > _MAX_ITEMS:
            raise TunedBaselineError(f"{where}: more than {_MAX_ITEMS} entries")
        if isinstance(value, dict):
            for key, item in value.items():
                if not isinstance(key, str):
                    raise TunedBaselineError(f"{where}: key {key!r} is not a string")
                _check_plain(item, f"{where}.{key}", depth + 1)
        else:
            for i, item in enumerate(value):
                _check_plain(item, f"{where}[{i}]", depth + 1)
        return
    raise TunedBaselineError(
        f"{where}: {type(value).__name__} is not plain data (numbers, strings, booleans, null, "
        "lists, mappings)"
    )


@functools.lru_cache(maxsize=8)
def _env_kwarg_names(env_id: str) -> tuple[str, ...] | None:
    """The keyword arguments the constructor of registered env ``env_id`` declares (None: the
    id is not registered, or not an env of this project)."""
    import importlib

    import gymnasium as gym

    import hexapod_env  # noqa: F401  (registers the envs)

    try:
        entry = gym.spec(env_id).entry_point
    except gym.error.Error:
        return None
    module = entry.partition(":")[0] if isinstance(entry, str) else entry.__module__
    if module.split(".")[0] != "hexapod_env":
        return None  # another package's env: no controller of this project acts in it
    if isinstance(entry, str):
        module, _, name = entry.partition(":")
        entry = getattr(importlib.import_module(module), name)
    params = inspect.signature(entry.__init__ if isinstance(entry, type) else entry).parameters
    return tuple(
        p.name
        for p in params.values()
        if p.name != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)
    )


def _check_fields(b: TunedBaseline) -> None:
    """Every field of ``b`` against the schema of the module docstring."""
    import hexapod_env

    _check_text(b.name, "name")
    _check_text(b.env_id, "env_id")
    names = _env_kwarg_names(b.env_id)
    if names is None:
        raise TunedBaselineError(
            f"env_id {b.env_id!r} is not a registered env of this project (its envs: "
            f"{list(hexapod_env.ENV_IDS)})"
        )
    for key in ("env_kwargs", "gain_factors", "search", "validation", "provenance"):
        if not isinstance(getattr(b, key), dict):
            raise TunedBaselineError(f"{key} must be a mapping, got {getattr(b, key)!r}")
        _check_plain(getattr(b, key), key)
    unknown = sorted(set(b.env_kwargs) - set(names))
    if unknown:
        raise TunedBaselineError(
            f"env_kwargs {unknown} are not keyword arguments of {b.env_id}; it takes "
            f"{sorted(names)}"
        )
    gain_range = b.env_kwargs.get("gain_range", _DEFAULT_GAIN_RANGE)
    if not (_is_number(gain_range) and math.isfinite(gain_range) and gain_range > 1):
        raise TunedBaselineError(
            f"env_kwargs.gain_range must be a finite number > 1, got {gain_range!r}"
        )
    for key, value in b.search.items():
        check, what = _SEARCH_TYPES.get(key, (None, None))
        if check is not None and not check(value):
            raise TunedBaselineError(f"search.{key} must be {what}, got {value!r}")
    for key, value in b.validation.items():
        if not (value is None or _is_number(value)):
            raise TunedBaselineError(f"validation.{key} must be a number or null, got {value!r}")
    for key, value in b.provenance.items():
        if not isinstance(value, str):
            raise TunedBaselineError(f"provenance.{key} must be a string, got {value!r}")


@dataclass(frozen=True)
class TunedBaseline:
    """A fixed-gain controller and where it came from (see the module docstring).

    Args:
        name: a label (e.g. ``"improved_hybrid-readme"``: controller and scenario).
        env_id: the env it was tuned on (``"HexapodLeg-v1"``).
        env_kwargs: the env kwargs it runs with; ``control_mode`` is ``"gains"``.
        gain_factors: multiplier of each nominal gain, keys ``GAIN_NAMES``.
        search: how it was found (sampler, trials, training and validation seeds, objective).
        validation: its flattened metrics on the validation seeds.
        provenance: the command and the commit that made it.
    """

    name: str
    env_id: str
    env_kwargs: dict
    gain_factors: dict[str, float]
    search: dict = field(default_factory=dict)
    validation: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        _check_fields(self)
        mode = self.env_kwargs.get("control_mode", "gains")
        if mode != "gains":
            raise TunedBaselineError(
                f"a tuned baseline acts in control_mode 'gains', the file says {mode!r}"
            )
        self.action()  # validates the factors against the gain range

    @property
    def gain_range(self) -> float:
        return float(self.env_kwargs.get("gain_range", _DEFAULT_GAIN_RANGE))

    def make_env_kwargs(self) -> dict:
        """The env kwargs with ``control_mode="gains"`` made explicit."""
        return {**self.env_kwargs, "control_mode": "gains"}

    def action(self) -> np.ndarray:
        """The constant gains action (float64, in [-1, 1])."""
        return gains_action(self.gain_factors, self.gain_range)

    def policy(self, env) -> ConstantActionPolicy:
        """The predict-protocol policy for ``env`` (made with :meth:`make_env_kwargs`)."""
        u = getattr(env, "unwrapped", env)
        mode = getattr(u, "control_mode", None)
        if mode is not None and mode != "gains":
            raise TunedBaselineError(f"tuned baseline {self.name!r} needs control_mode 'gains'")
        env_range = getattr(u, "gain_range", None)
        if env_range is not None and not math.isclose(env_range, self.gain_range):
            raise TunedBaselineError(
                f"tuned baseline {self.name!r} was made for gain_range={self.gain_range}, "
                f"the env has {env_range}"
            )
        return ConstantActionPolicy(env, self.action())

    def to_dict(self) -> dict:
        return {
            "format": TUNED_FORMAT,
            "name": self.name,
            "env_id": self.env_id,
            "env_kwargs": _plain(self.env_kwargs),
            "gain_factors": {n: float(self.gain_factors[n]) for n in GAIN_NAMES},
            "search": _plain(self.search),
            "validation": _plain(self.validation),
            "provenance": _plain(self.provenance),
        }


def _plain(value):
    """numpy scalars / arrays / tuples -> YAML-safe Python values."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def save_tuned(baseline: TunedBaseline, path: str | Path, folder: str | Path | None = None) -> Path:
    """Write ``baseline`` as YAML (atomically, never through a link) and return the path.

    Args:
        baseline: what to write.
        path: the file.
        folder: a folder ``path`` lies in (a sweep folder): no link between the two is
            followed and missing folders are made inside it (default: the file's own folder,
            made if missing).
    """
    path = Path(path)
    if folder is None:
        path.parent.mkdir(parents=True, exist_ok=True)
        folder, name = path.parent, path.name
    else:
        name = path.relative_to(folder).as_posix()
    atomic_write_text(folder, name, yaml.safe_dump(baseline.to_dict(), sort_keys=False))
    return path


def tuned_names() -> list[str]:
    """The shipped tuned files by name (``dynamic-readme``, ...: the file names without
    ``.yaml``)."""
    return sorted(p.stem for p in TUNED_DIR.glob("*.yaml"))


def find_tuned(spec: str | Path) -> Path:
    """The file of a tuned baseline given by path or by a shipped file's name: an existing
    path is itself; otherwise a bare name (``dynamic-readme``, ``.yaml`` optional, no folder) is
    the shipped file of :data:`TUNED_DIR`. Neither: a :class:`TunedBaselineError` that names
    the shipped ones."""
    path = Path(spec)
    if path.exists():
        return path
    stem = path.name.removesuffix(".yaml")
    if len(path.parts) == 1 and (TUNED_DIR / f"{stem}.yaml").is_file():
        return TUNED_DIR / f"{stem}.yaml"
    raise TunedBaselineError(
        f"no tuned-baseline file {path}, and no shipped one of that name (the shipped ones: "
        f"{', '.join(tuned_names())})"
    )


def load_tuned(path: str | Path) -> TunedBaseline:
    """Read a tuned-baseline file as untrusted data (see the module docstring: a bounded
    regular file, bounded YAML, every field checked); clear errors when malformed. ``path``
    may also be a shipped file's name (:func:`find_tuned`)."""
    path = find_tuned(path)
    if not path.is_file():
        raise TunedBaselineError(f"no tuned-baseline file {path}")
    try:
        data = load_yaml(read_text_inside(path.parent, path.name, MAX_TUNED_BYTES))
    except FolderFileError as exc:
        raise TunedBaselineError(f"{exc}; not read as a tuned baseline") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise TunedBaselineError(f"{path} is not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise TunedBaselineError(f"{path} must hold a mapping with keys {list(_FIELDS)}")
    if data.get("format") != TUNED_FORMAT:
        raise TunedBaselineError(
            f"{path}: format must be {TUNED_FORMAT!r}, got {data.get('format')!r}"
        )
    unknown = sorted(set(data) - set(_FIELDS))
    if unknown:
        raise TunedBaselineError(f"{path}: unknown keys {unknown}; allowed {list(_FIELDS)}")
    for key in ("name", "env_id", "env_kwargs", "gain_factors"):
        if key not in data:
            raise TunedBaselineError(f"{path}: missing key {key!r}")
    try:
        return TunedBaseline(**{k: v for k, v in data.items() if k != "format"})
    except TunedBaselineError as exc:
        raise TunedBaselineError(f"{path}: {exc}") from None
