"""Command-line helpers the project's scripts share (``--env-kwarg KEY=VALUE``)."""

from __future__ import annotations

import argparse

import yaml

__all__ = ["parse_env_kwarg"]


def parse_env_kwarg(item: str, parser: argparse.ArgumentParser) -> tuple[str, object]:
    """``KEY=VALUE`` of an ``--env-kwarg`` flag as (key, value), the value read as YAML
    (``0.5`` a float, ``[0, 2]`` a list, ``rough`` a string); a bad item is an argparse error
    (exit 2) that names it."""
    key, sep, value = item.partition("=")
    if not sep or not key:
        parser.error(f"--env-kwarg needs KEY=VALUE, got {item!r}")
    try:
        return key, yaml.safe_load(value)
    except yaml.YAMLError:
        parser.error(f"--env-kwarg {item!r}: the value is not a YAML scalar")
