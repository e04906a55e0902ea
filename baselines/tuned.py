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

The file is small YAML, read with ``yaml.safe_load`` (data only, no code)::

    format: hexapod_env/tuned-baseline/1
    name: improved_hybrid-readme
    env_id: HexapodLeg-v1
    env_kwargs: {control_mode: gains, gain_range: 8.0, variant: improved, mount: rail, ...}
    gain_factors: {position_kp: 3.1, position_ki: 0.8, ...}   # all 9, multipliers of nominal
    search: {sampler: tpe, trials: 100, train_seeds: [...], validation_seeds: [...], ...}
    validation: {return: -190.0, error_3d_mean_mm: 1.7, ...}   # flattened metrics
    provenance: {command: "...", commit: "..."}

``eval.evaluate --policy tuned:<file>`` runs it; the sweep engine's ``gains`` trainable and the
tuning scripts write it with :func:`save_tuned`; the scoring both use is
:func:`eval.scoring.score_gain_factors`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from baselines.policies import ConstantActionPolicy
from hexapod_env.controllers import GAIN_NAMES

__all__ = [
    "TUNED_FORMAT",
    "TunedBaseline",
    "TunedBaselineError",
    "gains_action",
    "load_tuned",
    "save_tuned",
]

TUNED_FORMAT = "hexapod_env/tuned-baseline/1"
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
        if not isinstance(self.name, str) or not self.name:
            raise TunedBaselineError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.env_id, str) or not self.env_id:
            raise TunedBaselineError(f"env_id must be a non-empty string, got {self.env_id!r}")
        for key in ("env_kwargs", "gain_factors", "search", "validation", "provenance"):
            if not isinstance(getattr(self, key), dict):
                raise TunedBaselineError(f"{key} must be a mapping, got {getattr(self, key)!r}")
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


def save_tuned(baseline: TunedBaseline, path: str | Path) -> Path:
    """Write ``baseline`` as YAML (atomically) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(yaml.safe_dump(baseline.to_dict(), sort_keys=False))
    tmp.replace(path)
    return path


def load_tuned(path: str | Path) -> TunedBaseline:
    """Read a tuned-baseline file (``yaml.safe_load``: data only); clear errors when malformed."""
    path = Path(path)
    if not path.is_file():
        raise TunedBaselineError(f"no tuned-baseline file {path}")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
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
