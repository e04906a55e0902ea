"""One declaration per env setting: its name, default, allowed values, unit and doc line.

A :class:`Setting` is declared once (the scenario's in :mod:`hexapod_env.scenario`, the
controller's and the action's in :mod:`hexapod_env.envs.base`, the reward's with their task in
:mod:`hexapod_env.envs.tasks`, each robot's own beside its env) and everything else comes from
it: the check of a value (:meth:`Setting.check`, with the messages of :func:`check_number`,
:func:`check_int` and :func:`check_choice`), the env's signature (:meth:`Setting.parameter`,
what ``inspect.signature``, ``help()`` and ``EzPickle`` see) and the row of the env's
``## Arguments`` table (:meth:`Setting.row`). An env may give a shared setting its own default
or add a note to its doc line (:meth:`Setting.but`), at the env.

What a value may be is a small rule object (:class:`Number`, :class:`Int`, :class:`Choice`,
:class:`Flag`, :class:`Text`, :class:`Span`, :class:`Optional`, or :class:`Unchecked` for the
few checked where they act, e.g. a camera against the model's): it checks a value (returning
it normalised: numbers as floats, ranges as tuples), says in words what it allows (the table's
Allowed column) and gives the Python type (the signature's annotation).

Example::

    PUSH_DURATION = Setting("push_duration", 0.1, "how long a push lasts", Number(0, True), "s")
    PUSH_DURATION.check(0.0)  # ValueError: push_duration must be finite and in (0, inf), got 0.0
    PUSH_DURATION.row()       # | `push_duration` | float | `0.1` | s | (0, inf) | how long ... |
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "Choice",
    "Flag",
    "Int",
    "Number",
    "Optional",
    "Setting",
    "Settings",
    "Span",
    "Text",
    "Unchecked",
    "arguments_table",
    "check_choice",
    "check_int",
    "check_number",
]

TABLE_HEADER = (
    "| Parameter | Type | Default | Unit | Allowed | Description |\n|---|---|---|---|---|---|"
)


# --- the checks ----------------------------------------------------------------------------------
def check_choice(name: str, value, allowed) -> None:
    """Raise ``ValueError`` naming the allowed values unless ``value`` is one of them."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {tuple(allowed)}, got {value!r}")


def _interval(minimum: float, strict: bool, maximum: float, strict_max: bool) -> str:
    low = f"{'(' if strict else '['}{minimum:g}"
    high = f"{maximum:g}{')' if strict_max or maximum == math.inf else ']'}"
    return f"{low}, {high}"


def check_number(
    name: str,
    value,
    minimum: float = 0.0,
    strict: bool = False,
    maximum: float = math.inf,
    strict_max: bool = False,
) -> float:
    """``value`` as a float if it is a real number (not a bool or a string) in the range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number (int or float), got {value!r}")
    value = float(value) + 0.0  # -0.0 -> 0.0 (it passes a >= 0 check, then misbehaves)
    low_ok = value > minimum if strict else value >= minimum
    high_ok = value < maximum if strict_max else value <= maximum
    if not (math.isfinite(value) and low_ok and high_ok):
        interval = _interval(minimum, strict, maximum, strict_max)
        raise ValueError(f"{name} must be finite and in {interval}, got {value!r}")
    return value


def _int_range(minimum: int, maximum: int | None) -> str:
    return f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"


def check_int(name: str, value, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int if it is an integer (not a bool, float or string) in the range."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not (ok and minimum <= value and (maximum is None or value <= maximum)):
        raise ValueError(f"{name} must be an int {_int_range(minimum, maximum)}, got {value!r}")
    return int(value)


def _is_real(value) -> bool:
    return (
        isinstance(value, numbers.Real)
        and not isinstance(value, (bool, np.bool_))
        and math.isfinite(value)
    )


# --- rules: what a value may be -------------------------------------------------------------------
@dataclass(frozen=True)
class Number:
    """A real number (int or float, numpy's too; never a bool or a string) in an interval,
    normalised to a float (:func:`check_number`)."""

    minimum: float = 0.0
    strict: bool = False
    maximum: float = math.inf
    strict_max: bool = False
    annotation = "float"

    def __call__(self, name: str, value) -> float:
        return check_number(name, value, self.minimum, self.strict, self.maximum, self.strict_max)

    def allowed(self) -> str:
        return _interval(self.minimum, self.strict, self.maximum, self.strict_max)


@dataclass(frozen=True)
class Int:
    """An integer (not a bool, float or string) in ``[minimum, maximum]`` (:func:`check_int`)."""

    minimum: int
    maximum: int | None = None
    annotation = "int"

    def __call__(self, name: str, value) -> int:
        return check_int(name, value, self.minimum, self.maximum)

    def allowed(self) -> str:
        return _int_range(self.minimum, self.maximum).removeprefix("in ")


@dataclass(frozen=True)
class Choice:
    """One of ``values`` (:func:`check_choice`), unchanged."""

    values: tuple
    annotation = "str"

    def __call__(self, name: str, value):
        check_choice(name, value, self.values)
        return value

    def allowed(self) -> str:
        return ", ".join(f'`"{v}"`' if isinstance(v, str) else f"`{v!r}`" for v in self.values)


@dataclass(frozen=True)
class Flag:
    """``True`` or ``False`` (numpy's too), as a bool."""

    annotation = "bool"

    def __call__(self, name: str, value) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} must be a bool (True or False), got {value!r}")
        return bool(value)

    def allowed(self) -> str:
        return "`True`, `False`"


@dataclass(frozen=True)
class Text:
    """Any str (what it names is checked where it acts, e.g. an env's push targets)."""

    annotation = "str"

    def __call__(self, name: str, value) -> str:
        if not isinstance(value, str):
            raise ValueError(f"{name} must be a str, got {value!r}")
        return value

    def allowed(self) -> str:
        return "a str"


@dataclass(frozen=True)
class Span:
    """A pair ``(lo, hi)`` of finite numbers with ``low <= lo <= hi <= high`` (a list too), as a
    tuple of floats; ``None`` too unless ``required``."""

    low: float
    high: float
    required: bool = False

    @property
    def annotation(self) -> str:
        return "tuple[float, float]" + ("" if self.required else " | None")

    def __call__(self, name: str, value):
        if value is None:
            if self.required:
                raise ValueError(f"{name} must be a pair (lo, hi), got None")
            return None
        try:
            lo, hi = value
        except (TypeError, ValueError):
            lo = hi = None
        if not (_is_real(lo) and _is_real(hi) and self.low <= lo <= hi <= self.high):
            raise ValueError(
                f"{name} must be None or a pair (lo, hi) with {self.low:g} <= lo <= hi <= "
                f"{self.high:g}, got {value!r}"
            )
        return float(lo), float(hi)

    def allowed(self) -> str:
        pair = f"(lo, hi), {self.low:g} <= lo <= hi <= {self.high:g}"
        return pair if self.required else f"None or {pair}"


@dataclass(frozen=True)
class Optional:
    """``None``, or what ``rule`` allows."""

    rule: Any

    @property
    def annotation(self) -> str:
        return f"{self.rule.annotation} | None"

    def __call__(self, name: str, value):
        return None if value is None else self.rule(name, value)

    def allowed(self) -> str:
        return f"None or {self.rule.allowed()}"


@dataclass(frozen=True)
class Unchecked:
    """Any value of ``annotation``: checked where it acts (e.g. a camera, against the model's)."""

    annotation: str = "object"
    where: str = ""

    def __call__(self, name: str, value):
        return value

    def allowed(self) -> str:
        return self.where


# --- the declaration -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Setting:
    """One env kwarg, declared once.

    Args:
        name: the kwarg's name.
        default: its default (an env may set its own: :meth:`but`).
        doc: one line of what it does (the table's Description).
        rule: what it may be (:class:`Number`, :class:`Choice`, ...): the check, the table's
            Allowed column and the signature's annotation.
        unit: the unit of the value ("m", "s", "N", ...; "" for none).
        group: what the setting is for ("terrain", "push", "reward", ...), to read settings
            by group as MuJoCo Playground's ``default_config()`` does.
    """

    name: str
    default: Any
    doc: str
    rule: Any = Unchecked()
    unit: str = ""
    group: str = ""

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"a setting's name must be an identifier, got {self.name!r}")
        self.check(self.default)  # a default the rule refuses is a bug of the declaration

    @property
    def annotation(self) -> str:
        return self.rule.annotation

    def check(self, value):
        """``value`` checked and normalised (``ValueError`` naming what is allowed)."""
        return self.rule(self.name, value)

    def but(self, *, default: Any = dataclasses.MISSING, note: str = "") -> Setting:
        """This setting with an env's own default and a note appended to its doc line."""
        changes = {}
        if default is not dataclasses.MISSING:
            changes["default"] = default
        if note:
            changes["doc"] = f"{self.doc}; {note}"
        return dataclasses.replace(self, **changes)

    def parameter(self) -> inspect.Parameter:
        """The signature's parameter (keyword or positional, with the default)."""
        return inspect.Parameter(
            self.name,
            inspect.Parameter.POSITIONAL_OR_KEYWORD,
            default=self.default,
            annotation=self.annotation,
        )

    def row(self) -> str:
        """The Markdown row of an ``## Arguments`` table (:data:`TABLE_HEADER`)."""
        cells = (
            f"`{self.name}`",
            self.annotation.replace("|", "or"),
            _literal(self.default),
            self.unit or "-",
            self.rule.allowed().replace("|", "or"),
            self.doc,
        )
        return "| " + " | ".join(cells) + " |"


def _literal(value) -> str:
    if isinstance(value, str):
        return f'`"{value}"`'
    return f"`{value!r}`"


class Settings:
    """An ordered collection of settings, by name (an env's or the scenario's)."""

    def __init__(self, settings: Iterable[Setting]):
        self._settings = tuple(settings)
        self._by_name = {s.name: s for s in self._settings}
        if len(self._by_name) != len(self._settings):
            names = [s.name for s in self._settings]
            twice = sorted({n for n in names if names.count(n) > 1})
            raise ValueError(f"settings declared twice: {twice}")

    def __iter__(self):
        return iter(self._settings)

    def __len__(self) -> int:
        return len(self._settings)

    def __contains__(self, name) -> bool:
        return name in self._by_name

    def __getitem__(self, name: str) -> Setting:
        return self._by_name[name]

    def __add__(self, other: Iterable[Setting]) -> Settings:
        return Settings((*self._settings, *other))

    def __repr__(self) -> str:
        return f"Settings({list(self._by_name)})"

    def names(self) -> tuple[str, ...]:
        return tuple(self._by_name)

    def defaults(self) -> dict[str, Any]:
        return {s.name: s.default for s in self._settings}

    def group(self, group: str) -> Settings:
        """The settings of one group, in order."""
        return Settings(s for s in self._settings if s.group == group)

    def grouped(self) -> dict[str, dict[str, Any]]:
        """The defaults by group, ``{group: {name: default}}`` (a nested config, as MuJoCo
        Playground's ``default_config()``)."""
        out: dict[str, dict[str, Any]] = {}
        for s in self._settings:
            out.setdefault(s.group, {})[s.name] = s.default
        return out

    def flatten(self, config: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
        """Flat kwargs from a (partial) grouped config; a name outside its group raises
        ``TypeError`` naming the group's settings."""
        groups = self.grouped()
        out: dict[str, Any] = {}
        for group, values in config.items():
            if group not in groups:
                raise TypeError(f"unknown settings group {group!r}; the groups are {list(groups)}")
            unknown = sorted(set(values) - set(groups[group]))
            if unknown:
                raise TypeError(
                    f"unknown settings {unknown} in group {group!r}; it has {list(groups[group])}"
                )
            out.update(values)
        return out

    def check(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Each value checked by its setting, in declaration order (missing: the default)."""
        return {s.name: s.check(values.get(s.name, s.default)) for s in self._settings}

    def but(self, overrides: Mapping[str, Mapping[str, Any]]) -> Settings:
        """These settings with ``{name: {"default": ..., "note": ...}}`` applied."""
        unknown = sorted(set(overrides) - set(self._by_name))
        if unknown:
            raise ValueError(f"overrides of undeclared settings {unknown}")
        return Settings(s.but(**overrides.get(s.name, {})) for s in self._settings)

    def signature(self, *, self_parameter: bool = False, var_keyword: str | None = "kwargs"):
        """An ``inspect.Signature`` over these settings (then ``**var_keyword``)."""
        parameters = [s.parameter() for s in self._settings]
        if self_parameter:
            parameters.insert(0, inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD))
        if var_keyword:
            parameters.append(inspect.Parameter(var_keyword, inspect.Parameter.VAR_KEYWORD))
        return inspect.Signature(parameters)


def arguments_table(settings: Iterable[Setting], indent: str = "") -> str:
    """The Markdown ``## Arguments`` table of ``settings`` (header and one row each)."""
    lines = [*TABLE_HEADER.split("\n"), *(s.row() for s in settings)]
    return "\n".join(indent + line if i else line for i, line in enumerate(lines))
