"""The law study: tuned fixed controllers and learned policies on a grid of scenarios.

    python -m hexapod_env.eval.studies.law_study --out docs/results/law_study
    python -m hexapod_env.eval.studies.law_study --scenario readme --scenario friction \
        --episodes 20 --out runs/study
    # the tables from the JSON
    python -m hexapod_env.eval.studies.law_study --out docs/results/law_study --tables

Does switching between the paper's two laws buy anything, and where? Every controller of
:data:`CONTROLLERS` (kinematic only, dynamic only, the dynamic law without its measured-force
feed-forward, the paper's hybrid, the improved hybrid, the force-threshold switch) runs with its
gain factors tuned for that scenario (the files
``baselines/tuned/<controller>-<scenario>.yaml`` written by
:mod:`hexapod_env.train.tune_baselines`), beside
the untuned built-in controller and any trained models (``--model``, repeatable; trained on the
``readme`` scenario only, so the other columns measure how they transfer), on the same
``--episodes`` test seeds of every scenario of :data:`STUDY_SCENARIOS` (default; any of
:data:`SCENARIOS` with ``--scenario``; seeds from ``--seed``, 20000: neither tuning, nor
training, nor model selection used them). Model error is studied as dynamics error
(``dynamics_error_small`` / ``_large``: the controller's masses and inertias wrong, an unknown
foot mass); calibration error (``calibration_error``, the link lengths) is reported with its
floor (``calibration_floor_mm``, ``error_above_floor_mm``) and not ranked
(:data:`UNRANKED_SCENARIOS`: no best marked in the heat map), as the floor, not the law,
decides its error. Every controller here is fixed: its episodes run whole in one compiled
call (:mod:`hexapod_env.fixed_episode`, through ``evaluate``), bitwise the stepped ones.

Per controller and scenario it reports, for each metric (the flattened keys of
:mod:`hexapod_env.eval.evaluate`'s ``metrics.json``: per-axis and per-phase errors, energy,
switches, return, contact quality), the interquartile mean over the score matrix (runs x test
episodes: a trained configuration's runs are its training seeds; a fixed controller is one run)
with its 95 % stratified bootstrap interval
(:func:`hexapod_env.eval.aggregate.interval_estimates`, episodes resampled too). It writes
``law_study.json`` (estimates and per-episode scores), ``law_study.csv``, a heat map of the mean
3-D foot error (controllers x scenarios) ``law_study_error.png`` and the README's tables
``law_study.md``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from hexapod_env.cli import check_output_folder, check_seed, require_extra
from hexapod_env.eval.metrics import jsonable
from hexapod_env.eval.policy_specs import resolve_policy_spec
from hexapod_env.eval.protocol import (
    BASE_SCENARIO,
    CONTROLLERS,
    LEG_ENV_ID,
    SCENARIOS,
    STUDY_SCENARIOS,
    TEST_SEED,
    TUNED_DIR,
    UNRANKED_SCENARIOS,
    controller_env_kwargs,
    controller_feed_forward,
    gains_source,
    scenario_env_kwargs,
    tuned_path,
)

__all__ = [
    "BASE_SCENARIO",
    "CONTROLLERS",
    "SCENARIOS",
    "STUDY_SCENARIOS",
    "TEST_SEED",
    "TUNED_DIR",
    "controller_env_kwargs",
    "main",
    "markdown_tables",
    "run_study",
    "scenario_env_kwargs",
    "tuned_path",
]

HEADLINE = ("error_3d_mean_mm", "x/mean_mm", "z/mean_mm", "x/max_mm", "z/max_mm", "energy_J")
# contact quality beside the tracking error (hexapod_env.eval.contact_metrics), and the
# calibration floor where a length error is drawn
CONTACT_KEYS = (
    "contact/touchdown_peak_N",
    "contact/support_force_std_N",
    "contact/support_load_error_N",
    "contact/contact_breaks",
    "contact/airborne_fraction",
)
FLOOR_KEYS = ("calibration_floor_mm", "error_above_floor_mm")


def _tuned_for(controller: str, scenario: str, tuned_dir: Path, scratch: Path):
    """The tuned baseline of a controller for a scenario: its own file, else the factors tuned on
    the ``readme`` scenario (where the agents are trained) run in this scenario; a controller
    with ``gains_from`` (``dynamic-noff``) and no file of its own runs that controller's factors
    with its own env kwargs. Returns it with where its factors come from (``"readme"``, or
    ``"dynamic@readme"`` for another controller's; None if no file exists)."""
    from hexapod_env.baselines.tuned import TunedBaseline, load_tuned

    own = tuned_path(controller, scenario, tuned_dir)
    if own.exists():
        return load_tuned(own), scenario
    donors = [(controller, "readme")]
    if gains_source(controller) != controller:
        donors = [(gains_source(controller), scenario), (gains_source(controller), "readme")]
    found = [(c, sc) for c, sc in donors if tuned_path(c, sc, tuned_dir).exists()]
    if not found:
        return None, None
    donor, origin = found[0]
    source = tuned_path(donor, origin, tuned_dir)
    if donor != controller:
        origin = f"{donor}@{origin}"
    tuned = load_tuned(source)
    moved = TunedBaseline(
        name=f"{tuned.name}@{scenario}",
        env_id=tuned.env_id,
        env_kwargs=controller_env_kwargs(controller, scenario),
        gain_factors=tuned.gain_factors,
        search=tuned.search,
        validation={},
        provenance={**tuned.provenance, "transferred_from": str(source)},
    )
    return moved, origin


def _episode_scores(env_kwargs: dict, spec: str, seeds: list[int]) -> list[dict]:
    """Flattened metrics of each episode of one policy on the study's env."""
    from hexapod_env.eval.evaluate import episode_scores

    return episode_scores(LEG_ENV_ID, spec, seeds, env_kwargs)


def _estimates(runs: list[list[dict]], keys, reps: int) -> dict:
    """IQM and interval per key of a (runs, episodes) score set."""
    from hexapod_env.eval.aggregate import interval_estimates

    matrices = {}
    for key in keys:
        matrices[key] = np.array([[ep.get(key, math.nan) for ep in run] for run in runs], float)
    return interval_estimates(matrices, reps=reps, task_bootstrap=True)


def run_study(
    scenarios: list[str],
    models: list[str],
    episodes: int = 20,
    seed: int = TEST_SEED,
    tuned_dir: Path = TUNED_DIR,
    reps: int = 2000,
    keys: tuple[str, ...] | None = None,
    jobs: int = 1,
) -> dict:
    """Run the grid; returns ``{"scenarios", "seeds", "entries": {scenario: {label: {...}}}}``.

    Args:
        scenarios: names of :data:`SCENARIOS`.
        models: trained model files grouped into configurations by their folder's name with the
            trailing ``_s<seed>`` removed (``runs/ppo_gains_s3/best/model.zip`` and
            ``baselines/trained/ppo_gains_s3/model.zip`` -> ``ppo_gains``).
        episodes, seed: the test seeds ``seed .. seed + episodes - 1`` of every scenario.
        tuned_dir: folder of the tuned-baseline files; a controller without a file for a
            scenario runs the factors tuned on ``readme`` (noted as ``tuned_on``); one with
            neither is left out, with a note.
        reps: bootstrap replications.
        keys: metrics to estimate (default: every metric every entry has).
        jobs: scenarios run in parallel processes.
    """
    seeds = [seed + k for k in range(episodes)]
    groups: dict[str, list[str]] = {}
    for path in models:
        folder = Path(path).resolve().parent
        run = folder.parent.name if folder.name in ("best", "final") else folder.name
        label = run.rsplit("_s", 1)[0] if "_s" in run else run
        groups.setdefault(label, []).append(str(path))
    report: dict = {"env_id": LEG_ENV_ID, "scenarios": scenarios, "seeds": seeds, "entries": {}}
    args = [(scenario, groups, seeds, Path(tuned_dir), reps, keys) for scenario in scenarios]
    if jobs > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=jobs) as pool:
            results = list(pool.map(_study_scenario, *zip(*args, strict=True)))
    else:
        results = [_study_scenario(*a) for a in args]
    for scenario, entries in zip(scenarios, results, strict=True):
        report["entries"][scenario] = entries
    return report


def _study_scenario(scenario, groups, seeds, tuned_dir, reps, keys) -> dict:
    """Every controller of one scenario: ``{label: {kind, ..., estimates, scores}}``."""
    import tempfile

    from hexapod_env.baselines.tuned import save_tuned

    scratch = Path(tempfile.mkdtemp(prefix="law_study_"))
    base = scenario_env_kwargs(scenario)
    runs_of: dict[str, tuple[list[list[dict]], dict]] = {}
    runs_of["builtin (untuned)"] = (
        [_episode_scores({**base, "control_mode": "gains"}, "builtin", seeds)],
        {"kind": "built-in controller, nominal gains"},
    )
    for controller in CONTROLLERS:
        tuned, origin = _tuned_for(controller, scenario, tuned_dir, scratch)
        if tuned is None:
            print(f"note: no tuned file for {controller}; left out of {scenario}")
            continue
        path = save_tuned(tuned, scratch / f"{controller}-{scenario}.yaml")
        runs_of[f"{controller} (tuned)"] = (
            [_episode_scores({}, f"tuned:{path}", seeds)],
            {
                "kind": "tuned fixed gains",
                "tuned_on": origin,
                "factors": tuned.gain_factors,
                "load_feed_forward": controller_feed_forward(controller),
            },
        )
    for label, paths in groups.items():
        runs = [_episode_scores(dict(base), p, seeds) for p in paths]
        runs_of[label] = (runs, {"kind": "learned", "models": paths})
    entries: dict[str, dict] = {}
    for label, (runs, meta) in runs_of.items():
        names = keys or sorted(set.intersection(*(set(ep) for r in runs for ep in r)))
        entries[label] = {**meta, "estimates": _estimates(runs, names, reps), "scores": runs}
        err = entries[label]["estimates"]["error_3d_mean_mm"]
        print(
            f"{scenario:<18} {label:<22} error {err['iqm']:7.2f} mm "
            f"[{err['ci_low']:.2f}, {err['ci_high']:.2f}]  "
            f"return {entries[label]['estimates']['return']['iqm']:9.1f}",
            flush=True,
        )
    return entries


def _write(out: Path, report: dict) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "law_study.json").write_text(json.dumps(jsonable(report), indent=1, allow_nan=False))
    keys = [
        *HEADLINE,
        "return",
        "switches",
        "phases/swing/x/mean_mm",
        "phases/support/z/mean_mm",
        *CONTACT_KEYS,
        *FLOOR_KEYS,
    ]
    with open(out / "law_study.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["scenario", "controller", "metric", "iqm", "ci_low", "ci_high"])
        for scenario, entries in report["entries"].items():
            for label, entry in entries.items():
                for key in keys:
                    e = entry["estimates"].get(key)
                    if e is not None:
                        writer.writerow([scenario, label, key, e["iqm"], e["ci_low"], e["ci_high"]])
    _heat_map(out / "law_study_error.png", report)
    (out / "law_study.md").write_text(markdown_tables(report))


TABLE_METRICS = (
    ("error_3d_mean_mm", "3-D error mean mm", 2),
    ("x/mean_mm", "OX mean", 2),
    ("x/max_mm", "OX max (episode)", 1),
    ("z/mean_mm", "OZ mean", 2),
    ("z/max_mm", "OZ max (episode)", 1),
    ("switches", "switches", 1),
    ("energy_J", "energy J", 1),
    ("contact/support_force_std_N", "support force std N", 1),
    ("contact/contact_breaks", "contact breaks", 1),
    ("contact/touchdown_peak_N", "touchdown peak N", 0),
    ("return", "return", 0),
)


def _cell(estimate: dict | None, digits: int) -> str:
    if estimate is None or not math.isfinite(estimate["iqm"]):
        return "—"
    iqm, lo, hi = estimate["iqm"], estimate["ci_low"], estimate["ci_high"]
    return f"{iqm:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def markdown_tables(report: dict, detail: str = "readme") -> str:
    """The README's tables: every entry of one scenario (IQM [95 % CI] of each metric), the
    mean 3-D error and the contact breaks of every entry in every scenario, and each unranked
    scenario's error beside its calibration floor."""
    lines = []
    if detail in report["entries"]:
        lines += [
            f"Scenario `{detail}`, test seeds {report['seeds'][0]}-{report['seeds'][-1]}, "
            "IQM [95 % CI]:",
            "",
            "| controller | " + " | ".join(name for _, name, _ in TABLE_METRICS) + " |",
            "| --- |" + " ---: |" * len(TABLE_METRICS),
        ]
        for label, entry in report["entries"][detail].items():
            cells = [_cell(entry["estimates"].get(k), d) for k, _, d in TABLE_METRICS]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
        lines.append("")
    scenarios = report["scenarios"]
    labels: list[str] = []
    for entries in report["entries"].values():
        labels += [label for label in entries if label not in labels]
    unranked = [s for s in scenarios if s in UNRANKED_SCENARIOS]
    note = f" ({', '.join(unranked)}: not ranked, see below)" if unranked else ""
    lines += _scenario_table(report, labels, "error_3d_mean_mm", "Mean 3-D foot error, mm" + note)
    lines += ["", *_scenario_table(report, labels, "contact/contact_breaks", BREAKS_TITLE, 1)]
    for scenario in unranked:
        lines += ["", *_floor_table(report, scenario, labels)]
    return "\n".join(lines) + "\n"


BREAKS_TITLE = (
    "Contact breaks per episode (the foot leaving the ground in landed support, docs/metrics.md)"
)


def _scenario_table(report: dict, labels: list[str], key: str, title: str, digits: int = 2):
    """One metric of every entry in every scenario, IQM [95 % CI]."""
    scenarios = report["scenarios"]
    lines = [
        f"{title}, IQM [95 % CI] per scenario:",
        "",
        "| controller | " + " | ".join(scenarios) + " |",
        "| --- |" + " ---: |" * len(scenarios),
    ]
    for label in labels:
        cells = []
        for scenario in scenarios:
            entry = report["entries"][scenario].get(label)
            cells.append(_cell(entry["estimates"].get(key) if entry else None, digits))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _floor_table(report: dict, scenario: str, labels: list[str]) -> list[str]:
    """A calibration scenario's error beside its floor (what no controller can see) and the
    error above it, IQM [95 % CI]: reported, not ranked."""
    titles = ("3-D error mean mm", "calibration floor mm", "error above floor mm")
    lines = [
        f"Scenario `{scenario}` (link-length error): the error, its unobservable floor "
        "|p_ref - FK_plant(q_ref)| and the error above it, IQM [95 % CI]. Not ranked: the floor, "
        "drawn per episode, decides the error, whatever the law.",
        "",
        "| controller | " + " | ".join(titles) + " |",
        "| --- |" + " ---: |" * len(titles),
    ]
    for label in labels:
        entry = report["entries"][scenario].get(label)
        if entry is None:
            continue
        keys = ("error_3d_mean_mm", *FLOOR_KEYS)
        cells = [_cell(entry["estimates"].get(k), 2) for k in keys]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _heat_map(path: Path, report: dict, key: str = "error_3d_mean_mm") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenarios = report["scenarios"]
    labels: list[str] = []
    for entries in report["entries"].values():
        labels += [label for label in entries if label not in labels]
    grid = np.full((len(labels), len(scenarios)), np.nan)
    for j, scenario in enumerate(scenarios):
        for i, label in enumerate(labels):
            entry = report["entries"][scenario].get(label)
            if entry is not None and key in entry["estimates"]:
                grid[i, j] = entry["estimates"][key]["iqm"]
    fig, ax = plt.subplots(figsize=(1.3 * len(scenarios) + 3, 0.5 * len(labels) + 1.8))
    image = ax.imshow(np.log10(grid), cmap="viridis_r", aspect="auto")
    for i in range(len(labels)):
        for j in range(len(scenarios)):
            if np.isfinite(grid[i, j]):
                ranked = scenarios[j] not in UNRANKED_SCENARIOS
                best = ranked and grid[i, j] <= np.nanmin(grid[:, j]) * (1 + 1e-9)
                ax.text(
                    j,
                    i,
                    f"{grid[i, j]:.2f}",
                    ha="center",
                    va="center",
                    fontsize=8,
                    color="w" if np.log10(grid[i, j]) > np.nanmean(np.log10(grid)) else "k",
                    fontweight="bold" if best else "normal",
                )
    ax.set_xticks(range(len(scenarios)), scenarios, rotation=35, ha="right")
    ax.set_yticks(range(len(labels)), labels)
    fig.colorbar(image, ax=ax, label=f"log10 {key} (IQM)")
    ax.set_title(
        f"mean 3-D foot error, mm (IQM over {len(report['seeds'])} test seeds; bold: best; "
        "calibration_error not ranked)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--scenario",
        action="append",
        choices=list(SCENARIOS),
        help=f"repeatable; default: {', '.join(STUDY_SCENARIOS)}",
    )
    parser.add_argument(
        "--model",
        action="append",
        default=[],
        help="trained model: a model.zip, or a kept model by name (model:ppo_gains_s1); repeatable",
    )
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=TEST_SEED)
    parser.add_argument("--tuned-dir", type=Path, default=TUNED_DIR)
    parser.add_argument("--reps", type=int, default=2000, help="bootstrap replications")
    parser.add_argument("--jobs", type=int, default=1, help="scenarios in parallel processes")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument(
        "--tables", action="store_true", help="only rewrite the tables and figure of --out"
    )
    args = parser.parse_args(argv)
    if not args.tables:
        require_extra(parser, "sweep", ("rliable",))  # the bootstrap intervals
    if args.tables:
        source = args.out / "law_study.json"
        if not source.is_file():
            parser.error(f"--tables: no {source}")
        check_output_folder(parser, "--out", args.out)
        report = json.loads(source.read_text())
        _heat_map(args.out / "law_study_error.png", report)
        (args.out / "law_study.md").write_text(markdown_tables(report))
        print(markdown_tables(report))
        return report
    if args.episodes < 2:
        parser.error("--episodes must be >= 2 (intervals need several episodes)")
    if args.reps < 1:
        parser.error(f"--reps must be >= 1 (bootstrap replications), got {args.reps}")
    check_seed(parser, "--seed", args.seed, args.episodes)
    check_output_folder(parser, "--out", args.out)  # before the study runs, not after
    # a kept model by name (model:ppo_gains_s1, or the bare name), as hexapod-evaluate takes it
    args.model = [resolve_policy_spec(model) for model in args.model]
    for model in args.model:
        if not Path(model).is_file():
            parser.error(f"--model {model}: no such file (nor a kept model's name)")
    if not args.tuned_dir.is_dir():
        parser.error(f"--tuned-dir {args.tuned_dir}: no such folder (the tuned baselines)")
    missing = [  # a controller with gains_from runs that controller's files
        f"{gains_source(c)}-readme"
        for c in CONTROLLERS
        if not tuned_path(c, "readme", args.tuned_dir).is_file()
        and not tuned_path(gains_source(c), "readme", args.tuned_dir).is_file()
    ]
    if missing:  # without its readme file a controller could run in no scenario
        parser.error(
            f"--tuned-dir {args.tuned_dir} has no tuned file for {missing} (each controller needs "
            "at least its <controller>-readme.yaml; hexapod_env.train.tune_baselines writes them)"
        )
    report = run_study(
        args.scenario or list(STUDY_SCENARIOS),
        args.model,
        args.episodes,
        args.seed,
        args.tuned_dir,
        args.reps,
        jobs=max(1, args.jobs),
    )
    _write(args.out, report)
    return report


if __name__ == "__main__":
    main()
