"""The trained-model study: bootstrap over targets, the mean and 90th percentile beside the median, the
exact-marginal start, eval.csv parsing, and the held-out column reproducing the sample-error table (smoke
models)."""

import numpy as np
import pytest
import torch
from conftest import smoke_environment

from ikgeo.analysis.diffusion_study import (
    error_summary,
    exact_start_latents,
    learning_curve,
    run_diffusion_study,
)
from ikgeo.analysis.stats import median_ci
from ikgeo.constraints import FAMILY_NAMES


@pytest.fixture(scope="module")
def smoke_env(tmp_path_factory):
    root = tmp_path_factory.mktemp("ds")
    mp = smoke_environment(root, ["ur5"])
    yield root
    mp.undo()


def test_median_ci_resamples_targets_not_samples():
    rng = np.random.default_rng(0)
    per_target = rng.lognormal(size=25)
    one = median_ci(per_target[:, None])
    five = median_ci(np.repeat(per_target[:, None], 5, axis=1))  # five identical samples per target
    assert one["ci_low"] < one["median"] < one["ci_high"]
    # copies of a target's samples add no information: the interval must not shrink
    assert five["ci_high"] - five["ci_low"] == pytest.approx(one["ci_high"] - one["ci_low"], rel=0.15)
    assert median_ci(np.full((4, 3), np.nan)) is None
    assert median_ci(np.ones((1, 3))) == {"median": 1.0, "ci_low": 1.0, "ci_high": 1.0}


def test_error_summary_adds_mean_and_p90_to_the_median_ci():
    errors = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 100.0], [0.5, 0.25, 7.0], [9.0, 8.0, 6.0]])
    got = error_summary(errors, seed=3)
    assert {k: got[k] for k in ("median", "ci_low", "ci_high")} == median_ci(errors, 3)
    assert got["mean"] == pytest.approx(np.mean(errors)) and got["mean"] == pytest.approx(145.75 / 12)
    assert got["p90"] == pytest.approx(np.percentile(errors, 90)) and got["p90"] == pytest.approx(8.9)
    assert got["mean"] > got["p90"] > got["median"]  # one far error: the mean is not the median
    with_nan = np.vstack([errors, [np.nan, np.nan, np.nan]])  # NaN is ignored, as by the median
    assert error_summary(with_nan, seed=3)["mean"] == pytest.approx(got["mean"])
    assert error_summary(with_nan, seed=3)["p90"] == pytest.approx(got["p90"])
    assert error_summary(np.full((4, 3), np.nan)) is None


def test_exact_start_latents_mix_a_solution_with_the_noise():
    from ikgeo.diffusion.encoding import Normalizer

    rng = np.random.default_rng(1)
    sets = [rng.uniform(-3, 3, size=(m, 6)) for m in (3, 5)]
    norm = Normalizer.fit(np.concatenate(sets))
    eps = torch.randn(2 * 4, 12, generator=torch.Generator().manual_seed(0))
    assert torch.equal(exact_start_latents(sets, norm, 0.0, eps, rng), eps)
    clean = norm.decode(exact_start_latents(sets, norm, 1.0, eps, rng)).double().numpy()
    for i, sol in enumerate(sets):  # every clean start is one of its own target's solutions
        d = np.abs(np.angle(np.exp(1j * (clean[4 * i : 4 * i + 4, None] - sol[None])))).max(axis=2)
        assert (d.min(axis=1) < 1e-5).all()


def test_learning_curve_reads_eval_csv(tmp_path, monkeypatch):
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path))
    assert learning_curve("ur5", "smoke")["steps"] == []
    run = tmp_path / "ur5-smoke"
    run.mkdir()
    header = ["step"] + [f"{f}:{k}" for f in FAMILY_NAMES for k in ("pos_mm", "orn_deg")]
    row = ["10"] + ["1.5" if k == "pos_mm" else "" for f in FAMILY_NAMES for k in ("pos_mm", "orn_deg")]
    (run / "eval.csv").write_text(",".join(header) + "\n" + ",".join(row) + "\n")
    curve = learning_curve("ur5", "smoke")
    assert curve["steps"] == [10]
    assert curve["families"]["plane"] == {"pos_mm": [1.5], "orn_deg": [None]}


def test_heldout_column_is_the_sample_error_table(smoke_env):
    import ikgeo
    from ikgeo.diffusion.evaluate import sample_errors

    res = run_diffusion_study("ur5", "smoke", samples_per_target=3, train_targets=2, seed=4, progress=False)
    tm = ikgeo.load_model("ur5", "smoke")
    table = sample_errors(
        tm.denoiser, tm.normalizer, tm.schedule, ikgeo.load_robot("ur5"), "smoke", samples_per_target=3, seed=4
    )
    for fam in FAMILY_NAMES:
        for metric in ("pos_mm", "orn_deg"):
            got = res["families"][fam]["heldout"][metric]
            assert (got is None) == (table[fam][metric] is None)
            if got is not None:
                assert got["median"] == pytest.approx(table[fam][metric], rel=1e-9)
                stats = table[fam]["statistics"][metric]  # the same errors as samples.json's statistics
                assert got["mean"] == pytest.approx(stats["mean"], rel=1e-9)
                assert got["p90"] == pytest.approx(stats["p90"], rel=1e-9)
                assert got["ci_low"] <= got["median"] <= got["ci_high"]
        assert res["families"][fam]["exact_start"]["orn_deg" if fam == "orientation" else "pos_mm"] is not None
        assert res["families"][fam]["heldout"]["rows"] == pytest.approx(table[fam]["rows"], rel=1e-9)
    assert (smoke_env / "results" / "smoke" / "ur5" / "diffusion.json").exists()
    assert res["params"]["renoise_passes"] == 2 and res["families"]["se3"]["renoised"]["orn_deg"] is not None
    with pytest.raises(ValueError, match="train_targets must be a positive integer"):
        run_diffusion_study("ur5", "smoke", train_targets=0, progress=False)
    with pytest.raises(ValueError, match="renoise_passes must be a positive integer"):
        run_diffusion_study("ur5", "smoke", renoise_passes=0, progress=False)
