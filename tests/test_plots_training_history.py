"""The training-history page's figures (ikgeo.plots.training_history) on the committed cpu results files."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from ikgeo import plots  # noqa: E402
from ikgeo.constraints import FAMILIES, FAMILY_NAMES  # noqa: E402
from ikgeo.paths import read_results  # noqa: E402


def _data_line(ax, label):
    return next(line for line in ax.lines if line.get_label() == label)


def _label(fam):
    return f"{FAMILIES[fam].label} (k={FAMILIES[fam].k})"


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_training_history_draws_ratios_and_exact_shares_per_checkpoint(robot):
    result = read_results("cpu", robot, "training_history")
    fig = plots.training_history(result, factor=2.0)
    try:
        assert len(fig.axes) == 3
        samples, interp, ids = fig.axes
        assert samples.get_title() == "DDIM samples" and interp.get_title() == "linear interpolation"
        assert ids.get_title() == f"intrinsic dimension (t = {result['params']['t']})"
        assert samples.get_ylabel() == "this run ÷ paper (median error)"
        steps = np.array(result["params"]["steps"]) / 1e3
        first = next(r for r in result["ratios"] if r["section"] == "samples")
        line = samples.lines[1]  # lines[0]: the dashed edge of the ≤ 2× band
        assert line.get_label() == _label(first["family"])
        np.testing.assert_allclose(line.get_xdata(), steps)
        np.testing.assert_allclose(line.get_ydata(), [np.nan if x is None else x for x in first["ratio"]])
        for fam in FAMILY_NAMES:
            e = result["intrinsic_dim"][fam]
            np.testing.assert_allclose(
                _data_line(ids, _label(fam)).get_ydata(), np.array(e["exact_targets"]) / e["targets"]
            )
        # one line per error the paper reports, the band edge, and one fitted line per error extrapolated to 2×
        fits = sum(1 for r in result["extrapolation"] if r["section"] == "interpolation" and r["steps_to_goal"])
        assert len(interp.lines) == 1 + sum(r["section"] == "interpolation" for r in result["ratios"]) + fits
    finally:
        plt.close(fig)


def test_width_probe_draws_nothing_without_a_probe():
    import matplotlib.pyplot as plt

    assert plots.width_probe(None) is None
    assert not plt.get_fignums()


def test_width_probe_draws_both_networks_against_training_work():
    probe = read_results("cpu", "panda", "width_probe")
    fig = plots.width_probe(probe, factor=2.0)
    try:
        assert len(fig.axes) == 3
        samples, interp, ids = fig.axes
        assert samples.get_xlabel() == "parameters × training steps [×10⁹]"
        assert ids.get_title() == "intrinsic dimension"
        assert (
            "the 256-wide run's checkpoints (lines) and the 384-wide network at steps 60,000"
            in fig._suptitle.get_text()
        )
        first = next(r for r in probe["ratios"] if r["section"] == "samples")
        base, wide = samples.lines[1], samples.lines[2]  # lines[0]: the dashed edge of the ≤ 2× band
        np.testing.assert_allclose(base.get_xdata(), np.array(probe["params"]["base_compute"]) / 1e9)
        np.testing.assert_allclose(base.get_ydata(), first["base"])
        np.testing.assert_allclose(wide.get_xdata(), np.array(probe["params"]["probe_compute"]) / 1e9)
        np.testing.assert_allclose(wide.get_ydata(), first["probe"])
        e = probe["intrinsic_dim"]["se3"]
        np.testing.assert_allclose(
            _data_line(ids, _label("se3")).get_ydata(), np.array(e["exact_targets"]["base"]) / e["targets"]
        )
    finally:
        plt.close(fig)
