"""Tune the classical baselines: every fixed controller's gain factors, per scenario, same budget.

    python -m hexapod_env.train.tune_baselines --out runs/tune  # every controller x scenario
    python -m hexapod_env.train.tune_baselines --controller dynamic --scenario readme \
        --trials 100 --out runs/t

For each controller of :data:`hexapod_env.eval.protocol.CONTROLLERS` (kinematic only, dynamic
only, the paper's hybrid, the improved hybrid, the force-threshold switch; all in ``gains`` mode
with constant factors) and each scenario of :data:`hexapod_env.eval.protocol.STUDY_SCENARIOS`
(the law study's grid; ``--scenario`` names any of ``SCENARIOS``), a sweep
of the ``gains`` trainable of :mod:`hexapod_env.train.sweep` (Optuna TPE through Ray Tune)
searches that controller's own gain factors log-uniformly over [1/8, 8] (wider than the
``gains`` action's x4; the other law's factors stay 1), maximising the return on 3 training
seeds; the best is re-scored on 10 validation seeds and kept as
``baselines/tuned/<controller>-<scenario>.yaml`` (``hexapod_env.eval.evaluate --policy
tuned:<file>`` runs it). Every controller gets the same budget in a scenario (``--trials``,
default 100 for ``readme``, ``--grid-trials`` elsewhere). A pair whose file exists is skipped,
so the command resumes where it stopped. Every trial's episodes run whole in one compiled
call (:func:`hexapod_env.eval.scoring.score_gain_factors` through
:mod:`hexapod_env.fixed_episode`: bitwise the stepped episodes; docs/fixed_episodes.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from hexapod_env.cli import check_output_folder, require_extra
from hexapod_env.eval.protocol import (
    CONTROLLERS,
    SCENARIOS,
    STUDY_SCENARIOS,
    TUNED_DIR,
    TUNING_GAIN_RANGE,
    TUNING_TRAIN_SEEDS,
    TUNING_VALIDATION_SEEDS,
    controller_env_kwargs,
    tuned_path,
)
from hexapod_env.folder_files import atomic_write_text, copy_file_inside, remove_inside

__all__ = ["TRAIN_SEEDS", "VALIDATION_SEEDS", "main", "sweep_file", "tune"]

TRAIN_SEEDS = TUNING_TRAIN_SEEDS
VALIDATION_SEEDS = TUNING_VALIDATION_SEEDS


def sweep_file(controller: str, scenario: str, trials: int, seed: int = 0) -> dict:
    """The ``gains`` sweep (a :mod:`hexapod_env.train.sweep` file as a mapping) of one pair."""
    env_kwargs = controller_env_kwargs(controller, scenario)
    env_kwargs.pop("control_mode")
    searched = CONTROLLERS[controller]["gains"]
    from hexapod_env.controllers import GAIN_NAMES

    factors = {
        name: {"loguniform": [1.0 / TUNING_GAIN_RANGE, TUNING_GAIN_RANGE]}
        if name in searched
        else 1.0
        for name in GAIN_NAMES
    }
    return {
        "name": f"{controller}-{scenario}",
        "description": f"tuned {controller} controller, scenario {scenario}",
        "trainable": "gains",
        "metric": "return",
        "mode": "max",
        "num_samples": int(trials),
        "search": {"algorithm": "tpe", "seed": seed},
        "train_seeds": TRAIN_SEEDS,
        "validation_seeds": VALIDATION_SEEDS,
        "space": {"env_id": "HexapodLeg-v1", "env_kwargs": env_kwargs, "gain_factors": factors},
    }


def tune(
    controllers: list[str],
    scenarios: list[str],
    out: Path,
    trials: int,
    grid_trials: int,
    tuned_dir: Path = TUNED_DIR,
    max_concurrent: int | None = None,
) -> list[Path]:
    """Tune every (controller, scenario) pair without a kept file; returns the files written."""
    from hexapod_env.train.sweep import run_sweep

    written = []
    for scenario in scenarios:
        budget = trials if scenario == "readme" else grid_trials
        for controller in controllers:
            target = tuned_path(controller, scenario, tuned_dir)
            if target.exists():
                print(f"{target} exists: skipped")
                continue
            pair = f"{controller}-{scenario}"
            folder = out / pair
            out.mkdir(parents=True, exist_ok=True)
            remove_inside(out, pair)  # an interrupted search: start it again (a link: unlinked)
            folder.mkdir()
            config = out / f"{pair}.yaml"
            atomic_write_text(
                out, config.name, yaml.safe_dump(sweep_file(controller, scenario, budget))
            )
            command = (
                "python -m hexapod_env.train.tune_baselines "
                f"--controller {controller} --scenario {scenario} --trials {budget} "
                f"--grid-trials {budget}"
            )
            run_sweep(config, folder, max_concurrent=max_concurrent, command=command)
            from hexapod_env.baselines.tuned import load_tuned

            made = folder / "tuned" / f"{pair}.yaml"
            finished = load_tuned(made).search["trials"]
            if finished != budget:  # an interrupted search: never kept as the tuned baseline
                raise RuntimeError(
                    f"{controller}-{scenario}: {finished} of {budget} trials finished; "
                    f"not kept (run the command again to redo it)"
                )
            target.parent.mkdir(parents=True, exist_ok=True)
            copy_file_inside(folder, f"tuned/{pair}.yaml", target.parent, target.name)
            written.append(target)
    return written


def main(argv: list[str] | None = None) -> list[Path]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--controller", action="append", choices=list(CONTROLLERS))
    parser.add_argument("--scenario", action="append", choices=list(SCENARIOS))
    parser.add_argument("--trials", type=int, default=100, help="budget on the readme scenario")
    parser.add_argument("--grid-trials", type=int, default=30, help="budget on the others")
    parser.add_argument("--max-concurrent", type=int, help="trials at once")
    parser.add_argument("--tuned-dir", type=Path, default=TUNED_DIR)
    parser.add_argument("--out", type=Path, required=True, help="folder of the sweeps")
    args = parser.parse_args(argv)
    require_extra(parser, "sweep", ("ray", "optuna"))
    for name in ("trials", "grid_trials"):
        if not 1 <= getattr(args, name) <= 100:
            parser.error(f"--{name.replace('_', '-')} must be in 1..100 (the issue's budget)")
    controllers = args.controller or list(CONTROLLERS)
    scenarios = args.scenario or list(STUDY_SCENARIOS)
    missing = [
        (c, s)
        for s in scenarios
        for c in controllers
        if not tuned_path(c, s, args.tuned_dir).exists()
    ]
    if missing:  # both folders are written: checked before the first search, not after it
        check_output_folder(parser, "--out", args.out)
        check_output_folder(parser, "--tuned-dir", args.tuned_dir)
    return tune(
        controllers,
        scenarios,
        args.out,
        args.trials,
        args.grid_trials,
        args.tuned_dir,
        args.max_concurrent,
    )


if __name__ == "__main__":
    sys.exit(0 if main() is not None else 1)
