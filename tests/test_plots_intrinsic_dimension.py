"""Smoke tests of the intrinsic-dimension page's figures (ikgeo.plots.intrinsic_dimension) on the committed cpu
results files: panels, labels, and one drawn series against the file."""

import copy

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.container import BarContainer

from ikgeo import plots
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.paths import read_results


@pytest.fixture(scope="module", params=["ur5", "panda"])
def result(request):
    return read_results("cpu", request.param, "intrinsic_dim")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_id_bars_draws_the_analytic_id_and_each_estimator(result):
    fig = plots.id_bars(result)
    (ax,) = fig.axes
    assert ax.get_ylabel() == "intrinsic dimension"
    assert [t.get_text() for t in ax.get_xticklabels()] == [FAMILIES[f].label for f in FAMILY_NAMES]
    bars = [c for c in ax.containers if isinstance(c, BarContainer)]
    assert len(bars) == 1 + 4  # analytic n − k and the four default estimators
    assert [b.get_height() for b in bars[0]] == [result["families"][f]["analytic_id"] for f in FAMILY_NAMES]
    assert [b.get_height() for b in bars[1]] == pytest.approx(
        [result["families"][f]["score_svd_dagger"] for f in FAMILY_NAMES]
    )


def test_id_seed_spread_draws_the_redraws(result):
    fig = plots.id_seed_spread(result)
    (ax,) = fig.axes
    assert ax.get_ylabel() == "Score-SVD† (median over targets)"
    assert f"over {result['params']['spread_draws']} redraws" in ax.get_title()
    assert len(ax.lines) == len(FAMILY_NAMES)  # the grey n − k bars
    assert list(ax.lines[0].get_ydata()) == [result["families"]["plane"]["analytic_id"]] * 2
    values = np.unique(result["families"]["plane"]["seed_spread"]["score_svd_dagger"])
    assert ax.collections[0].get_offsets()[:, 1] == pytest.approx(values)  # one disc per value the redraws took


def test_id_seed_spread_draws_nothing_without_redraws(result):
    edited = copy.deepcopy(result)
    edited["params"]["spread_draws"] = 0
    assert plots.id_seed_spread(edited) is None
    assert not plt.get_fignums()


def test_score_spectra_draws_the_mean_spectrum_per_family(result):
    fig = plots.score_spectra(result)
    axes = fig.axes
    assert len(axes) == len(FAMILY_NAMES)
    assert [ax.get_title() for ax in axes] == [FAMILIES[f].label for f in FAMILY_NAMES]
    assert axes[0].get_ylabel() == "σ_i"
    assert axes[-1].lines[0].get_ydata() == pytest.approx(result["families"]["se3"]["spectrum_mean"])


def test_score_anatomy_draws_every_direction(result):
    fig = plots.score_anatomy(result)
    (ax,) = fig.axes
    assert ax.get_ylabel() == "RMS of uᵀs over K"
    # per kind (off-torus, constraint rows, tangent): one empty legend entry, then one line per family
    assert len(ax.lines) == 3 * (1 + len(FAMILY_NAMES)) + 1
    anatomy = result["families"]["plane"]["score_anatomy"]
    assert ax.lines[1].get_ydata() == pytest.approx(anatomy["off_torus"])
    assert ax.lines[1 + len(FAMILY_NAMES) + 1].get_ydata() == pytest.approx(anatomy["constraint_rows"])
    assert ax.lines[-1].get_ydata()[0] == pytest.approx(anatomy["ideal_normal"])


@pytest.mark.parametrize("which", ["t", "K"])
def test_id_sweep_draws_both_estimates_against_the_swept_value(result, which):
    fig = plots.id_sweep(result, which)
    axes = fig.axes
    assert len(axes) == len(FAMILY_NAMES) and axes[0].get_xlabel() == which
    assert axes[0].get_xscale() == ("log" if which == "K" else "linear")
    sweep = result[f"{which}_sweep"]
    assert list(axes[0].lines[0].get_xdata()) == sweep["values"]
    line = sweep["families"]["plane"]
    assert axes[0].lines[0].get_ydata() == pytest.approx([r["median"] for r in line["score_svd"]])
    assert axes[0].lines[1].get_ydata() == pytest.approx([r["median"] for r in line["score_svd_dagger"]])
