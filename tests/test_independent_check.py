"""The independent check (hexapod_env.eval.studies.independent_check) on a tiny budget: short
episodes (``n_steps=1``), one or two seeds, a handful of CMA-ES evaluations."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hexapod_env.baselines.tuned import load_tuned
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.eval.protocol import CONTROLLERS, TUNING_TRAIN_SEEDS, tuned_path
from hexapod_env.eval.scoring import score_gain_factors
from hexapod_env.eval.studies import independent_check as ic

SHORT = {"n_steps": 1}  # one gait step after homing: a few hundred agent steps


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("check")
    kwargs = dict(
        test_episodes=2,
        second_episodes=1,
        box_evaluations=3,
        paper_evaluations=3,
        top_k=1,
        models=ic._kept_models()[:1],
        env_overrides=SHORT,
        search_seeds=TUNING_TRAIN_SEEDS[:1],
        validation_episodes=1,
        reps=200,
        command="test",
        box_softer=(),  # constant:0 and constant:1 only
        tuning_trials=2,  # the paper search also stopped after 2 of its 3 evaluations
    )
    first = ic.run_check(out, **kwargs)
    ic.write_report(first, out)
    again = ic.run_check(out, **kwargs)  # resumed: every episode is in episodes.jsonl
    return out, first, again


def test_report_has_every_key_with_finite_numbers(report):
    out, _, _ = report
    written = json.loads((out / "independent_check.json").read_text())
    for key in ("seeds", "ppo_box", "paper_search", "improved_copied", "rows", "comparisons"):
        assert key in written
    assert written["seeds"]["test"] == [20000, 20001]
    assert written["seeds"]["second"] == [ic.SECOND_SEED]
    assert all(s < 80_000 for k in ("test", "second") for s in written["seeds"][k])
    assert len(written["rows"]) == 11
    assert written["paper_search"]["at"]["2"]["evaluations"] == 2
    for row in written["rows"].values():
        for seed_set in ("test", "second"):
            estimates = row["seed_sets"][seed_set]["estimates"]
            for metric in ("return", "error_3d_mean_mm", "contact/contact_breaks"):
                e = estimates[metric]
                assert all(math.isfinite(e[k]) for k in ("mean", "ci_low", "ci_high"))
                assert e["ci_low"] <= e["mean"] <= e["ci_high"]
    claims = {c["claim"] for c in written["comparisons"]}
    assert {"ppo_gains", "paper search", "improved copied"} <= claims
    for c in written["comparisons"]:
        assert c["verdict"] in ("a", "b", "tie")
        assert math.isfinite(c["difference"]["mean"])
    text = (out / "independent_check.md").read_text()
    assert "python -m hexapod_env.eval.evaluate" in text
    for name in ("ppo_box-best_constant", "paper-cmaes", "paper-cmaes-2", "improved-copied"):
        load_tuned(out / f"{name}.yaml")  # a valid tuned-baseline file


def test_a_second_run_runs_nothing_and_reports_the_same(report):
    _, first, again = report
    assert first["budget"]["episodes_run"] > 0
    assert again["budget"]["episodes_run"] == 0
    assert again["rows"] == first["rows"]


def test_the_copied_factors_are_the_single_laws_tuned_ones(report):
    out, _, _ = report
    copied = load_tuned(out / "improved-copied.yaml")
    assert copied.env_kwargs["variant"] == "improved" and "law" not in copied.env_kwargs
    for controller in ("kinematic", "dynamic"):
        source = load_tuned(tuned_path(controller, "readme"))
        for name in CONTROLLERS[controller]["gains"]:
            assert copied.gain_factors[name] == source.gain_factors[name]
    assert set(copied.gain_factors) == set(GAIN_NAMES)


def test_best_constant_is_inside_the_box_and_beats_constant_zero(tmp_path):
    model = ic._kept_models()[0]
    box = {**ic.box_env_kwargs(model), **SHORT}
    assert box["control_mode"] == "gains" and box["gain_range"] == 4.0
    seeds = TUNING_TRAIN_SEEDS[:1]
    search = ic.gain_search(
        "box",
        box,
        box["gain_range"],
        3,
        ic.EpisodeCache(),
        tmp_path,
        "test",
        extra=(np.zeros(9), np.ones(9)),
        top_k=1,
        search_seeds=seeds,
        validation_seeds=seeds,
    )
    kept = load_tuned(tmp_path / "box.yaml")
    action = kept.action()
    assert np.all(action >= -1.0) and np.all(action <= 1.0)
    assert kept.gain_range == 4.0
    nominal = {n: 1.0 for n in GAIN_NAMES}  # constant:0, scored afresh, not from the search
    zero = score_gain_factors("HexapodLeg-v1", box, nominal, seeds)["return"]
    best = score_gain_factors("HexapodLeg-v1", box, kept.gain_factors, seeds)["return"]
    assert best >= zero
    assert search["best"]["score"] == pytest.approx(best)
    assert len(search["history"]) == 3 + 2


def test_bootstrap_on_hand_built_scores():
    a = np.array([[1.0, 2.0, 3.0, 4.0]])
    e = ic.bootstrap_mean(a, reps=500)
    assert e["mean"] == pytest.approx(2.5)
    assert 1.0 <= e["ci_low"] < 2.5 < e["ci_high"] <= 4.0
    shifted = ic.bootstrap_mean(a + 1.5, a, reps=500)  # the same seeds: no seed noise left
    assert shifted == pytest.approx({"mean": 1.5, "ci_low": 1.5, "ci_high": 1.5})
    runs = np.array([[0.0, 0.0], [2.0, 2.0]])  # two runs: their spread is in the interval
    e = ic.bootstrap_mean(runs, reps=500)
    assert e["mean"] == pytest.approx(1.0) and e["ci_low"] == 0.0 and e["ci_high"] == 2.0
    assert math.isnan(ic.bootstrap_mean(np.array([[1.0, np.nan]]))["mean"])


def test_paired_comparison_verdicts():
    low = [[{"err": v} for v in (1.0, 1.1, 0.9, 1.0)]]
    high = [[{"err": v + 1.0} for v in (1.0, 1.1, 0.9, 1.0)]]
    c = ic.paired_comparison(low, high, "err", "lower", reps=300)
    assert c["verdict"] == "a" and c["a_better_on_seeds"] == 4
    assert ic.paired_comparison(low, high, "err", "higher", reps=300)["verdict"] == "b"
    noisy = [[{"err": v} for v in (0.0, 2.0, 0.0, 2.0)]]
    assert ic.paired_comparison(noisy, [[{"err": 1.0}] * 4], "err", "lower")["verdict"] == "tie"


def test_bad_arguments_are_refused(tmp_path):
    with pytest.raises(SystemExit):
        ic.main(["--out", str(tmp_path), "--test-episodes", "0"])
    with pytest.raises(SystemExit):
        ic.main(["--out", str(tmp_path), "--paper-evaluations", "0"])


def test_a_tuned_file_is_known_by_its_controller_not_its_provenance(tmp_path):
    from dataclasses import replace

    from hexapod_env.baselines.tuned import save_tuned

    shipped = load_tuned(tuned_path("paper", "readme"))
    a = save_tuned(shipped, tmp_path / "a.yaml")
    b = save_tuned(replace(shipped, provenance={"command": "another"}), tmp_path / "b.yaml")
    faster = {**shipped.gain_factors, "position_kp": 1.0}
    c = save_tuned(replace(shipped, gain_factors=faster), tmp_path / "c.yaml")
    ids = [ic._spec_identity(f"tuned:{p}") for p in (a, b, c)]
    assert ids[0] == ids[1] != ids[2]


def test_the_cache_keeps_what_the_report_used(tmp_path):
    path = tmp_path / "episodes.jsonl"
    cache = ic.EpisodeCache(path)
    cache.put("k1", "x", 1, {"return": -1.0, "phases/swing/x/mean_mm": 2.0})
    cache.put("k2", "x", 2, {"return": float("nan")})
    with path.open("a") as fh:
        fh.write('{"key": "k3", "metr')  # a line cut short by a stop
    again = ic.EpisodeCache(path)
    assert again.get("k1") == {"return": -1.0}  # only the kept metrics
    assert again.get("k2") == {"return": None} and again.get("k3") is None
    fresh = ic.EpisodeCache(path)
    fresh.get("k1")
    assert fresh.keep_used() == 1
    assert set(ic.EpisodeCache(path).records) == {"k1"}
