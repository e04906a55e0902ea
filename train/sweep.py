"""Sweeps on Ray Tune: many seeds, scenarios, hyperparameters and gain searches from one YAML.

    python -m hexapod_env.train.sweep --config train/sweeps/smoke.yaml --out runs/smoke
    python -m hexapod_env.train.sweep --config train/sweeps/smoke.yaml --out runs/smoke --resume
    hexapod-sweep --config train/sweeps/ppo_seeds.yaml --out runs/ppo_seeds --address auto

A sweep file (``train/sweeps/*.yaml``, see ``docs/sweeps.md``) names a trainable and a search
space:

* ``trainable: train`` -- each trial is one :func:`hexapod_env.train.train.train` run (same configs,
same
  held-out evaluation beside the built-in controller), reported to Tune at every evaluation with
  a complete checkpoint; space keys ``env_id``, ``control_mode``, ``algo``, ``seed``,
  ``timesteps``, ``eval_freq``, ``eval_episodes``, ``n_envs``, ``env_kwargs``,
  ``hyperparameters`` (merged over ``train/configs/<env>_<mode>_<algo>.yaml``).
* ``trainable: gains`` -- black-box tuning of the fixed controller: the 9 gain factors (default:
  each log-uniform over [1 / gain_range, gain_range]) and any env kwargs, scored on
  ``train_seeds`` with :func:`hexapod_env.eval.scoring.score_gain_factors`; the best is re-scored on
  ``validation_seeds`` and written with :func:`hexapod_env.baselines.tuned.save_tuned` to
  ``<out>/tuned/<name>.yaml`` (``hexapod_env.eval.evaluate --policy tuned:<file>`` runs it).

Values in the space are constants or Tune's samplers spelled as one-key mappings:
``{grid_search: [...]}``, ``{choice: [...]}``, ``{uniform: [lo, hi]}``,
``{loguniform: [lo, hi]}``, ``{quniform: [lo, hi, q]}``, ``{qloguniform: [lo, hi, q]}``,
``{randint: [lo, hi]}``, ``{qrandint: [lo, hi, q]}``, ``{lograndint: [lo, hi]}``,
``{randn: [mean, sd]}``. ``search.algorithm`` is ``grid`` / ``random`` (Tune's
``BasicVariantGenerator``), ``tpe`` or ``cmaes`` (Optuna's samplers through Tune's
``OptunaSearch``); ``scheduler: {type: asha, ...}`` adds Tune's ``ASHAScheduler``.

The whole file is checked before Ray starts: unknown keys, an empty search space, unknown
algorithms, control modes, hyperparameters or env kwargs (every candidate env is constructed
once) are a :class:`SweepError` that says what is allowed (:mod:`hexapod_env.train.sweep_file` holds
the file's schema, :mod:`hexapod_env.train.sweep_space` the samplers; this module runs a checked
sweep).

``--out`` holds ``sweep.yaml`` (the file as run), ``tune/`` (Ray Tune's experiment: results,
checkpoints, state for ``--resume``), ``trials/<trial id>/`` (each trial's ``trial.json``,
``starts.jsonl`` and, for ``train``, its :mod:`hexapod_env.train.train` run folder ``run/``), and at
the end ``tuned/<name>.yaml`` (gains) or ``aggregate/`` (train: :mod:`hexapod_env.eval.aggregate`).
A lock (``sweep.lock``, an OS lock the system frees when the driver dies, however it dies) keeps a
second driver out of a live sweep: a second ``--resume`` (or start) into it is refused with exit 2
before Ray starts. The folder's files are read and written with :mod:`hexapod_env.folder_files` (no
link followed, regular files only, atomic writes).
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
from pathlib import Path

import yaml

from hexapod_env.cli import check_output_folder, require_extra
from hexapod_env.folder_files import (
    FolderFileError,
    FolderLockedError,
    atomic_write_text,
    is_disk_full,
    kind_inside,
    lock_inside,
)
from hexapod_env.train.sweep_file import (
    SEARCH_ALGORITHMS,
    TRAINABLES,
    Sweep,
    SweepError,
    load_sweep,
    parse_sweep,
    read_sweep_yaml,
)
from hexapod_env.train.sweep_space import SAMPLERS, candidates, to_tune_space

__all__ = [
    "LOCK_FILE",
    "SAMPLERS",
    "SEARCH_ALGORITHMS",
    "TRAINABLES",
    "Sweep",
    "SweepError",
    "load_sweep",
    "lock_sweep",
    "main",
    "run_sweep",
    "to_tune_space",
]

EXPERIMENT = "tune"  # Ray Tune's experiment folder inside --out
LOCK_FILE = "sweep.lock"  # held by the driver of a live sweep


def lock_sweep(out: Path):
    """Hold the exclusive OS lock of sweep folder ``out`` (``sweep.lock``, freed by the OS when
    the process ends); returns the open lock file. A live sweep's lock is a SweepError."""
    try:
        return lock_inside(out, LOCK_FILE)
    except FolderLockedError as exc:
        raise SweepError(
            f"{out} is a live sweep: another hexapod_env.train.sweep (pid {exc.holder}) holds "
            "its lock; a second driver would mark its trials ERROR. Wait for it to finish (or "
            "stop it), then --resume; or use another --out"
        ) from None
    except FolderFileError as exc:
        raise SweepError(f"{exc}; the sweep folder cannot be locked: use another --out") from None


# --- running --------------------------------------------------------------------------------------
def _search_alg(sweep: Sweep):
    algorithm, seed = sweep.search["algorithm"], sweep.search.get("seed")
    if algorithm in ("grid", "random"):
        from ray.tune.search.basic_variant import BasicVariantGenerator

        # Tune applies max_concurrent_trials to a Searcher only, not to a generator passed in
        return BasicVariantGenerator(random_state=seed, max_concurrent=sweep.max_concurrent or 0)
    import optuna
    from ray.tune.search.optuna import OptunaSearch

    if algorithm == "tpe":
        sampler = optuna.samplers.TPESampler(seed=seed)
    else:
        sampler = optuna.samplers.CmaEsSampler(seed=seed)
    return OptunaSearch(sampler=sampler)


def _scheduler(sweep: Sweep):
    if sweep.scheduler is None:
        return None
    from ray.tune.schedulers import ASHAScheduler

    kwargs = {k: v for k, v in sweep.scheduler.items() if k != "type"}
    kwargs.setdefault("max_t", max(candidates(sweep.space["timesteps"])))
    kwargs.setdefault("grace_period", max(1, kwargs["max_t"] // 4))
    return ASHAScheduler(time_attr="timesteps", **kwargs)


def _trainable(sweep: Sweep, out: Path):
    from ray import tune

    from hexapod_env.train import trainables

    if sweep.trainable == "train":
        fn = tune.with_parameters(trainables.train_trial, out=str(out))
    else:
        fn = tune.with_parameters(
            trainables.gains_trial, out=str(out), train_seeds=list(sweep.train_seeds)
        )
    return tune.with_resources(fn, {"cpu": sweep.cpus_per_trial})


def _init_ray(address: str | None) -> bool:
    """Start a local Ray runtime (loopback, usage stats off: :mod:`hexapod_env.train.ray_runtime`)
    or attach to ``address``; True if this call did."""
    from hexapod_env.train.ray_runtime import start_ray

    return start_ray(address)


def run_sweep(
    config: str | Path | None,
    out: str | Path,
    address: str | None = None,
    num_samples: int | None = None,
    max_concurrent: int | None = None,
    resume: bool = False,
    aggregate: bool = True,
    command: str | None = None,
):
    """Run (or with ``resume`` continue) a sweep; returns Tune's ``ResultGrid``.

    Args:
        config: the sweep file (with ``resume`` optional: the copy in ``out`` is used).
        out: the sweep folder; its absolute path is Ray's ``storage_path``.
        address: a running Ray cluster (``"auto"`` or ``host:port``); None starts a local one
            on 127.0.0.1 with Ray's usage stats off (:mod:`hexapod_env.train.ray_runtime`; an
            explicit ``RAY_USAGE_STATS_ENABLED=1`` turns them back on). Attaching changes nothing.
        num_samples, max_concurrent: override the file's values.
        resume: continue the sweep in ``out`` with ``Tuner.restore``: finished trials are kept,
            unfinished and errored ones continue from their last checkpoint.
        aggregate: for ``train`` sweeps, run :mod:`hexapod_env.eval.aggregate` at the end.
        command: the command line recorded as provenance of a tuned-baseline file.
    """
    from hexapod_env.train.ray_runtime import local_runtime_environment

    local_runtime_environment(address)  # before the first import of Ray (it reads it then)
    out = Path(out).resolve()
    if resume:
        if not out.is_dir() or kind_inside(out, "sweep.yaml") is None:
            raise SweepError(f"--resume: {out} holds no sweep (no sweep.yaml)")
    else:
        if config is None:
            raise SweepError("--config is required (unless --resume)")
        sweep = load_sweep(config)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SweepError(f"--out {out} cannot be created ({exc.strerror})") from None
    lock = lock_sweep(out)  # held until this driver ends: no second driver in a live sweep
    try:
        return _run_locked(
            None if resume else sweep,
            out,
            config=config,
            address=address,
            num_samples=num_samples,
            max_concurrent=max_concurrent,
            aggregate=aggregate,
            command=command,
        )
    finally:
        lock.close()


def _run_locked(sweep: Sweep | None, out: Path, *, config, address, num_samples, max_concurrent,
                aggregate, command):  # fmt: skip
    """:func:`run_sweep` once the folder is locked (``sweep`` None: resume the one in it)."""
    resume = sweep is None
    saved = out / "sweep.yaml"
    experiment = out / EXPERIMENT
    if resume:
        for name in (EXPERIMENT, "trials", "tuned", "aggregate"):  # written by Ray and trials
            kind = kind_inside(out, name)
            if kind not in (None, "dir"):
                raise SweepError(
                    f"--resume: {out / name} is a {kind}, not a folder; a sweep folder holds "
                    "no links: remove it or use another --out"
                )
        sweep = parse_sweep(read_sweep_yaml(out, "sweep.yaml"), source=str(saved))
        if config is not None:
            asked = load_sweep(config)
            if asked.to_dict() != sweep.to_dict():
                raise SweepError(
                    f"--resume: {config} differs from the sweep in {saved}; resume without "
                    "--config or with the same file, or use another --out"
                )
    elif kind_inside(out, EXPERIMENT) is not None or kind_inside(out, "sweep.yaml") is not None:
        raise SweepError(f"{out} already holds a sweep; pass --resume or choose another --out")
    if num_samples is not None:
        sweep.num_samples = num_samples
    if max_concurrent is not None:
        sweep.max_concurrent = max_concurrent
    if not resume:
        atomic_write_text(out, "sweep.yaml", yaml.safe_dump(sweep.to_dict(), sort_keys=False))
    from ray import tune

    started = _init_ray(address)
    try:
        trainable = _trainable(sweep, out)
        if resume:
            if not tune.Tuner.can_restore(str(experiment)):
                raise SweepError(f"--resume: no Tune experiment state in {experiment}")
            tuner = tune.Tuner.restore(
                str(experiment), trainable, resume_unfinished=True, resume_errored=True
            )
        else:
            tuner = tune.Tuner(
                trainable,
                param_space=to_tune_space(sweep.space),
                tune_config=tune.TuneConfig(
                    metric=sweep.metric,
                    mode=sweep.mode,
                    search_alg=_search_alg(sweep),
                    scheduler=_scheduler(sweep),
                    num_samples=sweep.num_samples,
                    max_concurrent_trials=sweep.max_concurrent,
                ),
                run_config=tune.RunConfig(
                    name=EXPERIMENT,
                    storage_path=str(out),
                    failure_config=tune.FailureConfig(max_failures=sweep.max_failures),
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=sweep.checkpoints_to_keep),
                    verbose=1,
                ),
            )
        results = tuner.fit()
    finally:
        if started:
            import ray

            ray.shutdown()
    errors = [r.error for r in results if r.error is not None]
    if errors:
        print(f"{len(errors)} of {len(results)} trials failed: {errors[0]}", file=sys.stderr)
    if sweep.trainable == "gains":
        write_tuned(sweep, results, out, command)
    elif aggregate and not errors:
        from hexapod_env.eval.aggregate import aggregate_sweep

        agg = sweep.aggregate
        aggregate_sweep(
            out,
            episodes=int(agg.get("episodes", 20)),
            seed=int(agg.get("seed", 20_000)),
            model=agg.get("model", "best"),
            tuned=agg.get("tuned"),
            reps=int(agg.get("reps", 2000)),
            task_bootstrap=bool(agg.get("task_bootstrap", False)),
        )
    return results


def write_tuned(sweep: Sweep, results, out: Path, command: str | None = None) -> Path:
    """Re-score the best gains trial on the validation seeds and write ``tuned/<name>.yaml``."""
    from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
    from hexapod_env.eval.scoring import score_gain_factors

    finished = [r for r in results if r.error is None and r.metrics.get(sweep.metric) is not None]
    if not finished:
        raise SweepError("no gains trial finished: nothing to write")
    best = results.get_best_result(metric=sweep.metric, mode=sweep.mode, filter_nan_and_inf=True)
    config = best.config
    env_kwargs = {**config["env_kwargs"], "control_mode": "gains"}
    factors = {k: float(v) for k, v in config["gain_factors"].items()}
    validation = score_gain_factors(config["env_id"], env_kwargs, factors, sweep.validation_seeds)
    baseline = TunedBaseline(
        name=sweep.name,
        env_id=config["env_id"],
        env_kwargs=env_kwargs,
        gain_factors=factors,
        search={
            "sampler": sweep.search["algorithm"],
            "sampler_seed": sweep.search.get("seed"),
            "trials": len(finished),
            "train_seeds": list(sweep.train_seeds),
            "validation_seeds": list(sweep.validation_seeds),
            "objective": {"metric": sweep.metric, "mode": sweep.mode},
            "train_score": float(best.metrics[sweep.metric]),
            "engine": "ray.tune",
        },
        validation=validation,
        provenance={
            "command": command or f"python -m hexapod_env.train.sweep --out {out.name}",
            "commit": _commit(),
        },
    )
    path = save_tuned(baseline, out / "tuned" / f"{sweep.name}.yaml", folder=out)
    print(
        f"best of {len(finished)} trials: {sweep.metric} {best.metrics[sweep.metric]:.4g} on "
        f"train seeds, {validation.get(sweep.metric, float('nan')):.4g} on validation seeds; "
        f"wrote {path}"
    )
    return path


def _commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str] | None = None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--config", help="sweep file, or a shipped one by name (smoke, gains_tpe, ppo_seeds)"
    )
    parser.add_argument("--out", type=Path, required=True, help="sweep folder (storage_path)")
    parser.add_argument(
        "--address",
        help="attach to a running Ray cluster ('auto', host:port); without it a local runtime "
        "starts on 127.0.0.1 with Ray's usage stats off (RAY_USAGE_STATS_ENABLED=1 turns them on)",
    )
    parser.add_argument("--num-samples", type=int, help="override the file's num_samples")
    parser.add_argument("--max-concurrent", type=int, help="trials at once (override)")
    parser.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    parser.add_argument(
        "--no-aggregate", action="store_true", help="no hexapod_env.eval.aggregate at the end"
    )
    args = parser.parse_args(argv)
    require_extra(parser, "sweep", ("ray", "optuna"))
    from hexapod_env.train.ray_runtime import local_runtime_environment

    local_runtime_environment(args.address)  # loopback, no usage stats, before Ray is imported
    for flag in ("num_samples", "max_concurrent"):
        if getattr(args, flag) is not None and getattr(args, flag) < 1:
            parser.error(f"--{flag.replace('_', '-')} must be >= 1")
    check_output_folder(parser, "--out", args.out)  # before Ray starts
    argv_used = sys.argv[1:] if argv is None else argv
    command = "python -m hexapod_env.train.sweep " + " ".join(shlex.quote(a) for a in argv_used)
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    try:
        results = run_sweep(
            args.config,
            args.out,
            address=args.address,
            num_samples=args.num_samples,
            max_concurrent=args.max_concurrent,
            resume=args.resume,
            aggregate=not args.no_aggregate,
            command=command,
        )
    except SweepError as exc:
        parser.exit(2, f"error: {exc}\n")
    except OSError as exc:
        if is_disk_full(exc):  # during the sweep: what stopped it; Tune's state stays resumable
            parser.exit(1, f"error: {exc}; what Tune saved is kept: --resume once there is space\n")
        if isinstance(exc, FolderFileError):
            parser.exit(2, f"error: {exc}\n")
        raise
    if any(r.error is not None for r in results):
        parser.exit(1, "error: some trials failed (see above)\n")
    return results


if __name__ == "__main__":
    main()
