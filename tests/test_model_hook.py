"""The analyses take a model other than the preset's checkpoint (``model=``): any ε-predicting network with
``dim`` = 2n, wrapped in a TrainedModel. A wrapper around the smoke denoiser reproduces the default results."""

import dataclasses
import json

import pytest
import torch
from conftest import smoke_environment

from ikgeo.analysis.id_study import run_id_study
from ikgeo.analysis.interp_study import run_interpolation_study
from ikgeo.diffusion import load_model, model_for


class Wrapped(torch.nn.Module):
    """Another network class with the denoiser's interface: ε̂(x (B,2n), t (B,), c (B,15)) -> (B,2n), and ``dim``."""

    def __init__(self, inner, scale: float = 1.0):
        super().__init__()
        self.inner, self.dim, self.scale = inner, inner.dim, scale

    def forward(self, x, t, c):
        return self.scale * self.inner(x, t, c)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    mp = smoke_environment(tmp_path_factory.mktemp("hook"), ["ur5"])
    yield load_model("ur5", "smoke")
    mp.undo()


def test_studies_accept_another_model(smoke):
    other = dataclasses.replace(smoke, denoiser=Wrapped(smoke.denoiser))
    kw = {
        "t": 10,
        "K": 30,
        "baseline_samples": 20,
        "t_sweep": (5, 10),
        "K_sweep": (8, 30),
        "write": False,
        "progress": False,
    }
    a, b = run_id_study("ur5", "smoke", **kw), run_id_study("ur5", "smoke", model=other, **kw)
    assert json.dumps(a["families"]) == json.dumps(b["families"])  # (NaN-safe: NaN != NaN)
    # … and the model passed is the one analysed: a different network gives different scores
    scaled = dataclasses.replace(smoke, denoiser=Wrapped(smoke.denoiser, scale=0.5))
    c = run_id_study("ur5", "smoke", model=scaled, **kw)
    assert c["families"]["plane"]["spectrum_mean"] != a["families"]["plane"]["spectrum_mean"]
    kw = {  # a fixed t̄: the paper's rule would read an ID study of each model
        "targets": 2,
        "n_alpha": 3,
        "t_bar": 20,
        "t_bar_grid": (20, 40),
        "sweep_targets": 1,
        "write": False,
        "progress": False,
    }
    a, b = run_interpolation_study("ur5", "smoke", **kw), run_interpolation_study("ur5", "smoke", model=other, **kw)
    assert json.dumps(a["families"]) == json.dumps(b["families"])


def test_id_estimates_do_not_depend_on_what_ran_before_them(smoke):
    """Each family's draws are its own: other sweep lists leave every estimate and redraw unchanged (with one
    generator shared by the whole study, they changed the draws of every later family), and a sweep point at the
    study's own t or K repeats its estimate."""
    kw = {
        "t": 10,
        "K": 30,
        "baseline_samples": 20,
        "spread_draws": 2,
        "model": smoke,
        "write": False,
        "progress": False,
    }
    a = run_id_study("ur5", "smoke", t_sweep=(5, 10), K_sweep=(8, 30), **kw)
    b = run_id_study("ur5", "smoke", t_sweep=(10, 40, 60), K_sweep=(30,), **kw)
    for fam, e in a["families"].items():
        for key in ("score_svd", "score_svd_dagger"):
            assert e["per_target"][key] == b["families"][fam]["per_target"][key], (fam, key)
            assert e["seed_spread"][key] == b["families"][fam]["seed_spread"][key], (fam, key)
            assert a["t_sweep"]["families"][fam][key][1]["median"] == e[key], (fam, key)
            assert b["K_sweep"]["families"][fam][key][0]["median"] == e[key], (fam, key)
        assert len(e["seed_spread"]["score_svd_dagger"]) == 2
        assert e["seed_spread"]["exact_draws"] == sum(
            v == e["analytic_id"] for v in e["seed_spread"]["score_svd_dagger"]
        )
    with pytest.raises(ValueError, match="spread_draws must be an integer ≥ 0"):
        run_id_study("ur5", "smoke", **{**kw, "spread_draws": -1})


def test_a_model_of_the_wrong_shape_is_refused(smoke):
    with pytest.raises(ValueError, match="dim = 2n = 14 for panda"):
        model_for("panda", "smoke", smoke)
    with pytest.raises(TypeError, match="model must be an ikgeo.diffusion.TrainedModel"):
        model_for("ur5", "smoke", smoke.denoiser)


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"seed": 1.5}, r"seed must be an integer ≥ 0, got 1\.5"),
        ({"baseline_samples": True}, "baseline_samples must be an integer ≥ 12, got True"),
        ({"baseline_samples": 11}, "baseline_samples must be an integer ≥ 12, got 11"),
        ({"K": 0}, "K must be an integer ≥ 1, got 0"),
        ({"baseline_samples": 12, "t": 0}, "t must be an integer in 1…99, got 0"),  # 12 passes; t fails next
    ],
)
def test_the_id_study_names_each_bad_parameter(smoke, bad, match):
    with pytest.raises(ValueError, match=match):
        run_id_study("ur5", "smoke", **{"write": False, "progress": False, **bad})
