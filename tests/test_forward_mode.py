"""The interpolation's derivative (:mod:`ikgeo.diffusion.forward_mode`): torch.func.jvp with the network's
weights held constant must give the network's own value bit for bit, the plain jvp's tangent up to rounding,
and the finite-difference derivative; the network it copies must be left as it was."""

import pytest
import torch
import torch.nn.functional as F
from torch import nn
from torch.func import functional_call, jvp

import ikgeo
from ikgeo.diffusion.forward_mode import constant_weight_copy, jvp_in_input


def _inputs(dim: int, rows: int = 300, distinct: int = 10, t: int = 40, dtype=torch.float32):
    g = torch.Generator().manual_seed(1)
    x, v = torch.randn(rows, dim, generator=g, dtype=dtype), torch.randn(rows, dim, generator=g, dtype=dtype)
    c = torch.randn(distinct, 15, generator=g, dtype=dtype)[torch.randint(0, distinct, (rows,), generator=g)]
    return x, v, torch.full((rows,), t, dtype=torch.long), c


@pytest.fixture(scope="module")
def panda_net():
    return ikgeo.load_model("panda", "cpu").denoiser


def test_value_is_the_networks_and_tangent_the_plain_jvps(panda_net):
    x, v, t, c = _inputs(panda_net.dim)
    net = constant_weight_copy(panda_net)
    value, tangent = jvp_in_input(lambda z: net(z, t, c), x, v)
    with torch.no_grad():
        assert torch.equal(value, panda_net(x, t, c))
    # the linear rule is exact: the same tangent as torch.func.jvp of the original under no_grad …
    assert torch.equal(tangent, jvp_in_input(lambda z: panda_net(z, t, c), x, v)[1])
    # … and grad mode changes only Mish's rule, by rounding
    plain = jvp(lambda z: panda_net(z, t, c), (x,), (v,))[1]
    assert (tangent - plain).norm(dim=1).max() <= 1e-5 * plain.norm(dim=1).min()
    assert not torch.equal(tangent, plain)  # (if it were equal, the grad-mode remark above would be stale)


def test_tangent_matches_finite_differences(panda_net):
    net = constant_weight_copy(panda_net).double()
    x, v, t, c = _inputs(panda_net.dim, rows=40, dtype=torch.float64)
    _, tangent = jvp_in_input(lambda z: net(z, t, c), x, v)
    h = 1e-6
    with torch.no_grad():
        fd = (net(x + h * v, t, c) - net(x - h * v, t, c)) / (2 * h)
    torch.testing.assert_close(tangent, fd, rtol=1e-6, atol=1e-8)


def test_the_copy_shares_parameters_and_leaves_the_original_alone():
    net = ikgeo.build_denoiser("ur5", "smoke").eval()
    copy = constant_weight_copy(net)
    assert {id(p) for p in copy.parameters()} == {id(p) for p in net.parameters()}
    assert all(type(m) is nn.Linear for m in net.modules() if "Linear" in type(m).__name__)
    assert not any(type(m) is nn.Linear for m in copy.modules())


def test_weight_tangents_are_refused():
    lin = constant_weight_copy(nn.Sequential(nn.Linear(3, 2)))
    params = dict(lin.named_parameters())
    x = torch.randn(4, 3)
    with pytest.raises(ValueError, match="differentiate in the input only"):
        jvp(lambda p: functional_call(lin, p, (x,)), (params,), ({k: torch.ones_like(p) for k, p in params.items()},))
    # in the input it is the linear map itself
    v = torch.randn(4, 3)
    _, tangent = jvp(lin, (x,), (v,))
    assert torch.equal(tangent, F.linear(v, lin[0].weight))
