"""The summary page's verdicts (``ikgeo.analysis.scorecard``) follow the results files: a changed value flips
its verdict and is named, a missing file is reported as not run."""

import copy
import json
import shutil

import pytest

from ikgeo.analysis.scorecard import (
    TO_EXPLAIN,
    UNTESTABLE,
    divergence_level,
    error_floor_level,
    error_ratios,
    fig2_levels,
    id_verdicts,
    interp_verdicts,
    sample_verdicts,
    scorecard,
    t_bar_margins,
)
from ikgeo.paths import REPO, read_results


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


def test_t_bar_margin_is_the_runner_up_over_the_lowest_error_level():
    sweep = {"all": {"50": 1.5, "70": 1.0, "99": 1.012}}
    line = {"t_bar": 60, "sweep": sweep, "lowest_error": {"t_bar": 70}}  # the table's level off the grid
    same = {"t_bar": 70, "sweep": sweep, "lowest_error": {"t_bar": 70}}  # the two levels coincide
    single = {"t_bar": 35, "sweep": {"all": {"35": 2.0}}, "lowest_error": {"t_bar": 35}}
    absent = {"t_bar": 99, "sweep": sweep}  # no lowest-error comparison in the file
    res = {"families": {"line": line, "plane": same, "se3": single, "position": absent}}
    line, same, single, absent = t_bar_margins(res)
    assert (line["t_bar"], line["lowest_error"], line["runner_up"]) == (60, 70, 99)
    assert line["margin"] == pytest.approx(0.012)
    assert (same["t_bar"], same["lowest_error"], same["runner_up"]) == (70, 70, 99)
    assert same["margin"] == pytest.approx(0.012)
    assert single["runner_up"] is None and single["margin"] is None  # one level: nothing to weigh
    assert absent["lowest_error"] is None and absent["runner_up"] is None and absent["margin"] is None


# The paper's statements the scorecard adds, on the committed results and on edited copies that flip them.


def _edit(results, robot, section, change):
    """Apply ``change`` to the copied ``<section>.json`` of ``robot`` and write it back."""
    path = results / robot / f"{section}.json"
    res = json.loads(path.read_text())
    change(res)
    path.write_text(json.dumps(res))


def _all(results, robot, section, key, value):
    def change(res):
        for e in res["families"].values():
            e[key] = value(e) if callable(value) else value

    _edit(results, robot, section, change)


@pytest.fixture(scope="module")
def committed_card():
    return scorecard("cpu")


def test_nu_range_and_pooled_medians_on_the_committed_results(committed_card):
    ur5 = _find(committed_card, "ur5", "interpolation", "ν_med of every condition")
    panda = _find(committed_card, "panda", "interpolation", "ν_med of every condition")
    assert (ur5["passed"], ur5["total"], panda["passed"], panda["total"]) == (2, 7, 1, 7)
    assert not ur5["holds"] and "Plane: 2.42" in ur5["misses"] and ur5["measured"] == "ν_med 0.03–2.42"
    assert "0.03–1.45" in ur5["claim"] and "Section sec:interpolation" in ur5["claim"]
    rho = _find(committed_card, None, "interpolation", "the median of ρ_med")
    nu = _find(committed_card, None, "interpolation", "the median of ν_med")
    assert rho["holds"] and rho["measured"] == "0.434 over 14 conditions, ×1.24" and "0.350" in rho["claim"]
    assert not nu["holds"] and nu["misses"] == ["1.78 vs 0.82 (×2.17)"] and nu["robots"] == ["ur5", "panda"]


def test_nu_flips_when_it_lies_in_the_paper_range(results):
    for robot in ("ur5", "panda"):
        _all(results, robot, "interpolation", "nu_med", 0.8)
    card = scorecard("cpu")
    assert _find(card, "ur5", "interpolation", "ν_med of every condition")["holds"]
    assert _find(card, None, "interpolation", "the median of ν_med")["holds"]
    _all(results, "ur5", "interpolation", "rho_med", lambda e: 3 * e["rho_med"])
    _all(results, "panda", "interpolation", "rho_med", lambda e: 3 * e["rho_med"])
    assert not _find(scorecard("cpu"), None, "interpolation", "the median of ρ_med")["holds"]


def test_linear_range_lin_vs_sph_and_tau_p5_on_the_committed_results(committed_card):
    rng = _find(committed_card, "panda", "interpolation", "the median errors of linear interpolation lie")
    assert not rng["holds"] and rng["measured"] == "0.56–2.45 mm, 0.51–0.58°" and "0.40–2.41 mm" in rng["claim"]
    assert rng["misses"] == ["Line + Orientation position: 2.45 mm"]
    ur5 = _find(committed_card, "ur5", "interpolation", "straight-line and spherical")
    panda = _find(committed_card, "panda", "interpolation", "straight-line and spherical")
    assert (ur5["passed"], ur5["total"], ur5["holds"]) == (10, 10, True)
    assert (panda["passed"], panda["total"], panda["holds"]) == (10, 10, True)
    assert ur5["measured"] == "straight-line median lower on 10 of 10"
    se3 = _find(committed_card, "ur5", "interpolation", "on the discrete (ID 0) condition straight-line")
    assert se3["holds"] and se3["caveat"].endswith("here they overlap")
    tau = _find(committed_card, "ur5", "interpolation", "τ_p5 falls below")
    assert not tau["holds"] and tau["misses"] == ["Line + Orientation: named, not below here"]
    tau = _find(committed_card, "panda", "interpolation", "τ_p5 falls below")
    assert not tau["holds"] and tau["misses"] == ["SE(3): below here, not named"]
    assert tau["caveat"].endswith("on Plane, Line")  # the paper's table, beside its text


def test_linear_range_lin_vs_sph_and_tau_p5_flip(results):
    def change(res):
        res["families"]["line"]["lin"]["pos_mm"]["median"] = 3.0  # above the paper's 2.41 mm
        for e in res["families"].values():
            e["sph"] = json.loads(json.dumps(e["lin"]))  # identical CIs: all overlap
        res["families"]["se3"]["sph"]["pos_mm"]["median"] = 0.5  # spherical lower on the discrete condition
        res["families"]["line+orientation"]["tau_p5"] = 0.5  # below τ_rand = 0.577, where the paper names it

    _edit(results, "ur5", "interpolation", change)
    card = scorecard("cpu", ["ur5"])
    rng = _find(card, "ur5", "interpolation", "the median errors of linear interpolation lie")
    assert not rng["holds"] and rng["misses"] == ["Line position: 3.00 mm"]
    assert _find(card, "ur5", "interpolation", "straight-line and spherical")["passed"] == 10
    assert not _find(card, "ur5", "interpolation", "on the discrete (ID 0) condition straight-line")["holds"]
    assert _find(card, "ur5", "interpolation", "τ_p5 falls below")["holds"]


def test_divergence_and_floor_rules():
    values = [5, 10, 15, 20, 50, 60]
    assert divergence_level(values, [3, 3, 3, 3, 3, 5], 3, 15) == 60
    assert divergence_level(values, [9, 3, 3, 3.4, 2.5, 3], 3, 15) == 50  # a miss below t = 15 does not count
    assert divergence_level(values, [3] * 6, 3, 15) is None  # exact to the end of the sweep
    grid = [5, 35, 50, 99]
    medians = [[30.0, 60.0], [1.4, 3.1], [1.2, 2.4], [1.0, 2.0]]
    assert error_floor_level(grid, medians) == 50  # at 35 the widest pairs are still above 1.5× their floor
    assert error_floor_level(grid, medians, factor=1.6) == 35
    assert error_floor_level([], []) is None


def test_fig2_coincidence_on_the_committed_results_and_flipped(committed_card, results):
    ur5 = _find(committed_card, "ur5", "interpolation", "the noise level where Score-SVD† leaves")
    panda = _find(committed_card, "panda", "interpolation", "the noise level where Score-SVD† leaves")
    assert (ur5["passed"], ur5["total"], panda["passed"], panda["total"]) == (6, 6, 7, 7)
    assert ur5["caveat"] == "SE(3): Score-SVD† never leaves n − k on the sweep, not counted"
    assert ur5["measured"].startswith("leaves / floor: Plane 60 / 50, Line 70 / 50, Position 70 / 50")
    assert "Plane + Orientation 70 / 70" in ur5["measured"] and "SE(3) – / 50" in ur5["measured"]
    assert panda["measured"].startswith("leaves / floor: Plane 60 / 70, Line 60 / 50")
    ids, interp = (read_results("cpu", "panda", s) for s in ("intrinsic_dim", "interpolation"))
    assert [r["divergence"] for r in fig2_levels(ids, interp)] == [60, 60, 60, 70, 60, 60, 60]
    assert [r["floor"] for r in fig2_levels(ids, interp)] == [70, 50, 50, 50, 50, 70, 50]

    def change(res):
        res["t_sweep"]["families"]["plane"]["score_svd_dagger"][7]["median"] = 1.0  # t = 20: leaves early

    _edit(results, "ur5", "intrinsic_dim", change)
    v = _find(scorecard("cpu", ["ur5"]), "ur5", "interpolation", "the noise level where Score-SVD† leaves")
    assert not v["holds"] and v["misses"] == ["Plane: leaves at t = 20, floor at t̄ = 50"]


def test_baseline_trend_over_the_id_range(committed_card, results):
    v = _find(committed_card, None, "intrinsic_dim", "the neighbourhood baselines drift as the ID grows")
    assert (v["passed"], v["total"], v["holds"]) == (4, 5, False)
    assert v["misses"] == ["PCA (99 %): 0.29 (paper's table 0.65)"] and "this project's threshold" in v["claim"]
    assert v["measured"].startswith("MLE (NN=2) 0.97, MLE (NN=10) 0.93, PCA (90 %) 0.81")
    for robot in ("ur5", "panda"):
        _all(results, robot, "intrinsic_dim", "pca99", lambda e: e["analytic_id"] / 2)  # shortfall grows with ID
    assert _find(scorecard("cpu"), None, "intrinsic_dim", "the neighbourhood baselines drift as")["holds"]


def test_set_aside_verdicts_and_what_flips_them(committed_card, results):
    for robot in ("ur5", "panda"):
        s = _find(committed_card, robot, "samples", "the median error")
        assert s["holds"] and s["status"] == TO_EXPLAIN and "medians, means or another statistic" in s["caveat"]
        ablation = [v for v in committed_card if v["robot"] == robot and v["section"] == "size_ablation"]
        assert ablation and all(v["status"] == UNTESTABLE.format(preset="cpu") for v in ablation)
    assert "×0.12" in _find(committed_card, "ur5", "samples", "the median error")["caveat"]  # UR5 Plane
    _all(results, "ur5", "samples", "pos_mm", lambda e: e["paper_pos_mm"] and e["paper_pos_mm"] * 0.9)
    _all(results, "ur5", "samples", "orn_deg", lambda e: e["paper_orn_deg"] and e["paper_orn_deg"] * 0.9)

    def learned(res):
        for e in res["families"].values():  # every largest-N cell within 5× of a (worse) joint model
            e["joint"] = {m: (None if e[m][-1] is None else e[m][-1]) for m in ("pos_mm", "orn_deg")}

    _edit(results, "ur5", "size_ablation", learned)
    card = scorecard("cpu", ["ur5"])
    assert _find(card, "ur5", "samples", "the median error")["status"] == ""
    assert all(v["status"] == "" for v in card if v["section"] == "size_ablation")
    assert not any(v["status"] for v in card)


def test_the_training_history_verdicts_are_unchanged():
    """id/interp/sample_verdicts feed the training history: same claims and count, no ``status``."""
    ur5 = {s: read_results("cpu", "ur5", s) for s in ("intrinsic_dim", "interpolation", "samples")}
    vs = [*id_verdicts(ur5["intrinsic_dim"], "ur5"), *interp_verdicts(ur5["interpolation"], "ur5")]
    vs += sample_verdicts(ur5["samples"], "ur5")
    assert len(vs) == 9 and sum(v["holds"] for v in vs) == 8 and not any("status" in v for v in vs)


def test_sample_verdict_says_it_compares_medians_and_where_the_paper_lies():
    res = read_results("cpu", "ur5", "samples")
    (v,) = sample_verdicts(res, "ur5")
    assert (v["passed"], v["total"], v["holds"]) == (10, 10, True)  # the pass/fail test is unchanged
    assert v["caveat"] == (
        "the test compares this run's median with the paper's value; Table tab:size-sweep-compare does not state "
        "whether its values are medians, means or another statistic (on 4 of 10 errors the paper's value lies "
        "above this run's mean and 90th percentile too)"
    )
    raised = copy.deepcopy(res)  # a 90th percentile above the paper's Plane value: one fewer lies above all three
    raised["families"]["plane"]["statistics"]["pos_mm"]["p90"] = 5.0
    assert "(on 3 of 10 errors" in sample_verdicts(raised, "ur5")[0]["caveat"]
    old = copy.deepcopy(res)  # a samples.json without statistics (the kept history's): the first clause only
    for e in old["families"].values():
        del e["statistics"]
    assert sample_verdicts(old, "ur5")[0]["caveat"].endswith("means or another statistic")
    old["families"]["plane"]["statistics"] = res["families"]["plane"]["statistics"]  # only Plane's known
    assert "(on 1 of 1 errors" in sample_verdicts(old, "ur5")[0]["caveat"]
