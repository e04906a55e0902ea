"""hexapod_env.eval.aggregate: rliable's IQM and stratified bootstrap intervals, configurations over
training seeds, and a sweep folder's models tested beside the built-in controller and a tuned
baseline."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import yaml
from rliable import metrics as rm
from scipy.stats import trim_mean

from hexapod_env.eval.aggregate import (
    AggregateError,
    _configuration_labels,
    aggregate_sweep,
    collect_trials,
    interval_estimates,
    main,
)


def test_iqm_is_rliables_and_the_interval_brackets_it():
    rng = np.random.default_rng(3)
    scores = {"a": rng.normal(size=(5, 20)), "b": rng.exponential(size=(5, 20)) + 10.0}
    est = interval_estimates(scores, reps=500)
    for name, matrix in scores.items():
        assert est[name]["iqm"] == pytest.approx(rm.aggregate_iqm(matrix), rel=1e-12)
        assert est[name]["iqm"] == pytest.approx(trim_mean(matrix, 0.25, axis=None), rel=1e-12)
        assert est[name]["ci_low"] < est[name]["iqm"] < est[name]["ci_high"]
    # a shift of the scores shifts the interval by the same amount
    assert est["b"]["ci_low"] > 9.0
    assert interval_estimates(scores, reps=500) == est  # seeded bootstrap: reproducible


def test_interval_of_a_single_run_and_undefined_metrics():
    rng = np.random.default_rng(4)
    one = {"r": rng.normal(size=(1, 20)), "undefined": np.full((1, 20), np.nan)}
    runs_only = interval_estimates(one, reps=300)
    assert runs_only["r"]["ci_low"] == pytest.approx(runs_only["r"]["iqm"])
    assert runs_only["r"]["ci_high"] == pytest.approx(runs_only["r"]["iqm"])
    with_tasks = interval_estimates(one, reps=300, task_bootstrap=True)
    assert with_tasks["r"]["ci_high"] - with_tasks["r"]["ci_low"] > 0.1  # episodes resampled
    assert all(np.isnan(v) for v in runs_only["undefined"].values())


def test_configuration_labels_name_what_differs():
    a = {"algo": "ppo", "control_mode": "gains", "env_kwargs": {"terrain": "rough"}}
    b = {"algo": "ppo", "control_mode": "switch", "env_kwargs": {"terrain": "rough"}}
    c = {"algo": "ppo", "control_mode": "switch", "env_kwargs": {"terrain": "flat"}}
    assert _configuration_labels([a, b]) == ["control_mode=gains", "control_mode=switch"]
    assert _configuration_labels([b, c])[1] == "terrain=flat"
    assert _configuration_labels([a]) == ["ppo gains"]


def test_folder_without_finished_trials_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(AggregateError, match="holds no finished train trial"):
        collect_trials(tmp_path)
    (tmp_path / "trials" / "x").mkdir(parents=True)
    (tmp_path / "trials" / "x" / "trial.json").write_text(json.dumps({"config": {"seed": 1}}))
    with pytest.raises(SystemExit) as info:
        main([str(tmp_path)])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "trial x has not finished" in err and "holds no finished train trial" in err
    with pytest.raises(AggregateError, match="model must be"):
        collect_trials(tmp_path, model="last")


@pytest.mark.slow
def test_sweep_folder_models_builtin_and_tuned_on_the_same_seeds(tmp_path):
    from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
    from hexapod_env.controllers import GAIN_NAMES
    from hexapod_env.eval.evaluate import evaluate
    from hexapod_env.train import train as T
    from hexapod_env.train.trainables import hyperparameter_file, train_argv

    config = {
        "env_id": "HexapodLeg-v1",
        "control_mode": "gains",
        "algo": "ppo",
        "seed": 1,
        "timesteps": 64,
        "eval_freq": 64,
        "eval_episodes": 1,
        "env_kwargs": {"n_steps": 1},
        "hyperparameters": {"n_steps": 64, "batch_size": 32, "n_epochs": 1},
    }
    hyper = tmp_path / "hyper.yaml"
    hyper.write_text(yaml.safe_dump(hyperparameter_file(config)))
    T.train(T.parse_args(train_argv(config, tmp_path / "run", hyper)))
    # two "training seeds" of one configuration (the same model twice keeps the test short)
    for seed in (1, 2):
        folder = tmp_path / "sweep" / "trials" / f"t{seed}"
        shutil.copytree(tmp_path / "run", folder / "run")
        (folder / "trial.json").write_text(json.dumps({"config": {**config, "seed": seed}}))
        (folder / "done.json").write_text("{}")
    factors = dict.fromkeys(GAIN_NAMES, 1.5)
    tuned = save_tuned(
        TunedBaseline("stiff", "HexapodLeg-v1", {"control_mode": "gains"}, factors),
        tmp_path / "stiff.yaml",
    )
    report = aggregate_sweep(
        tmp_path / "sweep", episodes=3, seed=20_000, tuned=[str(tuned)], reps=200
    )
    entries = {e["name"]: e for e in report["entries"]}
    assert set(entries) == {"agent: ppo gains", "builtin", "tuned:stiff"}
    agent = entries["agent: ppo gains"]
    assert agent["runs"] == [1, 2] and np.shape(agent["scores"]["return"]) == (2, 3)
    assert np.shape(entries["builtin"]["scores"]["return"]) == (1, 3)
    assert report["test_seeds"] == [20_000, 20_001, 20_002]
    # the same episodes hexapod_env.eval.evaluate runs: the built-in controller's returns match
    direct = evaluate(
        "HexapodLeg-v1",
        ("builtin",),
        episodes=3,
        seed=20_000,
        env_kwargs={"n_steps": 1},
        progress=False,
        plots=False,
    )
    returns = [m["return"] for m in direct["policies"]["builtin"]["per_episode"]]
    np.testing.assert_allclose(entries["builtin"]["scores"]["return"][0], returns)
    assert entries["builtin"]["metrics"]["return"]["iqm"] == pytest.approx(
        rm.aggregate_iqm(np.array([returns]))
    )
    # the tuned gains change the controller: a different error on the same seeds
    assert entries["tuned:stiff"]["metrics"]["x/mean_mm"]["iqm"] != pytest.approx(
        entries["builtin"]["metrics"]["x/mean_mm"]["iqm"]
    )
    out = tmp_path / "sweep" / "aggregate"
    rows = (out / "aggregate.csv").read_text().splitlines()
    assert rows[0].startswith("entry,kind,scenario,runs,episodes,metric,iqm,ci_low,ci_high")
    assert any(
        r.startswith("agent: ppo gains,agent,scenario,2,3,phases/swing/z/max_mm") for r in rows
    )
    assert json.loads((out / "aggregate.json").read_text())["tuned"] == [str(tuned)]
    assert (out / "aggregate.png").stat().st_size > 10_000
