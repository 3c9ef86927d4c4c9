"""Figures, one module per book page, in the paper's palette (:mod:`ikgeo.plots._style`).

Every figure function takes the results dict its page's study wrote (``results/<preset>/<robot>/<section>.json``)
and returns a matplotlib Figure; nothing here computes a result.
"""

from ikgeo.plots._style import robot_colour, shades
from ikgeo.plots.dataset import dataset_overview
from ikgeo.plots.diffusion import START_LABELS, learning_curves, sample_starts
from ikgeo.plots.interpolation import id_vs_interp, interp_gap, interp_paths, interp_sweep, se3_branch
from ikgeo.plots.intrinsic_dimension import id_bars, id_seed_spread, id_sweep, score_anatomy, score_spectra
from ikgeo.plots.size_ablation import size_sweep
from ikgeo.plots.summary import overview, paper_ratios
from ikgeo.plots.training_history import training_history, width_probe

__all__ = [
    "START_LABELS",
    "dataset_overview",
    "id_bars",
    "id_seed_spread",
    "id_sweep",
    "id_vs_interp",
    "interp_gap",
    "interp_paths",
    "interp_sweep",
    "learning_curves",
    "overview",
    "paper_ratios",
    "robot_colour",
    "sample_starts",
    "score_anatomy",
    "score_spectra",
    "se3_branch",
    "shades",
    "size_sweep",
    "training_history",
    "width_probe",
]
