"""The data page's figure (``ikgeo.plots.dataset``) draws what the committed ``dataset.json`` holds."""

import matplotlib
import numpy as np

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from ikgeo import plots
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import read_results


def test_dataset_overview_draws_counts_per_target_and_the_flange_histogram():
    result = read_results("cpu", "ur5", "dataset")
    rng = np.random.default_rng(0)
    flange_r, flange_z = rng.uniform(0.2, 0.7, 400), rng.uniform(-0.1, 0.8, 400)
    fig = plots.dataset_overview(result, flange_r, flange_z)
    try:
        assert len(fig.axes) == 2
        counts, flange = fig.axes
        assert counts.get_xlabel() == "configurations per target" and "solutions kept per target" in counts.get_title()
        assert flange.get_xlabel() == "flange radius r [m]" and flange.get_ylabel() == "flange height z [m]"
        assert [t.get_text() for t in counts.get_yticklabels()][0] == "Plane"
        train, held_out = (c.lines[0] for c in counts.containers)
        fams = result["families"]
        assert np.array_equal(train.get_xdata(), [fams[f]["train"]["per_target"]["median"] for f in FAMILY_NAMES])
        assert np.array_equal(held_out.get_xdata(), [fams[f]["eval"]["per_target"]["median"] for f in FAMILY_NAMES])
        assert flange.collections[0].get_array().sum() == len(flange_r)  # every flange position in the histogram
        shell = flange.patches[0]
        w = result["workspace"]
        assert shell.get_xy() == (w["r_min"], w["z_min"]) and shell.get_width() == w["r_max"] - w["r_min"]
    finally:
        plt.close(fig)
