"""Smoke tests of the interpolation page's figures (ikgeo.plots.interpolation) on the cpu results files: panels,
labels, one drawn series and the vertical lines against the file.

A file without the lowest-error comparison gets the keys the figures read built onto a copy (the table's t̄ read
off the committed ID study by the paper's rule, the file's own lowest-error level as ``lowest_error``)."""

import copy

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

import ikgeo
from ikgeo import plots
from ikgeo.analysis.t_bar_rule import divergence_levels, table_levels
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.presets import get_preset


def _in_study_schema(r: dict, robot: str) -> dict:
    """``r`` itself when it has the lowest-error comparison; else a copy with the keys the figures read."""
    if "lowest_error" in r["params"]:
        return r
    r, id_res = copy.deepcopy(r), read_results("cpu", robot, "intrinsic_dim")
    levels, table = divergence_levels(id_res), table_levels(id_res, get_preset("cpu").diffusion.T)
    r["params"].update(t_bar="divergence", lowest_error=True, t_bar_levels=levels)
    for f, e in r["families"].items():
        e["lowest_error"] = {"t_bar": e["t_bar"]}
        e.update(t_bar=table[f], divergence=levels[f])
    return r


@pytest.fixture(scope="module", params=["ur5", "panda"])
def result(request):
    return _in_study_schema(read_results("cpu", request.param, "interpolation"), request.param)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_interp_sweep_draws_one_curve_per_percentile_and_both_levels(result):
    fig = plots.interp_sweep(result)
    axes = fig.axes
    assert len(axes) == len(FAMILY_NAMES) and axes[0].get_xlabel() == "t̄" and axes[0].get_yscale() == "log"
    assert axes[0].get_ylabel() == "median error"
    assert [ax.get_title() for ax in axes] == [FAMILIES[f].label for f in FAMILY_NAMES]
    percentiles = result["params"]["percentiles"]
    for ax, f in zip(axes, FAMILY_NAMES):
        e, lines = result["families"][f], ax.lines
        assert len(lines) == len(percentiles) + 2  # and the table's and the lowest-error t̄
        assert list(lines[0].get_xdata()) == e["sweep"]["t_bar"]
        assert lines[-3].get_ydata() == pytest.approx(np.array(e["sweep"]["median"])[:, -1])
        table, lowest = lines[-2], lines[-1]
        assert (table.get_label(), table.get_linestyle(), table.get_xdata()[0]) == ("t̄ of the table", ":", e["t_bar"])
        assert (lowest.get_label(), lowest.get_linestyle()) == ("lowest-error t̄", "-.")
        assert lowest.get_xdata()[0] == e["lowest_error"]["t_bar"]
        assert lowest.get_color() != table.get_color()


def test_interp_sweep_marks_a_table_level_off_the_grid(result):
    edited = copy.deepcopy(result)
    plane = edited["families"]["plane"]
    plane["t_bar"] = 60  # between the grid's 50 and 70
    ax = plots.interp_sweep(edited).axes[0]
    assert 60 not in plane["sweep"]["t_bar"] and ax.lines[-2].get_xdata()[0] == 60
    low, high = ax.get_xlim()
    assert low < 60 < high


def test_interp_sweep_without_lowest_error(result):
    edited = copy.deepcopy(result)
    for e in edited["families"].values():
        e.pop("lowest_error", None)
    ax = plots.interp_sweep(edited).axes[0]
    assert len(ax.lines) == len(result["params"]["percentiles"]) + 1
    assert ax.lines[-1].get_label() == "t̄ of the table"
    labels = [t.get_text() for t in plots.interp_sweep(edited).axes[-1].get_legend().get_texts()]
    assert "lowest-error t̄" not in labels and "t̄ of the table" in labels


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
    assert list(ax.lines[1].get_xdata()) == [0.5, 0.5] and ax.lines[1].get_linestyle() == ":"  # the path midpoint
    assert [a.get_title() for a in fig.axes[1:]] == [f"widest pair {j + 1}" for j in range(len(widest))]


def test_id_vs_interp_draws_the_id_sweep_over_the_error_floor(result):
    robot = result["params"]["robot"]
    id_result = read_results("cpu", robot, "intrinsic_dim")
    fig = plots.id_vs_interp(id_result, result)
    families = ("plane", "position", "line+orientation", "se3")
    axes = np.array(fig.axes).reshape(2, len(families))
    assert [ax.get_title() for ax in axes[0]] == [FAMILIES[f].label for f in families]
    assert axes[0, 0].get_ylabel() == "d̂" and axes[1, 0].get_ylabel() == "median path error"
    assert axes[1, 0].get_xlabel() == "t / t̄"
    sweep = id_result["t_sweep"]
    dagger = [r["median"] for r in sweep["families"]["plane"]["score_svd_dagger"]]
    top = axes[0, 0].lines
    assert top[2].get_ydata() == pytest.approx(dagger)
    analytic = id_result["families"]["plane"]["analytic_id"]
    departs = [t for t, d in zip(sweep["values"], dagger) if t >= id_result["params"]["t"] and abs(d - analytic) >= 0.5]
    assert top[3].get_xdata()[0] == departs[0]  # the dotted line: where Score-SVD† first leaves n − k
    median = np.array(result["families"]["plane"]["sweep"]["median"])
    assert axes[1, 0].lines[0].get_ydata() == pytest.approx(median[:, 0])
    n_pct = len(result["params"]["percentiles"])
    for j, f in enumerate(families):  # the dotted line is the t̄ of the interpolation table, in both rows
        e = result["families"][f]
        if e["divergence"] is None:  # never departs: no line, the table uses T − 1
            assert len(axes[0, j].lines) == 3 and len(axes[1, j].lines) == n_pct
        else:
            assert axes[0, j].lines[3].get_xdata()[0] == e["t_bar"] == e["divergence"]
            assert axes[1, j].lines[n_pct].get_xdata()[0] == e["t_bar"]
            assert axes[0, j].lines[3].get_linestyle() == ":"


def test_id_vs_interp_draws_nothing_without_id_results(result):
    assert plots.id_vs_interp(None, result) is None
    assert plots.id_vs_interp([], []) is None  # no arm with both results files
    assert not plt.get_fignums()
