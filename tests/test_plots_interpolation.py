"""Smoke tests of the interpolation page's figures (ikgeo.plots.interpolation) on the committed cpu results files:
panels, labels, and one drawn series against the file."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

import ikgeo
from ikgeo import plots
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.paths import read_results


@pytest.fixture(scope="module", params=["ur5", "panda"])
def result(request):
    return read_results("cpu", request.param, "interpolation")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_interp_sweep_draws_one_curve_per_percentile(result):
    fig = plots.interp_sweep(result)
    axes = fig.axes
    assert len(axes) == len(FAMILY_NAMES) and axes[0].get_xlabel() == "t̄" and axes[0].get_yscale() == "log"
    assert [ax.get_title() for ax in axes] == [FAMILIES[f].label for f in FAMILY_NAMES]
    sweep = result["families"]["plane"]["sweep"]
    percentiles = result["params"]["percentiles"]
    assert len(axes[0].lines) == len(percentiles) + 1  # and the chosen t̄
    assert list(axes[0].lines[0].get_xdata()) == sweep["t_bar"]
    assert axes[0].lines[-2].get_ydata() == pytest.approx(np.array(sweep["median"])[:, -1])
    assert axes[0].lines[-1].get_xdata()[0] == result["families"]["plane"]["t_bar"]


def test_interp_gap_draws_lin_and_slerp(result):
    fig = plots.interp_gap(result)
    axes = fig.axes
    assert len(axes) == len(FAMILY_NAMES) and axes[0].get_xlabel() == "separation pct"
    e = result["families"]["orientation"]
    ax = axes[FAMILY_NAMES.index("orientation")]
    assert [line.get_label() for line in ax.lines] == ["lin", "sph"]
    assert list(ax.lines[0].get_xdata()) == result["params"]["percentiles"]
    assert ax.lines[1].get_ydata() == pytest.approx(e["by_percentile"]["sph"]["orn_deg"])  # no position: degrees


def test_interp_paths_draws_each_example_path(result):
    fig = plots.interp_paths(result)
    axes = fig.axes
    assert len(axes) == len(FAMILY_NAMES) and all(ax.name == "3d" for ax in axes)
    assert "end-effector positions along decoded paths" in fig._suptitle.get_text()
    paths = np.array(result["families"]["line"]["example"]["ee_positions"])  # (pairs, A, 3)
    ax = axes[FAMILY_NAMES.index("line")]
    assert ax.get_title() == "Line" and len(ax.collections) == len(paths)
    x, y, z = ax.collections[-1]._offsets3d
    np.testing.assert_allclose(np.c_[np.asarray(x), np.asarray(y), np.asarray(z)], paths[-1])


def test_se3_branch_draws_rho_and_the_widest_pairs(result):
    robot = ikgeo.load_robot(result["params"]["robot"])
    fig = plots.se3_branch(result, robot)
    e = result["families"]["se3"]
    widest = e.get("widest_paths", [])[:4]
    assert len(fig.axes) == 1 + len(widest)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "ρ(α) [rad / latent unit]" and ax.get_xlabel() == "α"
    assert ax.lines[0].get_ydata() == pytest.approx(e["rho_alpha"]["median"])
    assert [a.get_title() for a in fig.axes[1:]] == [f"widest pair {j + 1}" for j in range(len(widest))]


def test_id_vs_interp_draws_the_id_sweep_over_the_error_floor(result):
    robot = result["params"]["robot"]
    id_result = read_results("cpu", robot, "intrinsic_dim")
    fig = plots.id_vs_interp(id_result, result)
    families = ("plane", "position", "line+orientation", "se3")
    axes = np.array(fig.axes).reshape(2, len(families))
    assert [ax.get_title() for ax in axes[0]] == [FAMILIES[f].label for f in families]
    assert axes[0, 0].get_ylabel() == "d̂" and axes[1, 0].get_ylabel() == "median path error"
    sweep = id_result["t_sweep"]
    dagger = [r["median"] for r in sweep["families"]["plane"]["score_svd_dagger"]]
    top = axes[0, 0].lines
    assert top[2].get_ydata() == pytest.approx(dagger)
    analytic = id_result["families"]["plane"]["analytic_id"]
    departs = [t for t, d in zip(sweep["values"], dagger) if t >= id_result["params"]["t"] and abs(d - analytic) >= 0.5]
    assert top[3].get_xdata()[0] == departs[0]  # the dotted line: where Score-SVD† first leaves n − k
    median = np.array(result["families"]["plane"]["sweep"]["median"])
    assert axes[1, 0].lines[0].get_ydata() == pytest.approx(median[:, 0])


def test_id_vs_interp_draws_nothing_without_id_results(result):
    assert plots.id_vs_interp(None, result) is None
    assert not plt.get_fignums()
