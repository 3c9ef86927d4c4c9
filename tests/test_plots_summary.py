"""The summary page's figures (``ikgeo.plots.summary``) draw what the committed ``cpu`` results files hold."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from ikgeo import plots
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.report import summary as page

ROBOTS = ["ur5", "panda"]


@pytest.fixture(scope="module")
def ids():
    return page.results_of("cpu", ROBOTS, "intrinsic_dim")


@pytest.fixture(scope="module")
def interps():
    return page.results_of("cpu", ROBOTS, "interpolation")


@pytest.fixture(scope="module")
def rows(interps):
    return page.paper_ratio_rows(ROBOTS, page.results_of("cpu", ROBOTS, "samples"), interps)


def test_paper_ratios_draw_every_ratio(rows):
    fig = plots.paper_ratios(rows, 2.0)
    try:
        samples, interp = fig.axes
        assert len(fig.axes) == 2
        assert samples.get_title() == "DDIM samples (vs jointly-trained model)"
        assert interp.get_title() == "linear interpolation paths"
        assert samples.get_xlabel() == "this run ÷ paper (median error)"
        ur5_samples = [r["ratio"] for r in rows if r["robot"] == "ur5" and r["section"] == "samples"]
        assert np.allclose(samples.collections[0].get_offsets()[:, 0], ur5_samples)  # the first robot's markers
        panda_interp = [r["ratio"] for r in rows if r["robot"] == "panda" and r["section"] == "interpolation"]
        assert np.allclose(interp.collections[1].get_offsets()[:, 0], panda_interp)
        assert [ln.get_xdata()[0] for ln in samples.lines] == [1.0, 2.0]  # parity and the 2× line
    finally:
        plt.close(fig)


def test_paper_ratios_draw_nothing_without_rows():
    assert plots.paper_ratios([], 2.0) is None


def test_overview_draws_both_arms_and_the_last_arms_paths(ids, interps):
    fig = plots.overview(ids, interps[-1], family="line")
    try:
        dims, spectra, paths = fig.axes
        assert len(fig.axes) == 3
        assert dims.get_xlabel() == "analytic n − k" and dims.get_ylabel() == "estimated dimension"
        dagger = [ids[0]["families"][f]["score_svd_dagger"] for f in FAMILY_NAMES]
        assert np.allclose(dims.containers[0].lines[0].get_ydata(), dagger)  # UR5's Score-SVD† markers
        spectrum = np.array(ids[1]["families"]["line"]["spectrum_mean"])
        assert np.allclose(spectra.lines[-2].get_ydata(), spectrum / spectrum[0])  # the Franka's line, then its gap
        assert paths.get_title().startswith("(c) Franka, Line: decoded latent lines")
        points = np.array(interps[-1]["families"]["line"]["example"]["ee_positions"])
        assert len(paths.collections) == len(points)  # one scatter per decoded path
    finally:
        plt.close(fig)


def test_overview_draws_nothing_when_a_file_is_missing(ids, interps):
    assert plots.overview([ids[0], None], interps[-1], family="line") is None
    assert plots.overview(ids, None, family="line") is None
    with pytest.raises(ValueError, match="family"):  # the family is still checked first
        plots.overview([None], None, family="cube")
