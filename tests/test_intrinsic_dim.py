"""Score-SVD and Score-SVD† against exact scores of synthetic manifolds (no training)."""

import numpy as np
import pytest
import torch

from ikgeo.analysis import gap_estimate, score_svd
from ikgeo.diffusion import Schedule


class SubspaceGaussianEps(torch.nn.Module):
    """Exact ε for data N(0, A Aᵀ) on a d-dimensional linear subspace (A: n×d orthonormal)."""

    def __init__(self, A, schedule):
        super().__init__()
        self.P, self.schedule = A @ A.T, schedule

    def forward(self, x, t, c):
        ab = self.schedule.alpha_bar_at(t, x.dtype)
        # Σ_t⁻¹ = P + (I − P)/(1 − ᾱ);  ε = √(1−ᾱ) Σ_t⁻¹ x
        return (1 - ab).sqrt() * (x @ self.P + (x - x @ self.P) / (1 - ab))


class CircleEps(torch.nn.Module):
    """Exact ε of the noised empirical distribution of M points on a unit circle in R^3."""

    def __init__(self, points, schedule):
        super().__init__()
        self.points, self.schedule = points, schedule

    def forward(self, x, t, c):
        ab = self.schedule.alpha_bar_at(t, x.dtype)
        mu = ab.sqrt()[:, :, None] * self.points.T[None]  # (B,3,M)
        d2 = ((x[:, :, None] - mu) ** 2).sum(1)  # (B,M)
        w = torch.softmax(-d2 / (2 * (1 - ab)), dim=1)
        mean = (w[:, None, :] * mu).sum(-1)
        return (x - mean) / (1 - ab).sqrt()


@pytest.mark.parametrize("n", [6, 12])
def test_linear_subspaces(n):
    s = Schedule()
    g = torch.Generator().manual_seed(0)
    for d in range(n):
        A = torch.linalg.qr(torch.randn(n, n, generator=g, dtype=torch.float64))[0][:, :d]
        model = SubspaceGaussianEps(A, s)
        x0 = torch.randn(8, d, generator=g, dtype=torch.float64) @ A.T
        out = score_svd(model, s, x0, torch.zeros(8, 15, dtype=torch.float64), t=15, K=50, generator=g)
        assert np.all(out["d_score_svd_dagger"] == d), (n, d, out["d_score_svd_dagger"])
        if d > 0:
            assert np.all(out["d_score_svd"] == d)
        else:  # every direction is normal: plain Score-SVD has no gap to find
            assert np.all(out["d_score_svd"] > 0)
        assert out["singular_values"].shape == (8, n)
        assert np.all(np.diff(out["singular_values"], axis=1) <= 1e-9)


def test_circle_at_small_t():
    s = Schedule()
    g = torch.Generator().manual_seed(1)
    th = torch.linspace(0, 2 * np.pi, 4001, dtype=torch.float64)[:-1]
    pts = torch.stack([torch.cos(th), torch.sin(th), torch.zeros_like(th)], 1)
    model = CircleEps(pts, s)
    x0 = pts[::500]
    for t in (3, 8):
        out = score_svd(model, s, x0, torch.zeros(len(x0), 15, dtype=torch.float64), t=t, K=30, generator=g)
        assert np.all(out["d_score_svd"] == 1) and np.all(out["d_score_svd_dagger"] == 1), t


def test_gap_rule_examples_from_the_paper():
    se3 = [149.7, 138.0, 133.2, 117.6, 105.5, 102.2, 99.3, 89.4, 85.5, 71.8, 59.5, 48.6]
    line = [145.8, 137.1, 128.8, 120.6, 101.2, 93.5, 85.5, 79.8, 10.4, 5.6, 4.0, 3.4]
    assert gap_estimate(np.array([se3]), dagger=False)[0] == 9
    assert gap_estimate(np.array([se3]), dagger=True)[0] == 0
    assert gap_estimate(np.array([line]), dagger=False)[0] == 4
    assert gap_estimate(np.array([line]), dagger=True)[0] == 4


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"t": 0}, "t must be an integer in 1…99"),
        ({"t": 100}, "t must be"),
        ({"t": 2.5}, "t must be"),
        ({"K": 0}, "K must be a positive integer"),
    ],
)
def test_bad_t_and_K(kwargs, match):
    s = Schedule()
    model = SubspaceGaussianEps(torch.eye(3, dtype=torch.float64)[:, :1], s)
    with pytest.raises(ValueError, match=match):
        score_svd(
            model,
            s,
            torch.zeros(1, 3, dtype=torch.float64),
            torch.zeros(1, 15, dtype=torch.float64),
            **({"t": 15, "K": 10} | kwargs),
        )


@pytest.mark.parametrize("n, k", [(7, 4), (6, 2), (6, 6)])
def test_score_anatomy_recovers_known_strengths(n, k):
    """A score matrix built with strength 9 off the torus, 7 along the constraint rows and 2
    along the tangent (bases from independent formulas) is read back exactly."""
    from scipy.linalg import null_space

    from ikgeo.analysis.score_anatomy import score_anatomy

    rng = np.random.default_rng(0)
    B, K = 4, 40
    q = rng.uniform(-np.pi, np.pi, (B, n))
    D = rng.normal(size=(B, k, n))
    std = rng.uniform(0.3, 1.0, 2 * n)
    Z = np.linalg.qr(rng.normal(size=(K, K)))[0].T * np.sqrt(K)  # orthogonal rows, |row|² = K
    S = np.zeros((B, 2 * n, K))
    for b in range(B):
        J = np.zeros((2 * n, n))
        J[np.arange(n), np.arange(n)] = np.cos(q[b]) / std[:n]
        J[n + np.arange(n), np.arange(n)] = -np.sin(q[b]) / std[n:]
        off = np.zeros((2 * n, n))  # per joint, the in-plane direction orthogonal to J's column
        off[np.arange(n), np.arange(n)] = np.sin(q[b]) / std[n:]
        off[n + np.arange(n), np.arange(n)] = np.cos(q[b]) / std[:n]
        off /= np.linalg.norm(off, axis=0)
        rows = np.linalg.qr(J @ np.linalg.solve(J.T @ J, D[b].T))[0]  # span of the row gradients
        blocks = [(9.0, off), (7.0, rows)]
        if k < n:
            blocks.append((2.0, np.linalg.qr(J @ null_space(D[b]))[0]))
        used = 0
        for amp, basis in blocks:
            m = basis.shape[1]
            S[b] += amp * basis @ Z[used : used + m]
            used += m
    a = score_anatomy(S, q, D, std)
    np.testing.assert_allclose(a["off_torus"], 9.0, rtol=1e-9)
    np.testing.assert_allclose(a["constraint_rows"], 7.0, rtol=1e-9)
    if k < n:
        assert a["tangent"].shape == (B, n - k)
        np.testing.assert_allclose(a["tangent"], 2.0, rtol=1e-9)
        np.testing.assert_allclose(a["contrast"], 3.5, rtol=1e-9)
    else:
        assert a["tangent"].shape == (B, 0) and np.all(np.isinf(a["contrast"]))


def test_score_anatomy_refuses_mismatched_shapes():
    from ikgeo.analysis.score_anatomy import score_anatomy

    with pytest.raises(ValueError, match=r"expected S \(B,2n,K\)"):
        score_anatomy(np.zeros((2, 12, 5)), np.zeros((2, 7)), np.zeros((2, 3, 7)), np.ones(14))


@pytest.mark.parametrize("seed", range(4))
def test_local_pca_matches_scikit_dimension(seed):
    """The batched local PCA gives, point by point, the dimensions of scikit-dimension's lPCA(ver="ratio").fit_pw
    (one PCA fit per point) on noisy linear and curved point clouds, at both thresholds the baselines use."""
    import warnings

    import skdim

    from ikgeo.analysis.neighbourhood import local_pca_dimensions, local_pca_spectra

    rng = np.random.default_rng(seed)
    n, d = 7, 1 + seed
    q = rng.normal(size=(150, d)) @ rng.normal(size=(d, n)) + 1e-3 * rng.normal(size=(150, n))
    if seed % 2:
        q = np.sin(q) + np.cos(2 * q)  # curved
    spectra = local_pca_spectra(q, 20)
    assert spectra.shape == (150, n) and np.all(np.diff(spectra, axis=1) <= 0)
    for ratio in (0.90, 0.99):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = skdim.id.lPCA(ver="ratio", alphaRatio=ratio).fit_pw(q, n_neighbors=20).dimension_pw_
        np.testing.assert_array_equal(local_pca_dimensions(spectra, ratio), ref)


def test_local_pca_reads_a_flat_disc_as_two_dimensional():
    """Points on a flat 2-D disc in R^6: every neighbourhood needs exactly two components at 99 %."""
    from ikgeo.analysis.neighbourhood import local_pca_dimensions, local_pca_spectra

    rng = np.random.default_rng(0)
    basis = np.linalg.qr(rng.normal(size=(6, 2)))[0].T  # (2,6) orthonormal rows
    q = rng.uniform(-1, 1, size=(300, 2)) @ basis
    assert np.all(local_pca_dimensions(local_pca_spectra(q, 20), 0.99) == 2)


def test_baselines_read_a_curved_surface_as_two_dimensional_and_need_enough_distinct_points():
    """On 400 points of a curved 2-D surface in R^6 every neighbourhood estimate lies within 0.5 of 2 (local PCA
    exactly 2 at 90 %); below MIN_POINTS distinct points (duplicates merged) every estimate is NaN, and no
    warning is raised on either cloud."""
    import warnings

    from ikgeo.analysis.neighbourhood import MIN_POINTS, baselines

    rng = np.random.default_rng(1)
    u = rng.uniform(-1, 1, size=(400, 2))
    q = np.c_[u, np.sin(u[:, :1]), np.cos(u[:, 1:]), u[:, :1] * u[:, 1:], np.zeros((400, 1))]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        est = baselines(q)
        few = baselines(np.repeat(q[: MIN_POINTS - 1], 3, axis=0))  # 3·(MIN_POINTS−1) rows, MIN_POINTS−1 distinct
    assert set(est) == {"mle_nn2", "mle_nn10", "pca90", "pca99", "twonn"}
    assert all(abs(v - 2) < 0.5 for v in est.values()), est
    assert est["pca90"] == 2
    assert all(np.isnan(v) for v in few.values()), few
    assert not np.isnan(baselines(q[:MIN_POINTS])["mle_nn10"])


def test_valid_samples_wraps_and_keeps_only_samples_near_the_constraint(robot, rng):
    """The baselines' validity rule: a configuration on the manifold (shifted by 2π) passes, wrapped back to
    its in-limit representative; one 0.3 rad off in every joint fails; a family that leaves the orientation free ignores it."""
    import ikgeo
    from ikgeo.analysis.id_study import valid_samples

    q = robot.random_configurations(2, rng)
    p, R = robot.fk(q[0])
    wrapped, ok = valid_samples(robot, ikgeo.Constraint("se3", p, R), np.stack([q[0] + 2 * np.pi, q[0] + 0.3]))
    assert ok.tolist() == [True, False]
    np.testing.assert_allclose(wrapped[0], q[0], atol=1e-9)
    p1, _ = robot.fk(q[1])
    _, ok = valid_samples(robot, ikgeo.Constraint("position", p1, R), q[1:])  # R is not q[1]'s orientation
    assert ok.tolist() == [True]


def test_draw_streams_are_distinct_per_family_draw_and_perturbation_setting():
    """The ID study's random streams: reproducible from their seed, and different for another family, another
    draw, or (for the perturbations only) another t or K."""
    from ikgeo.analysis.id_study import draw_streams

    def first(family, draw, t, K):
        picks, perturbations = draw_streams(0, family, draw, t, K)
        return picks.integers(1 << 30), torch.randint(1 << 30, (1,), generator=perturbations).item()

    base = first("plane", 0, 15, 50)
    assert first("plane", 0, 15, 50) == base
    for other in (first("line", 0, 15, 50), first("plane", 1, 15, 50)):
        assert other[0] != base[0] and other[1] != base[1]
    for other in (first("plane", 0, 25, 50), first("plane", 0, 15, 64)):
        assert other[0] == base[0] and other[1] != base[1]  # the same samples, new perturbations
