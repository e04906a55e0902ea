"""An independent check of the README's controller comparison, on seeds tuning and training never
used.

    python -m hexapod_env.eval.studies.independent_check --out docs/results/independent_check
    python -m hexapod_env.eval.studies.independent_check --out runs/check --test-episodes 3 \
        --second-episodes 0 --box-evaluations 10 --paper-evaluations 10      # a quick look

Before any "X is better than Y" claim a reviewer asks: is Y the strongest version of itself
(the best constant in the learner's own action box, a search as good as the tuning's), was
anything chosen on the seeds it is tested on, is the difference outside the noise of the seeds
(paired, with an interval), does it hold on a metric nobody optimised and on a second set of
seeds? This study asks each of those of the README's comparison on ``HexapodLeg-v1``, scenario
``readme`` (the one the tuned files and the kept PPO models name):

(a) **PPO ``gains`` against the best constant in its own action box.** The kept models
    (``baselines/trained/ppo_gains_s*``) schedule the ``paper`` variant's 9 gains with factors
    ``gain_range ** a``, ``a`` in [-1, 1] (``gain_range`` 4). Beside them: ``constant:0`` (the
    built-in controller), ``constant:1`` (every gain x4, the box's corner) and the best constant
    ``a`` a search over the box finds, maximising the return on the tuning seeds: the points a
    reviewer tries first (:func:`box_candidates`: those two, and each gain alone softer), then
    CMA-ES from the best of them.
(b) **An independent search for the ``paper`` hybrid.** CMA-ES over the same space as
    :mod:`hexapod_env.train.tune_baselines` (each of the 9 factors in [1/8, 8], searched as
    ``8 ** x``), the same objective (the mean return of
    :func:`hexapod_env.eval.scoring.score_gain_factors` on ``TUNING_TRAIN_SEEDS``), about as many
    episodes as the tuning (100 evaluations x 3 seeds, 300 episodes); against the shipped
    ``baselines/tuned/paper-readme.yaml``.
(c) **The ``improved`` hybrid with the tuned single laws' factors copied in** (the kinematic
    law's four from ``kinematic-readme.yaml``, the sliding-mode law's five from
    ``dynamic-readme.yaml``), against the shipped ``improved-readme.yaml``.
(d) **Contact quality beside each** (the ``contact/*`` metrics of :mod:`hexapod_env.eval.evaluate`,
    from the true contact force), with the tuned single laws' files as rows too: the README's
    best-ranked controller (``dynamic-readme.yaml``) is among them.

Each search keeps its best few candidates by their score on the tuning seeds (and every
hand-picked point), re-scores them on ``TUNING_VALIDATION_SEEDS`` and keeps the best there (so
it is at least as good there as ``constant:0`` and ``constant:1``; written as a tuned-baseline file,
``<name>.yaml``, which ``hexapod_env.eval.evaluate --policy tuned:<file>`` runs). Every row then
runs on the test seeds ``TEST_SEED ...`` (``--test-episodes``) and on a second, disjoint set
``TEST_SEED + 100 ...`` (``--second-episodes``): mean return, mean 3-D foot error and contact
quality with a 95 % bootstrap interval over the seeds (the kept models' training seeds resampled
too), and for each claim the paired difference (same seeds) with its interval and the number of
seeds on which it holds.

Every episode's metrics are kept in ``episodes.jsonl`` in ``--out``, keyed by what ran (the
policy, its env kwargs, the seed): a second run of the command, or one that was stopped, runs
only what is missing (the searches are seeded, so they ask for the same candidates again), and
episodes the report no longer uses (of other settings) are dropped from the file. It
writes ``independent_check.json`` (everything, every seed's score) and ``independent_check.md``
(the tables, each row with the ``eval.evaluate`` command that reproduces it).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from hexapod_env.eval.protocol import (
    LEG_ENV_ID,
    TEST_SEED,
    TUNED_DIR,
    TUNING_GAIN_RANGE,
    TUNING_TRAIN_SEEDS,
    TUNING_VALIDATION_SEEDS,
    controller_env_kwargs,
    scenario_env_kwargs,
    tuned_path,
)

__all__ = [
    "CONTACT_KEYS",
    "KEPT_METRICS",
    "MODELS_DIR",
    "SCENARIO",
    "SECOND_SEED",
    "EpisodeCache",
    "bootstrap_mean",
    "box_candidates",
    "box_env_kwargs",
    "cmaes_search",
    "copied_factors",
    "factor_scores",
    "gain_search",
    "main",
    "paired_comparison",
    "row_estimates",
    "run_check",
    "select_on_validation",
    "spec_scores",
]

SCENARIO = "readme"
MODELS_DIR = Path(__file__).resolve().parents[2] / "baselines" / "trained"
SECOND_SEED = TEST_SEED + 100  # the second test set: disjoint from the README's 20000-20019
PPO_GAIN_RANGE = 4.0  # the envs' default gain_range, the kept PPO gains models' action box
CONTACT_KEYS = (
    "contact/contact_breaks",
    "contact/touchdown_peak_N",
    "contact/support_force_std_N",
    "contact/support_force_max_N",
    "contact/airborne_fraction",
    "contact/slip_mm",
)
# what is kept of each episode's flattened metrics (``episodes.jsonl``): these, every
# ``contact/*`` and every ``reward_*`` term
KEPT_METRICS = (
    "return",
    "error_3d_mean_mm",
    "error_3d_max_mm",
    "x/mean_mm",
    "z/mean_mm",
    "energy_J",
    "switches",
    "steps",
    "diverged",
)
KEPT_PREFIXES = ("contact/", "reward_")
# (metric, the better direction) of the tables and the paired comparisons
HEADLINE = (
    ("return", "higher"),
    ("error_3d_mean_mm", "lower"),
    ("contact/contact_breaks", "lower"),
)


VERDICTS = {"a": "a better", "b": "b better", "tie": "no difference"}


# --- every episode once: the cache --------------------------------------------------------------
class EpisodeCache:
    """Per-episode metrics (:data:`KEPT_METRICS`, every ``contact/*`` and ``reward_*``) keyed by
    what ran, kept as JSON lines in ``path`` (None: in memory only). A line cut short by a stop
    is ignored on reading."""

    def __init__(self, path: Path | None = None) -> None:
        self.path = None if path is None else Path(path)
        self.records: dict[str, dict] = {}  # key -> {"key", "label", "seed", "metrics"}
        self.used: set[str] = set()
        self.added = 0
        if self.path is not None and self.path.is_file():
            for line in self.path.read_text(encoding="utf-8").splitlines():
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(record, dict) and isinstance(record.get("metrics"), dict):
                    self.records[str(record.get("key"))] = record

    @staticmethod
    def key(what: dict, env_kwargs: dict, seed: int) -> str:
        text = json.dumps(
            {"what": what, "env_kwargs": env_kwargs, "seed": int(seed)}, sort_keys=True
        )
        return hashlib.sha256(text.encode()).hexdigest()[:24]

    def get(self, key: str) -> dict | None:
        record = self.records.get(key)
        if record is None:
            return None
        self.used.add(key)
        return record["metrics"]

    def put(self, key: str, label: str, seed: int, metrics: dict) -> dict:
        kept = {
            k: _number(v)
            for k, v in metrics.items()
            if k in KEPT_METRICS or k.startswith(KEPT_PREFIXES)
        }
        record = {"key": key, "label": label, "seed": int(seed), "metrics": kept}
        self.records[key] = record
        self.used.add(key)
        self.added += 1
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a", encoding="utf-8") as fh:
                fh.write(json.dumps(record) + "\n")
        return kept

    def keep_used(self) -> int:
        """Rewrite the file with only the episodes read or added since it was opened (those
        the report is made of); returns how many were dropped."""
        dropped = [k for k in self.records if k not in self.used]
        for k in dropped:
            del self.records[k]
        if self.path is not None and dropped:
            from hexapod_env.folder_files import atomic_write_text

            text = "".join(json.dumps(r) + "\n" for r in self.records.values())
            atomic_write_text(self.path.parent, self.path.name, text)
        return len(dropped)


def _number(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _file_digest(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def _spec_identity(spec: str) -> dict:
    """What a policy spec *is*, for the cache: a model file's content, a tuned file's controller
    (env, env kwargs, factors; not its provenance), not their names."""
    if spec.startswith("tuned:"):
        from hexapod_env.baselines.tuned import load_tuned

        tuned = load_tuned(spec.split(":", 1)[1])
        return {
            "tuned": {
                "env_id": tuned.env_id,
                "env_kwargs": tuned.make_env_kwargs(),
                "gain_factors": tuned.gain_factors,
            }
        }
    if spec.endswith(".zip"):
        return {"model": _file_digest(spec)}
    return {"spec": spec}


def _contiguous(seeds: Sequence[int]) -> list[list[int]]:
    runs: list[list[int]] = []
    for s in seeds:
        if runs and s == runs[-1][-1] + 1:
            runs[-1].append(s)
        else:
            runs.append([s])
    return runs


def spec_scores(
    spec: str, env_kwargs: dict, seeds: Sequence[int], cache: EpisodeCache, label: str = ""
) -> list[dict]:
    """Each seed's kept metrics of a ``hexapod_env.eval.evaluate`` policy spec (a baseline,
    ``constant:...``, ``tuned:<file>``, a model file) run with ``env_kwargs`` on
    ``LEG_ENV_ID``; episodes in ``cache`` are not run again."""
    from hexapod_env.eval.evaluate import episode_scores

    what = _spec_identity(spec)
    keys = {s: cache.key(what, env_kwargs, s) for s in seeds}
    missing = [s for s in seeds if cache.get(keys[s]) is None]
    for run in _contiguous(missing):
        for s, flat in zip(run, episode_scores(LEG_ENV_ID, spec, run, env_kwargs), strict=True):
            cache.put(keys[s], label or spec, s, flat)
    return [cache.get(keys[s]) for s in seeds]


def factor_scores(
    env_kwargs: dict,
    gain_factors: dict[str, float],
    seeds: Sequence[int],
    cache: EpisodeCache,
    label: str = "search",
) -> list[dict]:
    """Each seed's kept metrics of constant gain factors, scored as the tuning scores them
    (:func:`hexapod_env.eval.scoring.score_gain_factors`, one seed at a time); cached."""
    from hexapod_env.eval.scoring import score_gain_factors

    what = {"gain_factors": {k: float(v) for k, v in sorted(gain_factors.items())}}
    out = []
    for s in seeds:
        key = cache.key(what, env_kwargs, s)
        metrics = cache.get(key)
        if metrics is None:
            flat = score_gain_factors(LEG_ENV_ID, env_kwargs, gain_factors, [s])
            metrics = cache.put(key, label, s, flat)
        out.append(metrics)
    return out


def _mean_of(scores: list[dict], metric: str = "return") -> float:
    values = [np.nan if m.get(metric) is None else m[metric] for m in scores]
    return float(np.mean(values))


# --- the searches -------------------------------------------------------------------------------
def _factors(x: np.ndarray, names: Sequence[str], gain_range: float) -> dict[str, float]:
    """Search point -> gain factors: ``gain_range ** x`` for the searched names, 1 otherwise."""
    from hexapod_env.controllers import GAIN_NAMES

    searched = dict(zip(names, np.clip(x, -1.0, 1.0), strict=True))
    return {
        n: float(gain_range ** float(searched[n])) if n in searched else 1.0 for n in GAIN_NAMES
    }


def cmaes_search(
    score: Callable[[dict[str, float]], float],
    names: Sequence[str],
    gain_range: float,
    evaluations: int,
    seed: int = 0,
    sigma: float = 0.5,
    extra: Sequence[np.ndarray] = (),
) -> list[dict]:
    """CMA-ES (``cmaes``, bounded to [-1, 1] per searched gain) maximising
    ``score(gain_factors)``. ``extra`` points are scored first, outside the search's budget, and
    the search starts from the best of them (from the nominal gains, x = 0, if none is given).
    Returns every scored point, ``{"x", "gain_factors", "score", "origin"}``, in order."""
    import cmaes

    dim = len(names)
    history = []

    def scored(x: np.ndarray, origin: str) -> float:
        factors = _factors(x, names, gain_range)
        value = float(score(factors))
        history.append(
            {"x": [float(v) for v in x], "gain_factors": factors, "score": value, "origin": origin}
        )
        return value

    for x in extra:
        scored(np.asarray(x, float), "given")
    start = max(history, key=lambda h: h["score"])["x"] if history else np.zeros(dim)
    optimizer = cmaes.CMA(
        mean=np.asarray(start, float),
        sigma=sigma,
        bounds=np.tile([-1.0, 1.0], (dim, 1)),
        seed=seed,
        population_size=4 + int(3 * math.log(dim)),  # cmaes' default
    )
    done = 0
    while done < evaluations:
        told = []
        for _ in range(optimizer.population_size):
            x = optimizer.ask()
            # cmaes minimises; a candidate past the budget is not scored (the generation is cut)
            told.append((x, -scored(x, "cmaes") if done < evaluations else math.inf))
            done += 1
        if len(told) == optimizer.population_size and all(math.isfinite(v) for _, v in told):
            optimizer.tell(told)
    return history


def select_on_validation(
    history: list[dict],
    validate: Callable[[dict[str, float]], list[dict]],
    top_k: int = 3,
) -> dict:
    """Re-score the ``top_k`` best points of a search, and every given point (``origin``
    "given"), on other seeds (``validate``) and keep the best there: ``{"best", "candidates"}``,
    each candidate with its validation mean return. The kept point scores at least as well there
    as every given one."""
    ranked = sorted(history, key=lambda h: -h["score"])
    chosen, seen = [], set()
    for h in ranked:
        key = tuple(round(v, 12) for v in h["x"])
        if key not in seen and (len(chosen) < top_k or h["origin"] == "given"):
            seen.add(key)
            chosen.append(h)
    candidates = []
    for h in chosen:
        scores = validate(h["gain_factors"])
        candidates.append(
            {
                **h,
                "validation_return": _mean_of(scores, "return"),
                "validation_error_3d_mean_mm": _mean_of(scores, "error_3d_mean_mm"),
            }
        )
    best = max(candidates, key=lambda c: c["validation_return"])
    return {"best": best, "candidates": candidates}


# --- intervals ----------------------------------------------------------------------------------
def _matrix(runs: list[list[dict]], metric: str) -> np.ndarray:
    return np.array(
        [[np.nan if ep.get(metric) is None else ep[metric] for ep in run] for run in runs], float
    )


def _resampled_means(m: np.ndarray, seed_idx: np.ndarray, rng) -> np.ndarray:
    """Bootstrap means of a (runs, seeds) matrix: the seeds drawn by ``seed_idx`` (reps, seeds),
    the runs drawn anew for each replication."""
    per_run = m[:, seed_idx].mean(axis=2)  # (runs, reps)
    reps = seed_idx.shape[0]
    runs = rng.integers(0, m.shape[0], (reps, m.shape[0]))
    return per_run[runs, np.arange(reps)[:, None]].mean(axis=1)


def bootstrap_mean(
    a: np.ndarray, b: np.ndarray | None = None, reps: int = 2000, seed: int = 0
) -> dict[str, float]:
    """Mean of a (runs, seeds) score matrix and its 95 % percentile bootstrap interval (seeds
    resampled, and runs within each replication); with ``b`` (same seeds, any runs) the paired
    difference mean(a) - mean(b), the seeds drawn once for both. NaN if an entry is not finite."""
    a = np.atleast_2d(np.asarray(a, float))
    mats = [a] if b is None else [a, np.atleast_2d(np.asarray(b, float))]
    if any(not np.all(np.isfinite(m)) for m in mats):
        return {"mean": math.nan, "ci_low": math.nan, "ci_high": math.nan}
    rng = np.random.default_rng(seed)
    seed_idx = rng.integers(0, a.shape[1], (reps, a.shape[1]))
    draws = _resampled_means(a, seed_idx, rng)
    point = a.mean()
    if b is not None:
        draws = draws - _resampled_means(mats[1], seed_idx, rng)
        point = point - mats[1].mean()
    low, high = np.percentile(draws, [2.5, 97.5])
    return {"mean": float(point), "ci_low": float(low), "ci_high": float(high)}


def row_estimates(runs: list[list[dict]], metrics: Sequence[str], reps: int = 2000) -> dict:
    """``{metric: {"mean", "ci_low", "ci_high"}}`` of one row's (runs, seeds) scores."""
    return {k: bootstrap_mean(_matrix(runs, k), reps=reps) for k in metrics}


def paired_comparison(
    a: list[list[dict]], b: list[list[dict]], metric: str, better: str, reps: int = 2000
) -> dict:
    """Is ``a`` better than ``b`` on ``metric`` (``better``: "higher" / "lower")? The paired
    difference a - b with its interval, the seeds on which a's run mean beats b's, and the
    verdict: "a" or "b" where the interval excludes 0, else "tie"."""
    ma, mb = _matrix(a, metric), _matrix(b, metric)
    diff = bootstrap_mean(ma, mb, reps=reps)
    sign = 1.0 if better == "higher" else -1.0
    per_seed = sign * (ma.mean(axis=0) - mb.mean(axis=0))
    if not math.isfinite(diff["mean"]):
        verdict = "undefined"
    elif sign * diff["ci_low"] > 0 and sign * diff["ci_high"] > 0:
        verdict = "a"
    elif sign * diff["ci_low"] < 0 and sign * diff["ci_high"] < 0:
        verdict = "b"
    else:
        verdict = "tie"
    return {
        "metric": metric,
        "better": better,
        "difference": diff,
        "a_better_on_seeds": int(np.count_nonzero(per_seed > 0)),
        "seeds": int(per_seed.size),
        "verdict": verdict,
    }


# --- the controllers ----------------------------------------------------------------------------
def box_env_kwargs(model: str | Path) -> dict:
    """The env kwargs a kept model was trained with (its ``run.json``), ``control_mode`` and
    ``gain_range`` explicit: the action box a constant must stay inside to compete with it."""
    from hexapod_env.baselines.models import run_metadata

    kwargs = dict(run_metadata(Path(model)).get("env_kwargs", {}))
    if kwargs.get("control_mode") != "gains":
        raise ValueError(f"{model} was not trained in control_mode 'gains': {kwargs}")
    kwargs.setdefault("gain_range", PPO_GAIN_RANGE)
    return kwargs


def box_candidates(dim: int = 9, softer: Sequence[float] = (0.5, 0.0)) -> list[np.ndarray]:
    """The constants a reviewer tries first in a ``gains`` box: ``constant:0`` (the built-in
    gains), ``constant:1`` (every gain at the box's top) and, one gain at a time, that gain
    softer (each value of ``softer``) with the others at the top."""
    points = [np.zeros(dim), np.ones(dim)]
    for i in range(dim):
        for value in softer:
            x = np.ones(dim)
            x[i] = value
            points.append(x)
    return points


def copied_factors(tuned_dir: Path = TUNED_DIR, scenario: str = SCENARIO) -> dict[str, float]:
    """The kinematic law's factors of the tuned kinematic file and the sliding-mode law's of the
    tuned dynamic file (the improved hybrid runs both laws)."""
    from hexapod_env.baselines.tuned import load_tuned
    from hexapod_env.eval.protocol import CONTROLLERS

    factors = {}
    for controller in ("kinematic", "dynamic"):
        tuned = load_tuned(tuned_path(controller, scenario, tuned_dir))
        factors.update({n: tuned.gain_factors[n] for n in CONTROLLERS[controller]["gains"]})
    return factors


def _save_baseline(
    out: Path,
    name: str,
    env_kwargs: dict,
    factors: dict,
    search: dict,
    validation: dict,
    command: str,
) -> Path:
    from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
    from hexapod_env.train.sweep import _commit

    baseline = TunedBaseline(
        name=name,
        env_id=LEG_ENV_ID,
        env_kwargs={**env_kwargs, "control_mode": "gains"},
        gain_factors=factors,
        search=search,
        validation={k: v for k, v in validation.items() if v is None or math.isfinite(v)},
        provenance={"command": command, "commit": _commit()},
    )
    return save_tuned(baseline, out / f"{name}.yaml")


def _mean_metrics(scores: list[dict]) -> dict[str, float]:
    return {k: _mean_of(scores, k) for k in scores[0] if all(k in m for m in scores)}


def gain_search(
    name: str,
    env_kwargs: dict,
    gain_range: float,
    evaluations: int,
    cache: EpisodeCache,
    out: Path,
    command: str,
    extra=(),
    top_k: int = 3,
    search_seeds: Sequence[int] = tuple(TUNING_TRAIN_SEEDS),
    validation_seeds: Sequence[int] = (),
    seed: int = 0,
    sigma: float = 0.5,
    also_at: Sequence[int] = (),
) -> dict:
    """One search (the ``extra`` points, then CMA-ES, on the search seeds; the best ``top_k``
    and the ``extra`` points re-scored on the validation seeds), its winner written as
    ``<out>/<name>.yaml``; for each ``n`` of ``also_at`` the same selection from the search
    stopped after ``n`` CMA-ES evaluations (``<name>-<n>.yaml``, under ``"at"``): what a
    smaller budget finds."""
    from hexapod_env.controllers import GAIN_NAMES

    def score(factors):
        return _mean_of(factor_scores(env_kwargs, factors, search_seeds, cache, name), "return")

    def validate(factors):
        return factor_scores(env_kwargs, factors, validation_seeds, cache, name)

    history = cmaes_search(
        score, GAIN_NAMES, gain_range, evaluations, seed=seed, sigma=sigma, extra=extra
    )

    def keep(points: list[dict], file_name: str, trials: int) -> dict:
        chosen = select_on_validation(points, validate, top_k)
        best = chosen["best"]
        search = {
            "sampler": "cmaes",
            "sampler_seed": seed,
            "trials": trials,
            "train_seeds": [int(s) for s in search_seeds],
            "validation_seeds": [int(s) for s in validation_seeds],
            "objective": {"metric": "return", "mode": "max"},
            "train_score": best["score"],
            "engine": "cmaes",
        }
        validation = _mean_metrics(validate(best["gain_factors"]))
        path = _save_baseline(
            out, file_name, env_kwargs, best["gain_factors"], search, validation, command
        )
        return {
            "file": _shown(path),
            "evaluations": trials,
            "episodes": len(points) * len(search_seeds)
            + len(chosen["candidates"]) * len(validation_seeds),
            "best": best,
            "candidates": chosen["candidates"],
        }

    at = {
        int(n): keep(history[: len(extra) + int(n)], f"{name}-{int(n)}", int(n))
        for n in also_at
        if 0 < n < evaluations
    }
    return {
        **keep(history, name, evaluations),
        "env_kwargs": env_kwargs,
        "gain_range": gain_range,
        "sigma": sigma,
        "search_seeds": [int(s) for s in search_seeds],
        "validation_seeds": [int(s) for s in validation_seeds],
        "given": [h for h in history if h["origin"] == "given"],
        "history": [{"x": h["x"], "score": h["score"]} for h in history],
        "at": at,
    }


def _command(spec: str, env_kwargs: dict, seed: int, episodes: int) -> str:
    """The ``eval.evaluate`` command that runs one row on one seed set."""
    parts = ["python", "-m", "hexapod_env.eval.evaluate", "--env", LEG_ENV_ID, "--policy", spec]
    parts += ["--seed", str(seed), "--episodes", str(episodes)]
    if not spec.startswith("tuned:"):  # a tuned file brings its own kwargs
        for key, value in env_kwargs.items():
            if key == "control_mode" and spec.endswith(".zip"):
                continue  # a model acts in the mode it was trained in
            parts += ["--env-kwarg", f"{key}={value}"]
    return shlex.join(parts)


def run_check(
    out: Path,
    test_episodes: int = 20,
    second_episodes: int = 20,
    box_evaluations: int = 60,
    paper_evaluations: int = 100,
    top_k: int = 3,
    models: Sequence[str | Path] | None = None,
    tuned_dir: Path = TUNED_DIR,
    env_overrides: dict | None = None,
    search_seeds: Sequence[int] = tuple(TUNING_TRAIN_SEEDS),
    validation_episodes: int = TUNING_VALIDATION_SEEDS["count"],
    reps: int = 2000,
    command: str = "",
    box_softer: Sequence[float] = (0.5, 0.0),
    tuning_trials: int | None = None,
) -> dict:
    """Run (or resume) the whole check into ``out``; returns the report (see the module
    docstring). ``env_overrides`` go into every env (a test's short episodes: ``n_steps``);
    ``box_softer``: the one-gain-softer points of :func:`box_candidates`; ``tuning_trials``:
    the budget of the shipped ``paper`` file's search (default: the ``trials`` it records),
    at which the ``paper`` search is also stopped, to compare like with like."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    overrides = dict(env_overrides or {})
    cache = EpisodeCache(out / "episodes.jsonl")
    started = time.process_time()
    models = [_shown(m) for m in (models if models is not None else _kept_models())]
    if not models:
        raise ValueError(f"no kept PPO gains model in {MODELS_DIR}")
    validation_seeds = [TUNING_VALIDATION_SEEDS["start"] + k for k in range(validation_episodes)]
    seed_sets = {"test": [TEST_SEED + k for k in range(test_episodes)]}
    if second_episodes:
        seed_sets["second"] = [SECOND_SEED + k for k in range(second_episodes)]
    search_kw = {"top_k": top_k, "search_seeds": search_seeds, "validation_seeds": validation_seeds}

    # (a) the box of PPO gains: its env kwargs, constants inside it
    box = {**box_env_kwargs(models[0]), **overrides}
    for m in models[1:]:
        if {**box_env_kwargs(m), **overrides} != box:
            raise ValueError(f"the models were trained with different env kwargs: {m}")
    box_search = gain_search(
        "ppo_box-best_constant",
        box,
        float(box["gain_range"]),
        box_evaluations,
        cache,
        out,
        command,
        extra=box_candidates(softer=box_softer),
        sigma=0.3,
        **search_kw,
    )
    # (b) the paper hybrid, searched again in the tuning's space, at its budget and beyond
    if tuning_trials is None:
        from hexapod_env.baselines.tuned import load_tuned

        tuning_trials = int(load_tuned(tuned_path("paper", SCENARIO, tuned_dir)).search["trials"])
    paper_kw = {**controller_env_kwargs("paper", SCENARIO), **overrides}
    paper_search = gain_search(
        "paper-cmaes",
        paper_kw,
        TUNING_GAIN_RANGE,
        paper_evaluations,
        cache,
        out,
        command,
        also_at=(tuning_trials,),
        **search_kw,
    )
    # (c) the improved hybrid with the single laws' tuned factors
    improved_kw = {**controller_env_kwargs("improved", SCENARIO), **overrides}
    copied = copied_factors(tuned_dir)
    copied_path = _save_baseline(
        out,
        "improved-copied",
        improved_kw,
        copied,
        {"sampler": "copied", "trials": 0},
        {},
        command,
    )

    shipped = {
        c: f"tuned:{_shown(tuned_path(c, SCENARIO, tuned_dir))}"
        for c in ("paper", "improved", "kinematic", "dynamic")
    }
    rows_spec: dict[str, tuple[list[str], dict]] = {
        "ppo_gains (5 training seeds)" if len(models) == 5 else f"ppo_gains ({len(models)})": (
            models,
            box,
        ),
        "constant:0 (built-in, PPO's box)": (["constant:0"], box),
        "constant:1 (every gain x4, PPO's box corner)": (["constant:1"], box),
        "best constant in PPO's box (search)": ([f"tuned:{box_search['file']}"], overrides),
        "paper, shipped paper-readme.yaml": ([shipped["paper"]], overrides),
        "paper, independent CMA-ES": ([f"tuned:{paper_search['file']}"], overrides),
        **{
            f"paper, CMA-ES stopped at {n} evaluations": ([f"tuned:{stop['file']}"], overrides)
            for n, stop in paper_search["at"].items()
        },
        "improved, shipped improved-readme.yaml": ([shipped["improved"]], overrides),
        "improved, single laws' factors copied in": (
            [f"tuned:{_shown(copied_path)}"],
            overrides,
        ),
        "kinematic, shipped kinematic-readme.yaml": ([shipped["kinematic"]], overrides),
        "dynamic, shipped dynamic-readme.yaml": ([shipped["dynamic"]], overrides),
    }
    metrics = [m for m, _ in HEADLINE] + [k for k in CONTACT_KEYS if k not in dict(HEADLINE)]
    metrics += ["energy_J", "switches"]
    rows: dict[str, dict] = {}
    scores: dict[str, dict[str, list[list[dict]]]] = {}
    for label, (specs, kwargs) in rows_spec.items():
        rows[label] = {"specs": specs, "env_kwargs": kwargs, "seed_sets": {}}
        scores[label] = {}
        for set_name, seeds in seed_sets.items():
            runs = [spec_scores(spec, kwargs, seeds, cache, label) for spec in specs]
            scores[label][set_name] = runs
            rows[label]["seed_sets"][set_name] = {
                "seeds": seeds,
                "commands": [_command(spec, kwargs, seeds[0], len(seeds)) for spec in specs],
                "estimates": row_estimates(runs, metrics, reps),
                "scores": {k: _matrix(runs, k).tolist() for k in metrics},
            }
    claims = (
        ("ppo_gains", next(iter(rows_spec)), "constant:1 (every gain x4, PPO's box corner)"),
        (
            "ppo_gains vs best constant",
            next(iter(rows_spec)),
            "best constant in PPO's box (search)",
        ),
        ("paper search", "paper, independent CMA-ES", "paper, shipped paper-readme.yaml"),
        (
            "improved copied",
            "improved, single laws' factors copied in",
            "improved, shipped improved-readme.yaml",
        ),
        *(
            (
                "paper search at the tuning's budget",
                f"paper, CMA-ES stopped at {n} evaluations",
                "paper, shipped paper-readme.yaml",
            )
            for n in paper_search["at"]
        ),
        ("ppo_gains vs paper search", next(iter(rows_spec)), "paper, independent CMA-ES"),
        *(
            (
                "ppo_gains vs paper search at the tuning's budget",
                next(iter(rows_spec)),
                f"paper, CMA-ES stopped at {n} evaluations",
            )
            for n in paper_search["at"]
        ),
        (
            "improved copied vs dynamic",
            "improved, single laws' factors copied in",
            "dynamic, shipped dynamic-readme.yaml",
        ),
        (
            "dynamic vs kinematic",
            "dynamic, shipped dynamic-readme.yaml",
            "kinematic, shipped kinematic-readme.yaml",
        ),
    )
    comparisons = []
    for name, a, b in claims:
        for set_name in seed_sets:
            for metric, better in HEADLINE:
                comparisons.append(
                    {
                        "claim": name,
                        "a": a,
                        "b": b,
                        "seed_set": set_name,
                        **paired_comparison(
                            scores[a][set_name], scores[b][set_name], metric, better, reps
                        ),
                    }
                )
    report = {
        "env_id": LEG_ENV_ID,
        "scenario": SCENARIO,
        "scenario_env_kwargs": scenario_env_kwargs(SCENARIO),
        "env_overrides": overrides,
        "seeds": {
            "search": [int(s) for s in search_seeds],
            "validation": validation_seeds,
            **seed_sets,
        },
        "ppo_box": box_search,
        "paper_search": paper_search,
        "improved_copied": {"file": _shown(copied_path), "gain_factors": copied},
        "rows": rows,
        "comparisons": comparisons,
        "budget": {
            "episodes_run": cache.added,
            "episodes_dropped": cache.keep_used(),  # of earlier settings, not in this report
            "episodes_kept": len(cache.records),
            "cpu_seconds_this_run": time.process_time() - started,
        },
        "command": command,
    }
    return report


def _shown(path: str | Path) -> str:
    """A path as specs and the report show it: relative to the working folder when inside it
    (so no path of this machine lands in the docs)."""
    try:
        return Path(path).resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def _kept_models() -> list[Path]:
    return sorted(MODELS_DIR.glob("ppo_gains_s*/model.zip"))


# --- the report ---------------------------------------------------------------------------------
def _cell(e: dict, digits: int) -> str:
    if not math.isfinite(e["mean"]):
        return "n/a"
    f = f"{{:.{digits}f}}"
    return f"{f.format(e['mean'])} [{f.format(e['ci_low'])}, {f.format(e['ci_high'])}]"


def markdown(report: dict) -> str:
    """The tables of the report (Markdown)."""
    lines = [
        f"# Independent check: {report['env_id']}, scenario `{report['scenario']}`",
        "",
        "Mean over the seeds [95 % bootstrap interval]; PPO: mean over its training seeds' models "
        "too (both resampled). Searches on the tuning seeds "
        f"{_span(report['seeds']['search'])}, selection on {_span(report['seeds']['validation'])}.",
        "",
    ]
    digits = {"return": 0, "error_3d_mean_mm": 2, "contact/contact_breaks": 1}
    contact_cols = (
        "contact/touchdown_peak_N",
        "contact/support_force_std_N",
        "contact/airborne_fraction",
    )
    for set_name in [k for k in report["seeds"] if k not in ("search", "validation")]:
        seeds = report["seeds"][set_name]
        lines += [
            f"## Seeds {_span(seeds)} ({set_name})",
            "",
            "| controller | return | 3-D error mm | contact breaks | touchdown peak N "
            "| support force std N | airborne share | command |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
        ]
        for label, row in report["rows"].items():
            est = row["seed_sets"][set_name]["estimates"]
            cells = [_cell(est[m], digits[m]) for m, _ in HEADLINE]
            cells += [f"{est[k]['mean']:.{2 if 'fraction' in k else 0}f}" for k in contact_cols]
            commands = row["seed_sets"][set_name]["commands"]
            shown = f"`{commands[0]}`" + (
                f" (and {len(commands) - 1} more models)" if len(commands) > 1 else ""
            )
            lines.append(f"| {label} | " + " | ".join(cells) + f" | {shown} |")
        lines.append("")
    lines += [
        "## Paired differences (a - b, same seeds) [95 % interval]; seeds where a is better",
        "",
        "| claim | seeds | metric | a - b | a better on | verdict |",
        "| --- | --- | --- | ---: | ---: | --- |",
    ]
    for c in report["comparisons"]:
        d = digits[c["metric"]]
        lines.append(
            f"| {c['a']} vs {c['b']} | {c['seed_set']} | {c['metric']} | "
            f"{_cell(c['difference'], d)} | {c['a_better_on_seeds']}/{c['seeds']} | "
            f"{VERDICTS.get(c['verdict'], c['verdict'])} |"
        )
    lines += ["", "## The searches", ""]
    for key in ("ppo_box", "paper_search"):
        s = report[key]
        kept = [(s, f"{len(s['given'])} hand-picked points and CMA-ES (sigma {s['sigma']:g})")]
        kept += [(stop, "the same search stopped") for stop in s["at"].values()]
        for found, how in kept:
            best = found["best"]
            factors = ", ".join(f"{n} {v:.3g}" for n, v in best["gain_factors"].items())
            lines.append(
                f"- `{Path(found['file']).name}`: {how}, {found['evaluations']} evaluations x "
                f"{len(s['search_seeds'])} seeds ({found['episodes']} episodes with the "
                f"re-scoring), gain range {s['gain_range']:g}; kept: return {best['score']:.1f} "
                f"on the search seeds, {best['validation_return']:.1f} on the validation seeds; "
                f"factors {factors}."
            )
    b = report["budget"]
    lines += [
        "",
        f"Episodes kept in `episodes.jsonl`: {b['episodes_kept']}; run by the last command "
        f"(the others came from the file): {b['episodes_run']}, "
        f"{b['cpu_seconds_this_run']:.0f} CPU s. Command: `{report['command']}`.",
        "",
    ]
    return "\n".join(lines)


def _span(seeds: Sequence[int]) -> str:
    seeds = list(seeds)
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))) and len(seeds) > 1:
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


def write_report(report: dict, out: Path) -> None:
    from hexapod_env.eval.metrics import jsonable
    from hexapod_env.folder_files import atomic_write_text

    atomic_write_text(
        out, "independent_check.json", json.dumps(jsonable(report), indent=1, allow_nan=False)
    )
    atomic_write_text(out, "independent_check.md", markdown(report))


def main(argv: list[str] | None = None) -> dict:
    from hexapod_env.cli import check_output_folder

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--test-episodes", type=int, default=20, help="test seeds from 20000")
    parser.add_argument(
        "--second-episodes", type=int, default=20, help="second test set from 20100 (0: none)"
    )
    parser.add_argument("--box-evaluations", type=int, default=60, help="CMA-ES in PPO's box")
    parser.add_argument("--paper-evaluations", type=int, default=100, help="CMA-ES, paper")
    parser.add_argument("--top-k", type=int, default=3, help="candidates re-scored")
    parser.add_argument("--reps", type=int, default=2000, help="bootstrap replications")
    args = parser.parse_args(argv)
    check_output_folder(parser, "--out", args.out)
    if not 1 <= args.test_episodes <= 100 or not 0 <= args.second_episodes <= 100:
        parser.error("--test-episodes must be in 1..100 and --second-episodes in 0..100")
    for flag in ("box_evaluations", "paper_evaluations", "top_k"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag.replace('_', '-')} must be >= 1")
    try:
        import torch

        torch.set_num_threads(1)  # one core per study: the policies are small
    except ImportError:
        pass
    command = shlex.join(
        [
            "python",
            "-m",
            "hexapod_env.eval.studies.independent_check",
            *(argv if argv is not None else sys.argv[1:]),
        ]
    )
    report = run_check(
        args.out,
        test_episodes=args.test_episodes,
        second_episodes=args.second_episodes,
        box_evaluations=args.box_evaluations,
        paper_evaluations=args.paper_evaluations,
        top_k=args.top_k,
        reps=args.reps,
        command=command,
    )
    write_report(report, args.out)
    print(markdown(report))
    return report


if __name__ == "__main__":
    main()
