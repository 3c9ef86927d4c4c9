"""The trained-model page's figures (``ikgeo.plots.diffusion``) draw what the committed ``diffusion.json`` holds."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from ikgeo import plots
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.report.diffusion import paper_errors


@pytest.fixture(scope="module")
def result():
    return read_results("cpu", "ur5", "diffusion")


def test_learning_curves_draw_the_logged_errors(result):
    fig = plots.learning_curves(result, paper_errors("ur5"))
    try:
        pos, orn = fig.axes[:2]
        assert len(fig.axes) == 2
        assert pos.get_xlabel() == "training step [×1000]" and "held-out error while training" in pos.get_title()
        curve = result["learning_curve"]
        assert np.array_equal(pos.lines[0].get_xdata(), np.array(curve["steps"]) / 1e3)
        assert np.array_equal(pos.lines[0].get_ydata(), curve["families"]["plane"]["pos_mm"])  # the first family
        assert pos.lines[1].get_ydata()[0] == 4.7  # the paper's plane value, an open marker at the right edge
        restarts = [ln for ln in orn.lines if ln.get_linestyle() == ":"]
        assert [ln.get_xdata()[0] for ln in restarts] == [s / 1e3 for s, _ in result["cycles"][1:]]
    finally:
        plt.close(fig)


def test_sample_starts_draw_the_medians_per_start(result):
    fig = plots.sample_starts(result, paper_errors("ur5"))
    try:
        pos, orn = fig.axes[:2]
        assert len(fig.axes) == 2
        assert "median sample error" in pos.get_title() and "[mm]" in pos.get_xlabel()
        fams = [f for f in FAMILY_NAMES if result["families"][f]["heldout"]["pos_mm"] is not None]
        assert [t.get_text() for t in pos.get_yticklabels()] == [
            "Plane",
            "Line",
            "Position",
            "Plane + Orientation",
            "Line + Orientation",
            "SE(3)",
        ]
        assert len(pos.containers) == 4  # held-out, training, exact and renoised starts
        held, exact = pos.containers[0].lines[0], pos.containers[2].lines[0]
        assert np.array_equal(held.get_xdata(), [result["families"][f]["heldout"]["pos_mm"]["median"] for f in fams])
        assert np.array_equal(
            exact.get_xdata(), [result["families"][f]["exact_start"]["pos_mm"]["median"] for f in fams]
        )
        assert len(orn.get_yticklabels()) == 4  # the four families that constrain the orientation
    finally:
        plt.close(fig)
