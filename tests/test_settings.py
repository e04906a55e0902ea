"""One declaration per setting (hexapod_env.settings): the envs' signatures, docs and checks
follow the declarations mechanically, and a new declaration reaches both envs by itself."""

from __future__ import annotations

import dataclasses
import inspect
import math
import pickle

import gymnasium as gym
import pytest

import hexapod_env
from hexapod_env import scenario
from hexapod_env.envs import HexapodEnv, HexapodLegEnv
from hexapod_env.scenario import RealismField, Scenario, scenario_class
from hexapod_env.settings import (
    Choice,
    Flag,
    Int,
    Number,
    Optional,
    Setting,
    Settings,
    Span,
    Text,
    Unchecked,
    arguments_table,
)

# every registered version: the class, and the kwargs its registration adds (a previous version's
# behaviour, hexapod_env.registration.PREVIOUS_BEHAVIOUR)
ENTRY_CLASSES = {
    env_id: HexapodLegEnv if env_id.startswith("HexapodLeg") else HexapodEnv
    for env_id in hexapod_env.ENV_IDS
}
REGISTERED = {env_id: dict(gym.spec(env_id).kwargs) for env_id in hexapod_env.ENV_IDS}
FAST = {
    env_id: {"walk_time": 1.5} for env_id in ENTRY_CLASSES if ENTRY_CLASSES[env_id] is HexapodEnv
}


def _bad_values(rule) -> list:
    """Values ``rule`` refuses (none for an unchecked setting)."""
    if isinstance(rule, Optional):
        return _bad_values(rule.rule)
    if isinstance(rule, Number):
        below = rule.minimum if rule.strict else rule.minimum - 1.0
        return ["bad", True, *([below] if math.isfinite(rule.minimum) else [])]
    if isinstance(rule, Int):
        return [1.5, rule.minimum - 1]
    if isinstance(rule, Text):
        return [3]
    if isinstance(rule, (Choice, Flag, RealismField)):
        return ["bad"]
    if isinstance(rule, Span):
        return [3.0, (rule.high, rule.low - 1.0), *([None] if rule.required else [])]
    assert isinstance(rule, Unchecked), rule
    return []


def _declared_message(setting: Setting, value) -> str:
    with pytest.raises(ValueError) as caught:
        setting.check(value)
    return str(caught.value)


def _cases():
    for env_id, cls in ENTRY_CLASSES.items():
        for setting in cls.ARGUMENTS:
            for value in _bad_values(setting.rule):
                yield pytest.param(env_id, setting, value, id=f"{env_id}-{setting.name}={value!r}")


# --- the envs follow their declarations ----------------------------------------------------------
@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_the_signature_is_the_declarations(env_id):
    cls = ENTRY_CLASSES[env_id]
    for signature in (inspect.signature(cls), inspect.signature(cls.__init__)):
        parameters = dict(signature.parameters)
        parameters.pop("self", None)
        assert list(parameters) == [*cls.ARGUMENTS.names(), "kwargs"]
        assert parameters.pop("kwargs").kind is inspect.Parameter.VAR_KEYWORD
        for setting in cls.ARGUMENTS:
            p = parameters[setting.name]
            assert (p.default, p.annotation) == (setting.default, setting.annotation), p
            assert p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_every_shared_setting_is_the_declared_one_or_the_envs_override(env_id):
    cls = ENTRY_CLASSES[env_id]
    overrides = cls.SCENARIO_OVERRIDES
    for declared in scenario.SETTINGS:  # every scenario setting, in declaration order
        setting = cls.ARGUMENTS[declared.name]
        assert setting.default == overrides.get(declared.name, {}).get("default", declared.default)
        assert setting.rule == declared.rule and setting.doc.startswith(declared.doc)
    scenario_names = [n for n in cls.ARGUMENTS.names() if n in scenario.SETTINGS]
    assert sorted(scenario_names, key=scenario.SETTINGS.names().index) == scenario_names


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_the_docstring_table_is_the_declarations(env_id):
    cls = ENTRY_CLASSES[env_id]
    assert "{arguments}" not in cls.__doc__
    assert arguments_table(cls.ARGUMENTS, indent="    ") in cls.__doc__
    rows = [line.strip() for line in cls.__doc__.splitlines() if line.strip().startswith("| `")]
    for setting in cls.ARGUMENTS:
        assert setting.row() in rows, setting.name
        assert f"| `{setting.name}` | {setting.annotation.replace('|', 'or')} |" in setting.row()


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_gym_make_takes_every_declared_setting_at_its_default(env_id):
    cls = ENTRY_CLASSES[env_id]
    kwargs = {**cls.ARGUMENTS.defaults(), **REGISTERED[env_id], **FAST.get(env_id, {})}
    env = gym.make(env_id, **kwargs).unwrapped
    assert env._ezpickle_kwargs == kwargs
    plain = gym.make(env_id, **FAST.get(env_id, {})).unwrapped
    assert env.scenario == plain.scenario and vars(env.arguments) == vars(plain.arguments)
    clone = pickle.loads(pickle.dumps(env))
    assert clone._ezpickle_kwargs == kwargs and clone.scenario == env.scenario


@pytest.mark.parametrize(("env_id", "setting", "value"), list(_cases()))
def test_a_bad_value_raises_the_declared_message(env_id, setting, value):
    message = _declared_message(setting, value)
    assert message.startswith(setting.name + " must ")
    with pytest.raises(ValueError) as caught:
        gym.make(env_id, **{setting.name: value})
    assert str(caught.value) == message


def test_unknown_kwargs_are_refused_as_before():
    for env_id in hexapod_env.ENV_IDS:
        with pytest.raises(TypeError, match=r"MujocoEnv.__init__\(\) got an unexpected keyword"):
            gym.make(env_id, colour="red")


# --- the scenario is its declarations ------------------------------------------------------------
def test_the_scenario_fields_are_the_declarations():
    fields = dataclasses.fields(Scenario)
    assert tuple(f.name for f in fields) == Scenario.names() == scenario.SETTINGS.names()
    for f, setting in zip(fields, scenario.SETTINGS, strict=True):
        assert (f.default, f.type) == (setting.default, setting.annotation)
    assert Scenario().to_kwargs() == scenario.SETTINGS.defaults()


@pytest.mark.parametrize("setting", list(scenario.SETTINGS), ids=lambda s: s.name)
def test_the_scenario_checks_each_value_by_its_declaration(setting):
    for value in _bad_values(setting.rule):
        with pytest.raises(ValueError) as caught:
            Scenario(**{setting.name: value})
        assert str(caught.value) == _declared_message(setting, value)


# --- a new declaration reaches everything with nothing else edited -------------------------------
WIND = Setting("wind_speed", 0.0, "a steady wind", Number(0.0, False, 5.0), "m/s", "wind")
GUST = Setting("gust_factor", 1.0, "pushes x this factor", Number(0.0, True), group="push")


@pytest.fixture(scope="module")
def windy_scenario():
    return scenario_class(Settings((*scenario.SETTINGS, WIND, GUST)), name="WindyScenario")


def test_a_new_declaration_is_a_scenario_field(windy_scenario):
    assert windy_scenario.names() == (*Scenario.names(), "wind_speed", "gust_factor")
    assert windy_scenario().wind_speed == 0.0 and windy_scenario(wind_speed=2).wind_speed == 2.0
    assert isinstance(windy_scenario(wind_speed=2).wind_speed, float)
    with pytest.raises(ValueError, match=r"^wind_speed must be finite and in \[0, 5\], got 6.0$"):
        windy_scenario(wind_speed=6)
    assert windy_scenario.from_kwargs({"gust_factor": 2.0}).to_kwargs()["gust_factor"] == 2.0


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_a_new_declaration_reaches_both_envs(env_id, windy_scenario):
    base = ENTRY_CLASSES[env_id]
    windy = type(f"Windy{base.__name__}", (base,), {"SCENARIO": windy_scenario})
    for signature in (inspect.signature(windy), inspect.signature(windy.__init__)):
        names = list(signature.parameters)
        assert signature.parameters["wind_speed"].default == 0.0
        assert signature.parameters["gust_factor"].annotation == "float"
        # an unnamed group after the scenario's last group, a known one with its group
        assert names.index("wind_speed") == names.index("ground_damping_range") + 1
        assert names.index("gust_factor") == names.index("push_target") + 1
    assert WIND.row() in windy.__doc__ and GUST.row() in windy.__doc__
    assert "wind_speed" not in inspect.signature(base).parameters  # the env itself unchanged
    assert WIND.row() not in base.__doc__
    env = windy(wind_speed=2.5, **FAST.get(env_id, {}))
    assert env.scenario.wind_speed == 2.5 and env._ezpickle_kwargs["wind_speed"] == 2.5
    with pytest.raises(ValueError, match=r"^wind_speed must be finite and in \[0, 5\]"):
        windy(wind_speed=-1.0)


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_grouped_configs_give_the_flat_kwargs(env_id):
    cls = ENTRY_CLASSES[env_id]
    config = cls.default_config()
    assert {"terrain", "push", "reward", "realism", "controller"} <= set(config)
    assert cls.config_kwargs(config) == cls.ARGUMENTS.defaults()
    kwargs = cls.config_kwargs({"push": {"push_force": 5.0}, "reward": {"energy_weight": 0.0}})
    env = gym.make(env_id, **kwargs, **FAST.get(env_id, {})).unwrapped
    assert env.scenario.push_force == 5.0 and env.task.energy_weight == 0.0
    with pytest.raises(TypeError, match="unknown settings \\['push_force'\\] in group 'reward'"):
        cls.config_kwargs({"reward": {"push_force": 5.0}})
    with pytest.raises(TypeError, match="unknown settings group 'colour'"):
        cls.config_kwargs({"colour": {}})


# --- the declaration type ------------------------------------------------------------------------
def test_a_setting_checks_its_default_and_an_override_keeps_its_rule():
    with pytest.raises(ValueError, match="x must be finite"):
        Setting("x", -1.0, "a number", Number())
    with pytest.raises(ValueError, match="identifier"):
        Setting("not a name", 0.0, "a number", Number())
    shared = Setting("x", 1.0, "a number", Number(), "m")
    mine = shared.but(default=2.0, note="here it is two")
    assert (mine.default, mine.doc, mine.rule) == (2.0, "a number; here it is two", shared.rule)
    with pytest.raises(ValueError, match="declared twice"):
        Settings((shared, mine))
    with pytest.raises(ValueError, match="undeclared"):
        Settings((shared,)).but({"y": {"default": 1.0}})


def test_rules_say_what_they_allow():
    assert Number(0, True).allowed() == "(0, inf)"
    assert Number(0, False, 1.0, True).allowed() == "[0, 1)"
    assert Int(0, 100).allowed() == "[0, 100]" and Int(1).allowed() == ">= 1"
    assert Optional(Choice(("a", "b"))).allowed() == 'None or `"a"`, `"b"`'
    assert Span(-1, 1).allowed() == "None or (lo, hi), -1 <= lo <= hi <= 1"
    assert Optional(Number()).annotation == "float | None"
    assert Span(0, 3, required=True).annotation == "tuple[float, float]"
    assert Span(0, 3)("r", [1, 2]) == (1.0, 2.0) and Flag()("f", True) is True
