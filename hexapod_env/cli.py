"""Command-line helpers the project's scripts share (``--env-kwarg KEY=VALUE``, the extras a
command needs, seeds in range, output folders that can be written): each check is an argparse
error (exit 2) before the command does any work."""

from __future__ import annotations

import argparse
import importlib.util
import os
import tempfile
from pathlib import Path

import yaml

__all__ = [
    "EXTRAS",
    "SEED_MAX",
    "check_output_folder",
    "check_seed",
    "missing_modules",
    "output_folder_problem",
    "parse_env_kwarg",
    "require_extra",
    "seed_problem",
]

# numpy's legacy seed (np.random.seed, which SB3's set_random_seed calls) takes [0, 2**32 - 1];
# gymnasium's reset(seed=...) takes any integer >= 0: every seed a command uses stays in both
SEED_MAX = 2**32 - 1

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


def seed_problem(flag: str, seed: int, count: int = 1) -> str | None:
    """Why the seeds ``seed .. seed + count - 1`` of ``flag`` cannot be used (None: they can):
    each must be in [0, :data:`SEED_MAX`]."""
    last = seed + max(count, 1) - 1
    if seed >= 0 and last <= SEED_MAX:
        return None
    span = f" (with {count} seeds the last is {last})" if count > 1 and seed >= 0 else ""
    return (
        f"{flag} {seed}{span}: seeds must be in [0, {SEED_MAX}] = [0, 2**32 - 1], the range "
        "numpy's and Stable-Baselines3's seeding accept"
    )


def check_seed(parser: argparse.ArgumentParser, flag: str, seed: int, count: int = 1) -> None:
    """An argparse error (exit 2) if a seed of ``seed .. seed + count - 1`` is out of range."""
    problem = seed_problem(flag, seed, count)
    if problem:
        parser.error(problem)


def output_folder_problem(flag: str, path: str | Path) -> str | None:
    """Why ``path`` cannot be the folder a command writes into (None: it can): it exists and is
    not a folder, a parent of it is a file, or its nearest existing folder cannot be written in
    (tested by creating and removing a probe file there, which works for root too; nothing is
    left behind, no folder is created)."""
    path = Path(path)
    probe_dir = Path(os.path.abspath(path))
    while not os.path.lexists(probe_dir):  # the nearest existing ancestor
        probe_dir = probe_dir.parent
    if not probe_dir.is_dir():
        what = (
            "exists and is not a folder"
            if probe_dir == Path(os.path.abspath(path))
            else f"cannot be created: {probe_dir} is a file, not a folder"
        )
        return f"{flag} {path} {what}"
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-probe-", dir=probe_dir)
    except OSError as exc:
        reason = exc.strerror or exc
        return f"{flag} {path} is not writable (a file cannot be created in {probe_dir}: {reason})"
    os.close(fd)
    os.unlink(probe)
    return None


def check_output_folder(parser: argparse.ArgumentParser, flag: str, path: str | Path) -> None:
    """An argparse error (exit 2) if ``path`` cannot be the folder a command writes into."""
    problem = output_folder_problem(flag, path)
    if problem:
        parser.error(problem)
