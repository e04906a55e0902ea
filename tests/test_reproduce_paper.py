"""The paper's experiment: both variants run, the improved one meets the issue's goals."""

from __future__ import annotations

import json

import pytest

from eval import reproduce_paper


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
    assert improved["switches"] < paper["switches"]
