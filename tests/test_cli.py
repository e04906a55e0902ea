"""The scripts' shared --env-kwarg parsing (hexapod_env.cli)."""

import argparse

import pytest

from hexapod_env.cli import parse_env_kwarg


def test_values_are_read_as_yaml():
    parser = argparse.ArgumentParser()
    assert parse_env_kwarg("payload_kg=12", parser) == ("payload_kg", 12)
    assert parse_env_kwarg("terrain=rough", parser) == ("terrain", "rough")
    assert parse_env_kwarg("payload_range=[0, 2]", parser) == ("payload_range", [0, 2])
    assert parse_env_kwarg("a=b=c", parser) == ("a", "b=c")


@pytest.mark.parametrize(
    "item, match", [("nokey", "needs KEY=VALUE"), ("=1", "needs KEY=VALUE"), ("x=[1", "not a YAML")]
)
def test_bad_items_are_argparse_errors_naming_them(item, match, capsys):
    with pytest.raises(SystemExit) as exit_info:
        parse_env_kwarg(item, argparse.ArgumentParser())
    assert exit_info.value.code == 2
    assert match in capsys.readouterr().err
