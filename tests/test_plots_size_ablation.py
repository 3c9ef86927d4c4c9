"""The training-set-size page's figure (``ikgeo.plots.size_ablation``) draws what the committed
``size_ablation.json`` holds."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from ikgeo import plots
from ikgeo.paths import read_results


@pytest.fixture(scope="module", params=["ur5", "panda"])
def result(request):
    return read_results("cpu", request.param, "size_ablation")


def test_size_sweep_draws_each_familys_errors_against_n(result):
    fig = plots.size_sweep(result)
    try:
        pos, orn = fig.axes
        assert len(fig.axes) == 2
        assert pos.get_xlabel() == "training configurations N" and pos.get_ylabel() == "position error [mm]"
        assert orn.get_ylabel() == "orientation error [°]"
        assert pos.get_title().endswith(": per-family models")
        fams = result["families"]
        assert np.array_equal(pos.lines[0].get_xdata(), fams["plane"]["sizes"])
        assert np.allclose(pos.lines[0].get_ydata(), fams["plane"]["pos_mm"])  # the first family
        with_orn = [f for f, e in fams.items() if e["orn_deg"][0] is not None]
        assert len(orn.lines) == len(with_orn)  # a family that fixes no orientation is left out
        assert np.allclose(orn.lines[-1].get_ydata(), fams["se3"]["orn_deg"])
        assert orn.lines[-1].get_linestyle() == "--"  # SE(3) dashed
    finally:
        plt.close(fig)
