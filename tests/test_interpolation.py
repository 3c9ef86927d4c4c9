"""Latent interpolation: pair selection, paths, and the jvp of the decoder against finite differences."""

import numpy as np
import pytest
import torch
from conftest import smoke_environment

import ikgeo
from ikgeo.analysis import interpolation as itp


def test_select_pairs_hits_percentiles(rng):
    q = rng.uniform(-3, 3, size=(60, 6))
    pairs, seps = itp.select_pairs(q, rng=rng)
    assert pairs.shape == (5, 2, 6) and np.all(np.diff(seps) >= 0)
    np.testing.assert_allclose(seps, itp.wrapped_distance(pairs[:, 0], pairs[:, 1]))
    d = itp.wrapped_distance(q[:, None], q[None])[np.triu_indices(60, 1)]
    assert seps[-1] == pytest.approx(d.max())
    with pytest.raises(ValueError, match="at least 2 solutions"):
        itp.select_pairs(q[:1])


def test_wrapped_distance_ignores_full_turns():
    a = np.array([3.1, 0.0])
    b = np.array([-3.1, 2 * np.pi])
    assert itp.wrapped_distance(a, b) == pytest.approx(2 * np.pi - 6.2)


def test_paths_hit_endpoints():
    g = torch.Generator().manual_seed(0)
    xa, xb = torch.randn(3, 8, generator=g), torch.randn(3, 8, generator=g)
    al = torch.linspace(0, 1, 5)
    for mode in ("lin", "slerp"):
        x = itp.latent_paths(xa, xb, al, mode)
        assert x.shape == (3, 5, 8)
        torch.testing.assert_close(x[:, 0], xa, atol=1e-5, rtol=0)
        torch.testing.assert_close(x[:, -1], xb, atol=1e-5, rtol=0)
    with pytest.raises(ValueError, match="mode must be"):
        itp.latent_paths(xa, xb, al, "cubic")


@pytest.fixture(scope="module")
def smoke_model(tmp_path_factory):
    mp = smoke_environment(tmp_path_factory.mktemp("itp"), ["ur5"])
    yield ikgeo.load_model("ur5", "smoke")
    mp.undo()


def test_jvp_matches_finite_differences(smoke_model):
    tm = smoke_model
    g = torch.Generator().manual_seed(0)
    x = torch.randn(6, 12, generator=g, dtype=torch.float64)
    v = torch.randn(6, 12, generator=g, dtype=torch.float64)
    c = torch.zeros(6, 15, dtype=torch.float64)
    tm.denoiser.double()
    try:
        q, u = itp.directional_derivative(tm, x, v, c, 20)
        h = 1e-5
        fd = (itp.decode_paths(tm, x + h * v, c, 20) - itp.decode_paths(tm, x - h * v, c, 20)) / (2 * h)
        torch.testing.assert_close(u, fd, atol=1e-6, rtol=1e-5)
        torch.testing.assert_close(q, itp.decode_paths(tm, x, c, 20))
    finally:
        tm.denoiser.float()


def test_diagnostics_shapes_and_ranges(smoke_model):
    ur5 = ikgeo.load_robot("ur5")
    ev = ikgeo.data.build("ur5", "smoke", "eval", progress=False)
    t = int(ev.family_targets("position")[0])
    pos_pairs, _ = itp.select_pairs(ev.solutions_of(t))
    out = itp.diagnostics(smoke_model, ur5, ev.constraint(t), pos_pairs, ev.target_condition[t], t_bar=10, n_alpha=5)
    for k in ("rho", "nu", "tau", "pos_mm"):
        assert out[k].shape == (5, 5)
    assert np.all((out["tau"] >= 0) & (out["tau"] <= 1 + 1e-9)) and np.all(out["rho"] >= 0)
    assert np.isnan(out["orn_deg"]).all()
    se3 = int(ev.family_targets("se3")[0])
    sols = ev.solutions_of(se3)
    if len(sols) >= 2:
        pairs, _ = itp.select_pairs(sols)
        out = itp.diagnostics(smoke_model, ur5, ev.constraint(se3), pairs, ev.target_condition[se3], 10, n_alpha=3)
        assert np.isnan(out["tau"]).all()  # k = n: no tangent space
    out = itp.diagnostics(
        smoke_model,
        ur5,
        ev.constraint(t),
        pos_pairs[:1],
        ev.target_condition[t],
        10,
        n_alpha=3,
        mode="slerp",
        derivatives=False,
    )
    assert out["pos_mm"].shape == (1, 3) and "rho" not in out


def test_diagnostics_batched_over_targets_equals_one_by_one(smoke_model):
    ur5 = ikgeo.load_robot("ur5")
    ev = ikgeo.data.build("ur5", "smoke", "eval", progress=False)
    tids = [int(t) for t in ev.family_targets("line")[:3]]
    pairs = np.stack([itp.select_pairs(ev.solutions_of(t))[0] for t in tids])
    cons = [ev.constraint(t) for t in tids]
    batched = itp.diagnostics(smoke_model, ur5, cons, pairs, ev.target_condition[tids], 10, n_alpha=4, chunk=7)
    for g, t in enumerate(tids):
        one = itp.diagnostics(smoke_model, ur5, cons[g], pairs[g], ev.target_condition[t], 10, n_alpha=4)
        for k in ("q", "pos_mm", "rho", "tau"):
            np.testing.assert_allclose(batched[k][g], one[k], rtol=1e-3, atol=1e-4)  # float32, other batch sizes
    with pytest.raises(ValueError, match="pairs must be"):
        itp.diagnostics(smoke_model, ur5, cons, pairs[:2], ev.target_condition[tids], 10, n_alpha=4)
