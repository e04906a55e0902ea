"""Statistics of a sweep: every trained model and the fixed controllers on the same test seeds.

    python -m hexapod_env.eval.aggregate runs/ppo_seeds
    python -m hexapod_env.eval.aggregate runs/ppo_seeds --tuned runs/gains_tpe/tuned/gains_tpe.yaml

For the ``train`` sweep in the folder (:mod:`hexapod_env.train.sweep`) a *configuration* is a
trial's config without its training ``seed``; each configuration's trained models (``--model best``:
selected on the validation seeds, or ``final``) are tested on the same ``--episodes`` test seeds
(``--seed``, ``--seed`` + 1, ...; default 20 episodes from 20000, seeds neither training nor model
selection used), beside the built-in controller and every ``--tuned`` fixed-gain baseline on the
same seeds and scenario, all through :func:`hexapod_env.eval.evaluate.evaluate`.

Per entry and metric (the keys of :func:`hexapod_env.eval.metrics.flatten_metrics`) it reports the
interquartile mean (``rliable.metrics.aggregate_iqm``) over the score matrix (runs x test
episodes: runs are the training seeds, one run for a fixed controller) and its 95 % stratified
bootstrap confidence interval (``rliable.library.get_interval_estimates``: runs resampled within
each test episode; ``--task-bootstrap`` also resamples the episodes, so a fixed controller's
interval reflects the episodes too). A fixed controller is one deterministic run, so without
``--task-bootstrap`` its interval is its point.

Writes ``<folder>/aggregate/`` (or ``--out``): ``aggregate.csv`` (one row per entry and
metric), ``aggregate.json`` (the same with the per-episode scores and the test seeds) and
``aggregate.png`` (IQM and interval of the headline metrics), each atomically. The sweep
folder's files are read with :mod:`hexapod_env.folder_files`: a trial folder, run record or
model reached through a link, or not a regular file, is left out with a warning.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from hexapod_env.cli import require_extra
from hexapod_env.eval.metrics import jsonable
from hexapod_env.eval.protocol import BUILTIN, TEST_SEED
from hexapod_env.folder_files import (
    FolderFileError,
    atomic_write,
    atomic_write_text,
    is_disk_full,
    kind_inside,
    list_inside,
    make_dirs_inside,
    read_json_inside,
)

__all__ = [
    "HEADLINE_METRICS",
    "AggregateError",
    "aggregate_sweep",
    "collect_trials",
    "interval_estimates",
    "main",
]

HEADLINE_METRICS = ("return", "x/mean_mm", "z/mean_mm", "x/max_mm", "z/max_mm", "energy_J")


class AggregateError(ValueError):
    """A sweep folder that cannot be aggregated as asked (the message says why)."""


def collect_trials(sweep_dir: Path, model: str = "best") -> list[dict]:
    """The finished ``train`` trials of a sweep folder: ``trial_id``, ``config``, ``model``
    (path of the model file), ``run`` (its ``run.json``). Unfinished trials are skipped with a
    warning."""
    if model not in ("best", "final"):
        raise AggregateError(f"model must be 'best' or 'final', got {model!r}")
    trials = []
    try:
        found = list_inside(sweep_dir, "trials")
    except FolderFileError as exc:
        raise AggregateError(str(exc)) from None
    for trial_id in sorted(found):
        folder, name = sweep_dir / "trials" / trial_id, f"trials/{trial_id}"
        try:
            if found[trial_id] != "dir" or kind_inside(sweep_dir, f"{name}/trial.json") is None:
                if found[trial_id] != "dir":
                    kind = found[trial_id]
                    print(f"warning: trials/{trial_id} is a {kind}; left out", file=sys.stderr)
                continue
            config = read_json_inside(sweep_dir, f"{name}/trial.json")["config"]
            if "gain_factors" in config:
                continue  # a gains trial: its result is the tuned-baseline file
            model_file = folder / "run" / model / "model.zip"
            done = kind_inside(sweep_dir, f"{name}/done.json") == "file"
            if not done or kind_inside(sweep_dir, f"{name}/run/{model}/model.zip") != "file":
                print(f"warning: trial {trial_id} has not finished; left out", file=sys.stderr)
                continue
            run = read_json_inside(sweep_dir, f"{name}/run/run.json")
        except (FolderFileError, ValueError, KeyError, TypeError) as exc:
            print(f"warning: trial {trial_id} left out: {exc}", file=sys.stderr)
            continue
        trials.append({"trial_id": trial_id, "config": config, "model": model_file, "run": run})
    if not trials:
        raise AggregateError(
            f"{sweep_dir} holds no finished train trial (looked for trials/*/trial.json with "
            f"run/{model}/model.zip and done.json)"
        )
    return trials


def _canonical(value) -> str:
    return json.dumps(value, sort_keys=True, default=str)


def _flat(config: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in config.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _configuration_labels(configs: list[dict]) -> list[str]:
    """A short label per configuration: the settings in which configurations differ."""
    flats = [_flat(c) for c in configs]
    keys = sorted({k for f in flats for k in f})
    varying = [k for k in keys if len({_canonical(f.get(k)) for f in flats}) > 1]
    labels = []
    for c, f in zip(configs, flats, strict=True):
        if varying:
            labels.append(" ".join(f"{k.split('.')[-1]}={f.get(k)}" for k in varying))
        else:
            labels.append(f"{c.get('algo')} {c.get('control_mode')}")
    return labels


def _iqm_per_metric(scores: np.ndarray) -> np.ndarray:
    """IQM of each metric of a (runs, tasks, metrics) array: ``rliable.metrics.aggregate_iqm``
    (a 25 % trimmed mean over runs and tasks) of every ``scores[:, :, k]``, vectorised so the
    bootstrap's thousands of replications stay fast."""
    from scipy.stats import trim_mean

    return trim_mean(scores.reshape(-1, scores.shape[-1]), proportiontocut=0.25, axis=0)


def interval_estimates(
    scores: dict[str, np.ndarray],
    reps: int = 2000,
    task_bootstrap: bool = False,
    seed: int = 0,
) -> dict[str, dict[str, float]]:
    """IQM and 95 % stratified bootstrap interval of each named score matrix (runs, tasks).

    The matrices (one per metric, same shape) go to rliable as one (runs, tasks, metrics)
    array, which its ``StratifiedBootstrap`` resamples per element: each metric's runs are drawn
    within each task as in a call of its own (with ``task_bootstrap`` the drawn tasks are shared).

    Args:
        scores: metric name -> (runs, tasks) array; a metric with any non-finite entry (a
            phase some episode never visits) gets NaN estimates.
        reps: bootstrap replications.
        task_bootstrap: also resample the tasks (rliable's ``task_bootstrap``).
        seed: seed of the bootstrap's random state.

    Returns name -> ``{"iqm", "ci_low", "ci_high"}``; ``iqm`` is
    ``rliable.metrics.aggregate_iqm`` of the matrix.
    """
    from rliable import library as rly
    from rliable import metrics as rm

    nan = {"iqm": math.nan, "ci_low": math.nan, "ci_high": math.nan}
    out: dict[str, dict[str, float]] = {name: dict(nan) for name in scores}
    finite = [k for k, v in scores.items() if np.all(np.isfinite(v))]
    if not finite:
        return out
    stacked = np.stack([np.asarray(scores[k], float) for k in finite], axis=-1)
    # rliable 1.2's StratifiedBootstrap draws its indices from numpy's global generator (the
    # random_state it takes only reaches arch): seed that one, and put it back afterwards
    saved = np.random.get_state()  # noqa: NPY002 (rliable uses the legacy global generator)
    np.random.seed(seed)  # noqa: NPY002
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # arch 7 on rliable's random_state
            points, intervals = rly.get_interval_estimates(
                {"scores": stacked},
                _iqm_per_metric,
                reps=reps,
                task_bootstrap=task_bootstrap,
                confidence_interval_size=0.95,
                random_state=np.random.RandomState(seed),
            )
    finally:
        np.random.set_state(saved)  # noqa: NPY002
    for k, name in enumerate(finite):
        iqm = float(rm.aggregate_iqm(np.asarray(scores[name], float)))
        if not math.isclose(iqm, float(points["scores"][k]), rel_tol=1e-9, abs_tol=1e-12):
            raise AssertionError(f"vectorised IQM of {name} differs from aggregate_iqm")
        out[name] = {
            "iqm": iqm,
            "ci_low": float(intervals["scores"][0, k]),
            "ci_high": float(intervals["scores"][1, k]),
        }
    return out


def aggregate_sweep(
    sweep_dir: str | Path,
    episodes: int = 20,
    seed: int = TEST_SEED,
    model: str = "best",
    tuned: list[str] | str | None = None,
    out: str | Path | None = None,
    metrics: list[str] | None = None,
    reps: int = 2000,
    task_bootstrap: bool = False,
    plots: bool = True,
) -> dict:
    """Test a sweep's trained models and the fixed controllers on the same seeds; IQM + CIs.

    Args:
        sweep_dir: the folder of a ``train`` sweep (``--out`` of :mod:`hexapod_env.train.sweep`).
        episodes: test episodes per model (>= 20 for the statistics the docs quote).
        seed: the first test seed.
        model: ``"best"`` (the run's best on the validation seeds) or ``"final"``.
        tuned: tuned-baseline files (``hexapod_env.baselines.tuned``) to test beside the
            built-in controller.
        out: output folder (default ``<sweep_dir>/aggregate``).
        metrics: metric names to keep (default: every flattened metric).
        reps: bootstrap replications.
        task_bootstrap: also resample the test episodes.
        plots: write ``aggregate.png``.

    Returns the ``aggregate.json`` content.
    """
    from hexapod_env.eval.evaluate import evaluate
    from hexapod_env.eval.metrics import flatten_metrics

    sweep_dir = Path(sweep_dir)
    if episodes < 1:
        raise AggregateError(f"episodes must be >= 1, got {episodes}")
    tuned = [tuned] if isinstance(tuned, str) else list(tuned or [])
    for path in tuned:
        if not Path(path).is_file():
            raise AggregateError(f"--tuned {path}: no such file")
    trials = collect_trials(sweep_dir, model)
    configs, groups = [], {}
    for t in trials:
        key = _canonical({k: v for k, v in t["config"].items() if k != "seed"})
        if key not in groups:
            groups[key] = []
            configs.append({k: v for k, v in t["config"].items() if k != "seed"})
        groups[key].append(t)
    labels = dict(zip(groups, _configuration_labels(configs), strict=True))
    # one evaluation per scenario (env id + env kwargs without the mode): same seeds for all
    scenarios: dict[str, dict] = {}
    for key, members in groups.items():
        for t in members:
            run = t["run"]
            kwargs = {k: v for k, v in run["env_kwargs"].items() if k != "control_mode"}
            skey = _canonical([run["env_id"], kwargs])
            scenarios.setdefault(
                skey, {"env_id": run["env_id"], "env_kwargs": kwargs, "trials": []}
            )
            scenarios[skey]["trials"].append((key, t))
    seeds = [seed + k for k in range(episodes)]
    entries = []
    for index, scenario in enumerate(scenarios.values()):
        specs = [str(t["model"]) for _, t in scenario["trials"]]
        names = [t["trial_id"] for _, t in scenario["trials"]]
        specs += [BUILTIN, *[f"tuned:{p}" for p in tuned]]
        names += [BUILTIN, *[f"tuned:{Path(p).stem}" for p in tuned]]
        result = evaluate(
            scenario["env_id"],
            tuple(specs),
            episodes=episodes,
            seed=seed,
            env_kwargs=scenario["env_kwargs"],
            out=None,
            progress=False,
            plots=False,
            labels=tuple(names),
        )
        per_policy = {
            name: [flatten_metrics(m) for m in result["policies"][name]["per_episode"]]
            for name in names
        }
        scenario_label = f"scenario {index}" if len(scenarios) > 1 else "scenario"
        for key in groups:
            members = [t for k, t in scenario["trials"] if k == key]
            if members:
                entries.append(
                    {
                        "name": f"agent: {labels[key]}",
                        "kind": "agent",
                        "configuration": labels[key],
                        "config": json.loads(key),
                        "scenario": scenario_label,
                        "env_id": scenario["env_id"],
                        "env_kwargs": scenario["env_kwargs"],
                        "runs": [t["config"].get("seed") for t in members],
                        "trials": [t["trial_id"] for t in members],
                        "episodes": [per_policy[t["trial_id"]] for t in members],
                    }
                )
        for name in names[len(scenario["trials"]) :]:
            entries.append(
                {
                    "name": name if len(scenarios) == 1 else f"{name} ({scenario_label})",
                    "kind": "builtin" if name == BUILTIN else "tuned",
                    "configuration": None,
                    "scenario": scenario_label,
                    "env_id": scenario["env_id"],
                    "env_kwargs": scenario["env_kwargs"],
                    "runs": [None],
                    "trials": [],
                    "episodes": [per_policy[name]],
                }
            )
    keys = sorted({k for e in entries for run in e["episodes"] for ep in run for k in ep})
    if metrics:
        missing = sorted(set(metrics) - set(keys))
        if missing:
            raise AggregateError(f"unknown metrics {missing}; the sweep has {keys}")
        keys = [k for k in keys if k in metrics]
    for e in entries:
        matrices = {
            k: np.array([[ep.get(k, math.nan) for ep in run] for run in e["episodes"]])
            for k in keys
        }
        estimates = interval_estimates(matrices, reps=reps, task_bootstrap=task_bootstrap)
        e["metrics"] = {
            k: {
                **estimates[k],
                "mean": float(np.mean(matrices[k])),
                "std": float(np.std(matrices[k])),
            }
            for k in keys
        }
        e["scores"] = {k: matrices[k].tolist() for k in keys}
        del e["episodes"]
    report = {
        "sweep": sweep_dir.name,
        "test_seeds": seeds,
        "model": model,
        "statistic": "IQM (rliable.metrics.aggregate_iqm), 95% stratified bootstrap CI "
        f"(rliable.library.get_interval_estimates, reps={reps}, task_bootstrap={task_bootstrap})",
        "score_matrix": "runs (training seeds; one for a fixed controller) x test episodes",
        "tuned": [str(p) for p in tuned],
        "entries": entries,
    }
    # into the sweep folder's aggregate/ (no link on the way) or the user's --out
    folder, sub = (sweep_dir, "aggregate") if out is None else (Path(out), "")
    out = folder / sub
    folder.mkdir(parents=True, exist_ok=True)
    make_dirs_inside(folder, sub)
    _write_json(folder, f"{sub}/aggregate.json".lstrip("/"), report)
    _write_csv(folder, f"{sub}/aggregate.csv".lstrip("/"), entries, keys)
    if plots:
        headline = [k for k in HEADLINE_METRICS if k in keys] or keys[:6]
        _figure(folder, f"{sub}/aggregate.png".lstrip("/"), report, headline)
    print(format_table(report, [k for k in HEADLINE_METRICS if k in keys] or keys[:6]))
    print(f"wrote {out / 'aggregate.csv'}, aggregate.json" + (", aggregate.png" if plots else ""))
    return report


def _write_json(folder: Path, name: str, data) -> None:
    text = json.dumps(jsonable(data), indent=1, allow_nan=False, default=str)
    atomic_write_text(folder, name, text)


def _write_csv(folder: Path, name: str, entries: list[dict], keys: list[str]) -> None:
    fields = ["entry", "kind", "scenario", "runs", "episodes", "metric", "iqm", "ci_low",
              "ci_high", "mean", "std"]  # fmt: skip

    def write(fh):
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        for e in entries:
            n_runs, n_eps = np.shape(e["scores"][keys[0]]) if keys else (0, 0)
            for k in keys:
                writer.writerow(
                    {"entry": e["name"], "kind": e["kind"], "scenario": e["scenario"],
                     "runs": n_runs, "episodes": n_eps, "metric": k, **e["metrics"][k]}
                )  # fmt: skip

    atomic_write(folder, name, write, text=True, newline="")


def format_table(report: dict, keys: list[str]) -> str:
    """IQM [95 % CI] of ``keys`` per entry, as printed at the end of :func:`aggregate_sweep`."""
    width = max(len(e["name"]) for e in report["entries"]) + 2
    lines = [
        f"{report['sweep']}: test seeds {report['test_seeds'][0]}-{report['test_seeds'][-1]}, "
        "IQM [95% CI]",
        f"{'entry':<{width}}{'runs':>5}  " + "".join(f"{k:>28}" for k in keys),
    ]
    for e in report["entries"]:
        cells = "".join(
            f"{e['metrics'][k]['iqm']:>10.4g} [{e['metrics'][k]['ci_low']:.4g}, "
            f"{e['metrics'][k]['ci_high']:.4g}]".rjust(28)
            for k in keys
        )
        lines.append(f"{e['name']:<{width}}{len(e['runs']):>5}  {cells}")
    return "\n".join(lines)


def _figure(folder: Path, name: str, report: dict, keys: list[str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    entries = report["entries"]
    ncols = min(3, len(keys))
    nrows = math.ceil(len(keys) / ncols)
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(3.6 * ncols + 2.5, (0.35 * len(entries) + 1.2) * nrows + 0.6),
        sharey=True,
        squeeze=False,
    )
    for ax in axes.flat[len(keys) :]:
        ax.set_visible(False)
    axes = axes.flat
    colours = {"agent": "tab:blue", "builtin": "k", "tuned": "tab:orange"}
    y = np.arange(len(entries))[::-1]
    for ax, key in zip(axes, keys, strict=False):
        for yi, e in zip(y, entries, strict=True):
            m = e["metrics"][key]
            if not math.isfinite(m["iqm"]):
                continue
            ax.errorbar(
                m["iqm"],
                yi,
                # a percentile interval need not contain the point estimate: clip at 0
                xerr=[[max(m["iqm"] - m["ci_low"], 0.0)], [max(m["ci_high"] - m["iqm"], 0.0)]],
                fmt="o",
                color=colours[e["kind"]],
                capsize=3,
            )
        ax.set_title(key, fontsize=9)
        ax.grid(alpha=0.3)
        ax.set_yticks(y)
        ax.set_yticklabels([f"{e['name']} ({len(e['runs'])})" for e in entries], fontsize=8)
    fig.suptitle(
        f"{report['sweep']}: IQM and 95% stratified bootstrap CI, test seeds "
        f"{report['test_seeds'][0]}-{report['test_seeds'][-1]} (runs in brackets)",
        fontsize=9,
    )
    fig.tight_layout()
    try:
        atomic_write(folder, name, lambda fh: fig.savefig(fh, format="png", dpi=110))
    finally:
        plt.close(fig)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "sweep", type=Path, help="folder of a train sweep (hexapod_env.train.sweep --out)"
    )
    parser.add_argument("--episodes", type=int, default=20, help="test episodes per model")
    parser.add_argument("--seed", type=int, default=TEST_SEED, help="first test seed")
    parser.add_argument("--model", choices=("best", "final"), default="best")
    parser.add_argument("--tuned", action="append", default=[], help="tuned-baseline file")
    parser.add_argument("--out", type=Path, help="output folder (default <sweep>/aggregate)")
    parser.add_argument("--metrics", nargs="+", help="metric names to keep (default: all)")
    parser.add_argument("--reps", type=int, default=2000, help="bootstrap replications")
    parser.add_argument("--task-bootstrap", action="store_true", help="resample episodes too")
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args(argv)
    require_extra(parser, "sweep", ("rliable",))
    if args.reps < 1:
        parser.error("--reps must be >= 1")
    try:
        return aggregate_sweep(
            args.sweep,
            episodes=args.episodes,
            seed=args.seed,
            model=args.model,
            tuned=args.tuned,
            out=args.out,
            metrics=args.metrics,
            reps=args.reps,
            task_bootstrap=args.task_bootstrap,
            plots=not args.no_plots,
        )
    except AggregateError as exc:
        parser.exit(2, f"error: {exc}\n")
    except OSError as exc:
        if is_disk_full(exc):  # the table above is printed; the file named is not written
            parser.exit(1, f"error: {exc}\n")
        if isinstance(exc, FolderFileError):
            parser.exit(2, f"error: {exc}\n")
        raise


if __name__ == "__main__":
    main()
