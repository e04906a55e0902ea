"""Command-line helpers the project's scripts share (``--env-kwarg KEY=VALUE``, the extras a
command needs, seeds in range, output folders that can be written): each check is an argparse
error (exit 2) before the command does any work. Also the console scripts of ``pyproject.toml``
(:data:`COMMANDS`: ``hexapod-evaluate`` runs ``python -m hexapod_env.eval.evaluate``, ...) and
``hexapod-config-path``, which prints a shipped rl-zoo3 config's path for ``-conf``."""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import yaml

__all__ = [
    "COMMANDS",
    "CONFIG_PACKAGE",
    "EXTRAS",
    "SEED_MAX",
    "check_output_folder",
    "check_seed",
    "config_names",
    "config_path",
    "find_config",
    "missing_modules",
    "output_folder_problem",
    "parse_env_kwarg",
    "require_extra",
    "run_command",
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


# console script (pyproject.toml [project.scripts]) -> the module whose main() it runs; the module
# is imported only when its command runs (this module sits below them all)
COMMANDS = {
    "hexapod-evaluate": "hexapod_env.eval.evaluate",
    "hexapod-train": "hexapod_env.train.train",
    "hexapod-convert-run": "hexapod_env.train.convert_run",
    "hexapod-sweep": "hexapod_env.train.sweep",
    "hexapod-tune": "hexapod_env.train.tune_baselines",
    "hexapod-aggregate": "hexapod_env.eval.aggregate",
    "hexapod-law-study": "hexapod_env.eval.studies.law_study",
    "hexapod-reproduce-paper": "hexapod_env.eval.studies.reproduce_paper",
    "hexapod-bench": "hexapod_env.eval.studies.bench",
    "hexapod-render-walk": "hexapod_env.eval.studies.render_walk",
    "hexapod-physics-report": "hexapod_env.eval.studies.physics_report",
    "hexapod-extenics": "hexapod_env.eval.studies.extenics",
}
# the package whose configs/ folder holds the shipped rl-zoo3 hyperparameter files
CONFIG_PACKAGE = "hexapod_env.train"


def run_command(module: str, argv: Sequence[str] | None = None) -> int:
    """Run ``module``'s ``main(argv)`` as a console script: its exit status (0 unless it returns
    an int; the commands' ``main`` return their results, which are not exit statuses)."""
    status = importlib.import_module(module).main(None if argv is None else list(argv))
    return status if isinstance(status, int) and not isinstance(status, bool) else 0


def _command(script: str) -> Callable[[], int]:
    def entry() -> int:
        return run_command(COMMANDS[script])

    entry.__name__ = entry.__qualname__ = script.removeprefix("hexapod-").replace("-", "_")
    entry.__doc__ = f"``{script}``: ``python -m {COMMANDS[script]}``."
    return entry


evaluate = _command("hexapod-evaluate")
train = _command("hexapod-train")
convert_run = _command("hexapod-convert-run")
sweep = _command("hexapod-sweep")
tune = _command("hexapod-tune")
aggregate = _command("hexapod-aggregate")
law_study = _command("hexapod-law-study")
reproduce_paper = _command("hexapod-reproduce-paper")
bench = _command("hexapod-bench")
render_walk = _command("hexapod-render-walk")
physics_report = _command("hexapod-physics-report")
extenics = _command("hexapod-extenics")


def _config_dir() -> Path:
    spec = importlib.util.find_spec(CONFIG_PACKAGE)
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError(f"{CONFIG_PACKAGE} is not installed")
    return Path(next(iter(spec.submodule_search_locations))) / "configs"


def config_names() -> list[str]:
    """The shipped rl-zoo3 configs by name (``HexapodLeg-v1_gains_ppo``, ...)."""
    return sorted(p.stem for p in _config_dir().glob("*.yaml"))


def find_config(name: str) -> Path:
    """The path of the shipped rl-zoo3 config ``name`` (with or without ``.yaml``), found from
    any folder; a :class:`ValueError` naming the shipped ones when there is none."""
    stem = name.removesuffix(".yaml")
    names = config_names()
    if stem not in names:
        raise ValueError(
            f"no shipped rl-zoo3 config {name!r}; the shipped ones: {', '.join(names)}"
        )
    return _config_dir() / f"{stem}.yaml"


def config_path(argv: Sequence[str] | None = None) -> int:
    """``hexapod-config-path NAME``: print the path of a shipped rl-zoo3 config, for rl-zoo3's
    ``-conf`` from any folder (``--list``: the names)."""
    parser = argparse.ArgumentParser(
        prog="hexapod-config-path",
        description="Print the path of a shipped rl-zoo3 config (for rl-zoo3's -conf).",
        epilog='example: python -m rl_zoo3.train --algo ppo --env HexapodLeg-v1 -conf "$('
        'hexapod-config-path HexapodLeg-v1_gains_ppo)" --gym-packages hexapod_env',
    )
    parser.add_argument("name", nargs="?", help="e.g. HexapodLeg-v1_gains_ppo")
    parser.add_argument("--list", action="store_true", help="print the shipped names")
    args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
    if args.list:
        print("\n".join(config_names()))
        return 0
    if not args.name:
        parser.error("give a config name (--list prints them)")
    try:
        print(find_config(args.name))
    except ValueError as exc:
        parser.error(str(exc))
    return 0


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
