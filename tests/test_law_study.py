"""The law study's grid and drivers (hexapod_env.eval.studies.law_study,
hexapod_env.train.tune_baselines)."""

from pathlib import Path

import gymnasium as gym
import pytest

import hexapod_env  # noqa: F401
from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.eval.studies.law_study import (
    CONTROLLERS,
    SCENARIOS,
    controller_env_kwargs,
    run_study,
    scenario_env_kwargs,
    tuned_path,
)
from hexapod_env.train.sweep import parse_sweep
from hexapod_env.train.tune_baselines import sweep_file


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_every_scenario_and_controller_builds_its_env(scenario):
    for controller in CONTROLLERS:
        env = gym.make("HexapodLeg-v1", **controller_env_kwargs(controller, scenario))
        assert env.unwrapped.control_mode == "gains"
        env.close()
    with pytest.raises(ValueError, match="unknown scenario"):
        scenario_env_kwargs("moon")


def test_tuning_sweeps_search_only_the_controllers_own_gains():
    for controller, spec in CONTROLLERS.items():
        sweep = parse_sweep(sweep_file(controller, "nominal", trials=5))
        factors = sweep.space["gain_factors"]
        searched = {n for n in GAIN_NAMES if isinstance(factors[n], dict)}
        assert searched == set(spec["gains"])
        assert all(factors[n] == 1.0 for n in GAIN_NAMES if n not in searched)
        assert sweep.num_samples == 5 and sweep.trainable == "gains"


def _nominal_file(folder, controller, scenario):
    kwargs = controller_env_kwargs(controller, scenario)
    tuned = TunedBaseline(
        name=f"{controller}-{scenario}",
        env_id="HexapodLeg-v1",
        env_kwargs=kwargs,
        gain_factors={n: 1.0 for n in GAIN_NAMES},
    )
    return save_tuned(tuned, tuned_path(controller, scenario, folder))


def test_nominal_factors_of_the_paper_hybrid_score_as_the_builtin_controller(tmp_path):
    _nominal_file(tmp_path, "paper", "readme")  # only readme: nominal runs the transferred one
    report = run_study(["nominal"], [], episodes=2, tuned_dir=tmp_path, reps=50)
    entries = report["entries"]["nominal"]
    assert set(entries) == {"builtin (untuned)", "paper (tuned)"}
    assert entries["paper (tuned)"]["tuned_on"] == "readme"
    # factors 1 are action 0: the built-in controller, episode for episode
    assert entries["paper (tuned)"]["scores"] == entries["builtin (untuned)"]["scores"]
    est = entries["builtin (untuned)"]["estimates"]["error_3d_mean_mm"]
    assert est["ci_low"] <= est["iqm"] <= est["ci_high"]


@pytest.mark.parametrize("finished", [3, 5])
def test_only_a_search_that_ran_its_whole_budget_is_kept(tmp_path, monkeypatch, finished):
    import yaml

    import hexapod_env.train.sweep
    from hexapod_env.train.tune_baselines import tune

    shipped = Path(__file__).resolve().parents[1] / "baselines" / "tuned" / "dynamic-nominal.yaml"

    def fake_sweep(config, folder, **_):
        """A valid tuned file (the shipped one) whose search ran ``finished`` trials."""
        made = folder / "tuned" / "dynamic-nominal.yaml"
        made.parent.mkdir(parents=True)
        data = yaml.safe_load(shipped.read_text())
        data["search"]["trials"] = finished
        made.write_text(yaml.safe_dump(data, sort_keys=False))

    monkeypatch.setattr(hexapod_env.train.sweep, "run_sweep", fake_sweep)
    kept = tmp_path / "tuned" / "dynamic-nominal.yaml"
    args = (["dynamic"], ["nominal"], tmp_path / "runs", 5, 5, tmp_path / "tuned")
    if finished < 5:  # an interrupted search (Ray Tune stopped early) must not become the file
        with pytest.raises(RuntimeError, match="3 of 5 trials"):
            tune(*args)
        assert not kept.exists()
    else:
        assert tune(*args) == [kept] and kept.is_file()
