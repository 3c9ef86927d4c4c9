"""The dataset report (``ikgeo.analysis.data_study``): its checks can fail, the page's study checks its parameters
before it builds or writes anything, and the `paper` preset's settings equal the paper's Table
tab:training-hparams."""

import json

import numpy as np
import pytest

import ikgeo
from ikgeo import data
from ikgeo.analysis.data_study import flange_radius_height, run_data_study, summarize, training_settings, worst_errors


@pytest.fixture(scope="module")
def smoke_train():
    return data.build("panda", "smoke", "train", progress=False, use_cache=False)


def test_worst_error_sees_a_configuration_filed_under_the_wrong_target(smoke_train):
    robot = ikgeo.load_robot("panda")
    assert max(v for v in worst_errors(robot, smoke_train, "se3") if v is not None) < 1e-6
    rows = np.flatnonzero(smoke_train.family == ikgeo.FAMILY_NAMES.index("se3"))
    bad = smoke_train.q.copy()
    bad[rows[3], 0] += 0.01  # 10 mrad on the base joint: millimetres at the flange
    broken = type(smoke_train)(**{**smoke_train.__dict__, "q": bad})
    pos, orn = worst_errors(robot, broken, "se3")
    assert pos > 1.0 and orn > 0.1


def test_summary_counts_and_rank_check(smoke_train):
    report = summarize("panda", "smoke", {"train": smoke_train}, seed=0, rank_samples=4)
    assert report["n"] == 7 and report["workspace"]["r_max"] == 0.85
    for i, (name, e) in enumerate(report["families"].items()):
        assert e["train"]["configurations"] == int((smoke_train.family == i).sum())
        assert e["rank_id"] == e["analytic_id"] == 7 - ikgeo.FAMILIES[name].k
        assert e["train"]["per_target"]["min"] >= 1
        if e["cap"] is not None:
            assert e["train"]["per_target"]["max"] <= e["cap"]
    assert report["families"]["orientation"]["queries"] == "grid"
    with pytest.raises(ValueError, match="rank_samples must be a positive integer"):
        summarize("panda", "smoke", {"train": smoke_train}, seed=0, rank_samples=0)


def test_paper_preset_has_the_papers_training_settings():
    rows = training_settings("paper")
    for setting, paper, ours in rows:
        if setting.startswith("parameters"):
            assert abs(float(ours.rstrip("M")) - float(paper.rstrip("M"))) <= 0.01 * float(paper.rstrip("M"))
        else:
            assert paper == ours, setting
    cpu = {s: o for s, _, o in training_settings("cpu")}
    cycles = len(ikgeo.get_preset("cpu").train.restarts) + 1
    assert cpu["hidden width"] == "256" and cpu["learning rate"].startswith(f"{cycles} cosine cycles")
    panda = {s: o for s, _, o in training_settings("cpu", "panda")}  # the Franka's run: wider, fewer cycles
    run = ikgeo.get_preset("cpu").for_robot("panda")
    assert panda["hidden width"] == f"{run.model.width}" != cpu["hidden width"]
    assert panda["training steps"] == f"{run.train.steps:,}" and "parameters (Franka input)" in panda
    low_t = ikgeo.get_preset("cpu").train.low_t
    t_row = next(v for k, v in cpu.items() if k.startswith("training noise levels"))
    assert t_row.startswith("uniform on {0…99}") and ((low_t is None) == ("probability" not in t_row))


def test_flange_radius_height_draws_training_configurations(smoke_train):
    r, z = flange_radius_height("panda", smoke_train, 40, seed=3)
    assert r.shape == z.shape == (40,) and (r >= 0).all()
    again = flange_radius_height("panda", smoke_train, 40, seed=3)
    assert np.array_equal(r, again[0]) and np.array_equal(z, again[1])  # the seed fixes the draw
    p, _ = ikgeo.load_robot("panda").fk(smoke_train.q)
    r_all, z_all = flange_radius_height("panda", smoke_train, 10 * len(smoke_train.q), seed=3)  # more than there are
    assert np.allclose(np.sort(r_all), np.sort(np.hypot(p[:, 0], p[:, 1]))) and np.allclose(
        np.sort(z_all), np.sort(p[:, 2])
    )
    with pytest.raises(ValueError, match="flange_samples must be a positive integer, got 0"):
        flange_radius_height("panda", smoke_train, 0, seed=3)


def test_run_data_study_checks_its_parameters_then_writes_the_report(tmp_path, monkeypatch):
    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path / "results"))
    monkeypatch.setenv("IKGEO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "results" / "smoke" / "ur5" / "dataset.json"
    with pytest.raises(ValueError, match="seed must be an integer or None, got 1.5"):
        run_data_study("ur5", "smoke", seed=1.5, progress=False)
    with pytest.raises(ValueError, match="flange_samples must be a positive integer, got True"):
        run_data_study("ur5", "smoke", flange_samples=True, progress=False)
    with pytest.raises(ValueError, match="rank_samples must be a positive integer"):
        run_data_study("ur5", "smoke", rank_samples=0, progress=False)
    assert not out.exists()  # a failed run writes nothing
    report, r, z = run_data_study("ur5", "smoke", rank_samples=2, flange_samples=30, write=False, progress=False)
    assert not out.exists() and report["seed"] == ikgeo.get_preset("smoke").seed and r.shape == z.shape == (30,)
    assert set(report["families"]["se3"]) >= {"train", "eval", "rank_id"}
    again, _, _ = run_data_study("ur5", "smoke", rank_samples=2, flange_samples=30, progress=False)
    assert out.read_text() == json.dumps(report, indent=2) + "\n" and again == report
