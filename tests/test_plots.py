"""Figure helpers: arguments checked before drawing, 3-D panels at one scale."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from ikgeo import plots
from ikgeo.plots._style import _equal_scale


def test_overview_names_a_bad_family():
    with pytest.raises(ValueError, match="family must be one of"):
        plots.overview([], {}, family="cube")
    with pytest.raises(ValueError, match="family must constrain the position"):
        plots.overview([], {}, family="orientation")


def test_3d_panels_share_one_scale_of_at_least_30_cm():
    import matplotlib.pyplot as plt

    ax = plt.figure().add_subplot(projection="3d")
    line = np.c_[np.linspace(-0.5, 0.7, 21), np.full(21, 0.2), np.full(21, 0.4)]  # along x, 1.2 m long
    _equal_scale(ax, line)
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    assert spans == pytest.approx([1.2, 1.2, 1.2])
    assert np.mean(ax.get_ylim()) == pytest.approx(0.2) and np.mean(ax.get_zlim()) == pytest.approx(0.4)
    _equal_scale(ax, np.full((5, 3), 0.3) + 1e-4 * np.arange(5)[:, None])  # a point: 30 cm across
    assert [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())] == pytest.approx([0.3] * 3)
    plt.close("all")
