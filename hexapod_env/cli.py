"""Command-line helpers the project's scripts share (``--env-kwarg KEY=VALUE``, the extras a
command needs)."""

from __future__ import annotations

import argparse
import importlib.util

import yaml

__all__ = ["EXTRAS", "missing_modules", "parse_env_kwarg", "require_extra"]

# the optional extras of pyproject.toml and the modules a command needs from each
EXTRAS = {
    "sweep": ("ray", "optuna", "rliable"),
    "video": ("imageio", "imageio_ffmpeg"),
    "clients": ("rl_zoo3", "sb3_contrib", "skrl"),
}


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


def missing_modules(modules) -> list[str]:
    """The names of ``modules`` that cannot be imported here."""
    return [m for m in modules if importlib.util.find_spec(m) is None]


def require_extra(parser: argparse.ArgumentParser, extra: str, modules=None) -> None:
    """Before a command does any work: if a module it needs from the ``extra`` is missing, an
    argparse error (exit 2) that names the extra and the line that installs it."""
    missing = missing_modules(EXTRAS[extra] if modules is None else modules)
    if missing:
        parser.error(
            f"this command needs the {extra!r} extra ({', '.join(missing)} not installed): "
            f'pip install "hexapod_env[{extra}]" (in a checkout: pip install -e ".[{extra}]")'
        )
