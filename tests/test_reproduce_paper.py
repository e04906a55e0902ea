"""The paper's experiment: both variants run, the improved one meets the issue's goals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hexapod_env.eval.studies import reproduce_paper


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    metrics = reproduce_paper.main(["--json", str(out / "m.json"), "--plots", str(out / "plots")])
    return metrics, out


def test_json_has_the_documented_layout(result):
    metrics, out = result
    saved = json.loads((out / "m.json").read_text())
    for variant in ("paper", "improved"):
        for axis in ("x", "y", "z"):
            assert set(saved[variant][axis]) == {"mean_mm", "max_mm"}
        assert isinstance(saved[variant]["switches"], int)
    assert saved == json.loads(json.dumps(metrics))
    assert len(list((out / "plots").glob("*.png"))) == 9


def test_paper_variant_is_at_least_as_good_as_the_paper(result):
    m = result[0]["paper"]
    assert m["status"] == "ok"
    assert m["y"]["max_mm"] < 1.0  # OY error below 1 mm
    assert m["x"]["mean_mm"] < 10.0  # OX mean below 1 cm
    assert m["z"]["mean_mm"] < 12.0  # OZ mean about 1 cm
    assert m["z"]["max_mm"] > 10.0  # and it shows the error peaks of the hard switch


def test_improved_variant_meets_the_goals_and_removes_the_spikes(result):
    paper, improved = result[0]["paper"], result[0]["improved"]
    assert improved["z"]["max_mm"] <= 5.0
    assert improved["x"]["mean_mm"] <= 1.0 and improved["z"]["mean_mm"] <= 1.0
    assert improved["y"]["max_mm"] <= 0.1
    assert improved["z"]["max_mm"] < paper["z"]["max_mm"] / 4
    # with support read as contact both switch only at the phase changes (homing end, then
    # touchdown and lift-off of each of the 3 steps); the paper's hard switch is what costs
    assert improved["switches"] == paper["switches"] == 7


@pytest.mark.parametrize("variant", ["paper", "improved"])
def test_fixed_mount_support_reads_as_contact(variant):
    """Support: the largest fused mass is D on >= 98 % of the ticks and it hardly changes;
    with the loaded profile (X = 5 N) the unloaded foot is a contradiction most of the time."""
    shares, changes = {}, {}
    for profile in ("fixed", "loaded"):
        run = reproduce_paper.run_paper_experiment(
            variant, force_profile=reproduce_paper.FORCE_PROFILES[profile]
        )
        winner = np.argmax(run.masses[run.phase == 2], axis=1)
        shares[profile] = np.bincount(winner, minlength=4) / len(winner)
        changes[profile] = int(np.sum(winner[1:] != winner[:-1]))
    assert shares["fixed"][0] >= 0.98 and changes["fixed"] <= 10
    assert shares["loaded"][3] > 0.7 and changes["loaded"] > 100  # D n C, flipping


def test_the_default_force_profile_follows_the_mount():
    fixed = reproduce_paper.run_paper_experiment("improved")
    explicit = reproduce_paper.run_paper_experiment(
        "improved", force_profile=reproduce_paper.FORCE_PROFILES["fixed"]
    )
    np.testing.assert_array_equal(fixed.foot, explicit.foot)
    rail = reproduce_paper.run_paper_experiment("improved", mount="rail", payload_kg=1.0)
    rail_loaded = reproduce_paper.run_paper_experiment(
        "improved",
        mount="rail",
        payload_kg=1.0,
        force_profile=reproduce_paper.FORCE_PROFILES["loaded"],
    )
    np.testing.assert_array_equal(rail.foot, rail_loaded.foot)


# --- the opt-in options of docs/paper_fidelity.md -------------------------------------------------


@pytest.fixture(scope="module")
def loaded():
    return reproduce_paper.main(["--preset", "paper-loaded", "--fidelity"])


def test_paper_loaded_puts_the_oz_error_into_support(loaded, capsys):
    """The paper's pattern (Sec. 7: the error in the support phase, where the leg carries the
    platform), with its bounds OY < 1 mm and OX mean < 1 cm, and OZ of the paper's size."""
    m = loaded["paper"]
    assert m["status"] == "ok"
    assert m["phases"]["support"]["z"]["mean_mm"] > 1.5 * m["phases"]["swing"]["z"]["mean_mm"]
    assert m["x"]["mean_mm"] < 10.0 and m["y"]["max_mm"] < 1.0
    assert 7.0 < m["z"]["mean_mm"] < 13.0 and 30.0 < m["z"]["max_mm"] < 60.0
    f = m["fidelity"]
    # the dwell is a "specific point" of the stable-state input: kinematic; the stroke dynamic
    assert f["law_share_dynamic"]["dwell"] == 0.0 and f["law_share_dynamic"]["stroke"] > 0.99
    assert f["oz"]["support_mean_mm"] > f["oz"]["swing_mean_mm"]


def test_a_preset_is_overridden_by_explicit_options(loaded):
    lighter = reproduce_paper.main(["--preset", "paper-loaded", "--payload-kg", "10"])
    assert lighter["paper"]["z"]["mean_mm"] < loaded["paper"]["z"]["mean_mm"]
    with pytest.raises(SystemExit):
        reproduce_paper.main(["--kinematic-gain-scale", "0"])


def test_default_fidelity_numbers_show_the_reversed_pattern():
    """On the fixed mount the OZ error is in swing and the kinematic error is the one that
    turns more often (the numbers of docs/paper_fidelity.md)."""
    run = reproduce_paper.run_paper_experiment("paper")
    f = reproduce_paper.fidelity_numbers(run)
    assert f["oz"]["swing_mean_mm"] > 10 * f["oz"]["support_mean_mm"]
    osc = f["oscillation"]
    assert osc["kinematic"]["turning_points_per_s"] > 2 * osc["dynamic"]["turning_points_per_s"]
    assert osc["kinematic"]["ripple_mm"] > osc["dynamic"]["ripple_mm"]
    assert len(f["switch_times_s"]) == run.metrics["switches"] == 7


def test_stable_state_dwell_holds_the_kinematic_law_and_keeps_the_true_phase():
    base = reproduce_paper.run_paper_experiment("paper")
    dwell = reproduce_paper.run_paper_experiment("paper", stable_state="homing+dwell")
    np.testing.assert_array_equal(base.phase, dwell.phase)
    mask = reproduce_paper.dwell_mask(reproduce_paper.GaitParams(), dwell.t)
    assert mask.sum() == 3000  # three 1 s dwells
    assert np.all(dwell.dynamic[mask] == 0.0) and base.dynamic[mask].mean() > 0.9
    with pytest.raises(ValueError, match="stable_state"):
        reproduce_paper.run_paper_experiment("paper", stable_state="points")


def test_printed_model_runs_and_moves_the_error():
    """The printed H, C, G (numpy controller, ~10 s): the spurious G1 drives the coxa, OY is
    no longer 0, and the support error grows."""
    correct = reproduce_paper.run_paper_experiment("paper").metrics
    printed = reproduce_paper.run_paper_experiment("paper", model="printed").metrics
    assert printed["status"] == "ok"
    assert correct["y"]["max_mm"] < 1e-9 and printed["y"]["max_mm"] > 1.0
    support = [m["phases"]["support"]["x"]["mean_mm"] for m in (correct, printed)]
    assert support[1] > 3 * support[0]
