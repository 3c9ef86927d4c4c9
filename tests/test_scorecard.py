"""The summary page's verdicts (``ikgeo.analysis.scorecard``) follow the results files: a changed value flips
its verdict and is named, a missing file is reported as not run."""

import json
import shutil

import pytest

from ikgeo.analysis.scorecard import error_ratios, scorecard, t_bar_margins
from ikgeo.paths import REPO


@pytest.fixture
def results(tmp_path, monkeypatch):
    for robot in ("ur5", "panda"):
        shutil.copytree(REPO / "results" / "cpu" / robot, tmp_path / "cpu" / robot)
    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path))
    return tmp_path / "cpu"


def _find(verdicts, robot, section, start):
    return next(v for v in verdicts if v["robot"] == robot and v["section"] == section and v["claim"].startswith(start))


def test_a_changed_estimate_flips_its_verdict(results):
    before = _find(scorecard("cpu", ["ur5"]), "ur5", "intrinsic_dim", "Score-SVD†")
    path = results / "ur5" / "intrinsic_dim.json"
    res = json.loads(path.read_text())
    truth = res["families"]["plane"]["analytic_id"]
    res["families"]["plane"]["score_svd_dagger"] = truth - 1.0
    path.write_text(json.dumps(res))
    after = _find(scorecard("cpu", ["ur5"]), "ur5", "intrinsic_dim", "Score-SVD†")
    assert after["passed"] == before["passed"] - 1 and not after["holds"]
    assert f"Plane: {truth - 1:g} vs {truth}" in after["misses"]


def test_sample_errors_against_twice_the_paper(results):
    path = results / "ur5" / "samples.json"
    res = json.loads(path.read_text())
    e = res["families"]["position"]
    e["pos_mm"] = 2.01 * e["paper_pos_mm"]
    path.write_text(json.dumps(res))
    v = _find(scorecard("cpu", ["ur5"]), "ur5", "samples", "the median error")
    assert not v["holds"] and any(m.startswith("Position position") for m in v["misses"])
    ratios = error_ratios("samples", res, "ur5")
    assert len(ratios) == v["total"] and max(r["ratio"] for r in ratios) == pytest.approx(2.01)


def test_missing_results_are_not_run(results):
    (results / "panda" / "interpolation.json").unlink()
    v = [v for v in scorecard("cpu") if v["robot"] == "panda" and v["section"] == "interpolation"]
    assert len(v) == 1 and v[0]["holds"] is None


def test_bad_arguments():
    with pytest.raises(ValueError, match="preset must be one of"):
        scorecard("gpu")
    with pytest.raises(ValueError, match="robot"):
        scorecard("cpu", ["ur7"])
    with pytest.raises(ValueError, match="section must be"):
        error_ratios("ablation", {"families": {}}, "ur5")


def test_t_bar_margin_is_the_runner_up_over_the_chosen_level():
    fam = {"t_bar": 70, "sweep": {"all": {"50": 1.5, "70": 1.0, "99": 1.012}}}
    res = {"families": {"line": fam, "se3": {"t_bar": 35, "sweep": {"all": {"35": 2.0}}}}}
    line, se3 = t_bar_margins(res)
    assert (line["t_bar"], line["runner_up"]) == (70, 99) and line["margin"] == pytest.approx(0.012)
    assert se3["runner_up"] is None and se3["margin"] is None  # a fixed t̄: nothing to weigh
