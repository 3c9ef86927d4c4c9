"""Sharing the FiLM input between rows of the same (t, c) (:func:`ikgeo.diffusion.model.shared_rows`) must be
bit-identical to computing it row by row: the committed results and the kept training history were measured
without it."""

import pytest
import torch
from torch.func import jvp

import ikgeo
from ikgeo.diffusion.model import MIN_SHARED_ROWS, shared_rows


def _inputs(dim: int, rows: int, distinct: int, t: int, seed: int = 0):
    """x (rows,dim), v (rows,dim), steps t (rows,) all equal, conditions c (rows,15) with ``distinct`` values."""
    g = torch.Generator().manual_seed(seed)
    x, v = torch.randn(rows, dim, generator=g), torch.randn(rows, dim, generator=g)
    c = torch.randn(distinct, 15, generator=g)[torch.randint(0, distinct, (rows,), generator=g)]
    return x, v, torch.full((rows,), t, dtype=torch.long), c


@pytest.fixture(scope="module", params=["ur5", "panda"])
def cpu_denoiser(request):
    """The committed cpu checkpoint's network (the one whose numbers the book shows)."""
    return ikgeo.load_model(request.param, "cpu").denoiser


def test_shared_rows_rebuild_every_row():
    _, _, t, c = _inputs(4, 300, 7, 12)
    t_u, c_u, index = shared_rows(t, c)
    assert len(t_u) == len(c_u) == MIN_SHARED_ROWS  # 7 distinct rows, padded
    assert torch.equal(t_u[index], t) and torch.equal(c_u[index], c)
    assert shared_rows(torch.arange(300) % 100, torch.randn(300, 15)) is None  # mostly distinct: nothing to share


@pytest.mark.parametrize("distinct", [1, 5, 15, 40])
@pytest.mark.parametrize("step", [0, 57, 99])
def test_sharing_the_film_input_is_bit_identical(cpu_denoiser, distinct, step):
    x, _, t, c = _inputs(cpu_denoiser.dim, 600, distinct, step, seed=distinct + step)
    with torch.no_grad():
        assert torch.equal(cpu_denoiser(x, t, c), cpu_denoiser.trunk(x, cpu_denoiser.embed(t, c)))


def test_sharing_keeps_forward_mode_derivatives(cpu_denoiser):
    """The interpolation's torch.func.jvp goes through the shared rows: the same value and tangent."""
    x, v, t, c = _inputs(cpu_denoiser.dim, 400, 10, 40)
    shared = jvp(lambda z: cpu_denoiser(z, t, c), (x,), (v,))
    row_by_row = jvp(lambda z: cpu_denoiser.trunk(z, cpu_denoiser.embed(t, c)), (x,), (v,))
    assert torch.equal(shared[0], row_by_row[0]) and torch.equal(shared[1], row_by_row[1])


def test_training_mode_computes_row_by_row(monkeypatch):
    net = ikgeo.build_denoiser("ur5", "smoke")
    x, _, t, c = _inputs(net.dim, 64, 2, 5)
    monkeypatch.setattr("ikgeo.diffusion.model.shared_rows", lambda *a: pytest.fail("shared rows in training"))
    net.train()(x, t, c)
