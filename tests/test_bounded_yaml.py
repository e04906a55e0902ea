"""hexapod_env.bounded_yaml: YAML from untrusted files, its depth and expanded size bounded before
anything is built."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from hexapod_env.bounded_yaml import YamlLimitError, load_yaml

ROOT = Path(__file__).resolve().parents[1]


def alias_bomb(levels: int = 9, width: int = 9) -> str:
    """``width ** levels`` values in a few hundred bytes (each level repeats the one below)."""
    lines = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


@pytest.mark.timeout(20)
def test_an_alias_bomb_is_refused_before_it_is_expanded():
    start = time.perf_counter()
    with pytest.raises(YamlLimitError, match="once its aliases are expanded"):
        load_yaml(alias_bomb())
    assert time.perf_counter() - start < 1.0
    assert isinstance(YamlLimitError("x"), yaml.YAMLError)  # reported as any YAML error


def test_deep_nesting_is_refused_not_a_recursion_error():
    with pytest.raises(RecursionError):
        yaml.safe_load("a: " + "[" * 5000 + "]" * 5000)  # what plain safe_load does
    with pytest.raises(YamlLimitError, match="nested deeper than 32 levels"):
        load_yaml("a: " + "[" * 5000 + "]" * 5000)
    assert load_yaml("a: " + "[" * 20 + "]" * 20, max_depth=32)["a"]


def test_an_alias_inside_its_own_anchor_is_refused():
    with pytest.raises(YamlLimitError, match="its own anchor"):
        load_yaml("a: &a [1, *a]")


def test_ordinary_files_read_as_safe_load_reads_them():
    files = [
        *(ROOT / "baselines" / "tuned").glob("*.yaml"),
        *(ROOT / "train" / "sweeps").glob("*.yaml"),
        *(ROOT / "train" / "configs").glob("*.yaml"),
    ]
    assert len(files) > 30
    for path in files:
        assert load_yaml(path.read_text()) == yaml.safe_load(path.read_text()), path
    assert load_yaml("x: &x {a: 1}\ny: *x\nz:\n  <<: *x\n  b: 2") == {
        "x": {"a": 1},
        "y": {"a": 1},
        "z": {"a": 1, "b": 2},
    }
    with pytest.raises(yaml.YAMLError):  # unsafe tags stay refused
        load_yaml("!!python/object/apply:os.system ['true']")
