"""The trained-model page's tables and sentences (``ikgeo.report.diffusion``), on the committed results files and on
edited copies of them that take each other branch."""

import copy
from types import SimpleNamespace

import pytest

from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.report import diffusion as page


def _with_statistics(result, samples):
    """``result`` (diffusion.json) with the mean and p90 of ``samples.json``'s ``statistics`` in each held-out
    entry that lacks them: the same seed and samples, so the same errors."""
    for f, e in result["families"].items():
        for metric in ("pos_mm", "orn_deg"):
            if e["heldout"][metric] is not None:
                e["heldout"][metric] = {**samples["families"][f]["statistics"][metric], **e["heldout"][metric]}
    return result


@pytest.fixture(scope="module")
def committed():
    return {
        robot: _with_statistics(read_results("cpu", robot, "diffusion"), read_results("cpu", robot, "samples"))
        for robot in ("ur5", "panda")
    }


@pytest.fixture
def ur5(committed):
    return copy.deepcopy(committed["ur5"])


@pytest.fixture
def paper():
    return copy.deepcopy(page.paper_errors("ur5"))  # its values are the reference's own: edit a copy


def _model(width=256, parameters=1_850_000, step=300_000):
    """A stand-in for a TrainedModel: its denoiser's configuration, one parameter tensor of that size, its step."""
    config = SimpleNamespace(width=width, depth=4, expansion=2, emb=width)
    tensor = SimpleNamespace(numel=lambda: parameters)
    return SimpleNamespace(denoiser=SimpleNamespace(config=config, parameters=lambda: [tensor]), step=step)


def test_paper_errors_are_the_jointly_trained_column(paper):
    assert set(paper) == set(FAMILY_NAMES)
    assert paper["plane"]["pos_mm"] == 4.7 and paper["plane"]["orn_deg"] is None


def test_run_meta_reads_the_run_folder_or_is_empty(tmp_path, monkeypatch):
    assert page.run_meta("ur5", "cpu")["steps"] == 300_000
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path))
    assert page.run_meta("ur5", "cpu") == {}


def test_setup_paragraph_names_network_schedule_and_wall_time(ur5):
    meta = {"wall_seconds": 7200.0, "machine": "a test machine"}
    text = page.setup_paragraph(ur5, _model(), meta)
    assert text.startswith(
        "Denoiser: width 256, 4 residual blocks, 2× inner width, embeddings 256 wide (1.85M "
        "parameters; the paper's has 25.6M). Trained for 300,000 steps at batch 512 with 7 cosine "
        "cycles starting at steps 0 (lr 0.001), 60,000 (lr 0.0003)"
    )
    assert "from step 280,000 on, each sample's noise level was drawn from U{0…29} with probability 0.5" in text
    assert text.endswith(" Training took 2.0 h on a test machine. The schedule ends at ᾱ_(T−1) = 0.363.")
    assert "Training took" not in page.setup_paragraph(ur5, _model(), {})
    ur5["cycles"] = ur5["cycles"][:1]
    assert "with 1 cosine cycle starting at steps 0 (lr 0.001);" in page.setup_paragraph(ur5, _model(), meta)
    ur5["cycles"], ur5["params"]["preset"] = [], "smoke"  # a constant rate, no low-noise emphasis
    text = page.setup_paragraph(ur5, _model(), meta)
    assert "with a constant lr of 0.001. Training took" in text and "noise level" not in text


def test_learning_curve_paragraph_follows_the_worst_orientation_family(committed, ur5, paper):
    (text,) = page.learning_curve_paragraphs(ur5, paper)
    assert text == (
        "The orientation families learn last. The one furthest from the paper at the end, SE(3), stood at "
        "5.7° → 2.9° → 2.1° → 1.8° → 1.7° → 1.7° → 1.6° at the end of each cycle (steps 60,000, 100,000, "
        "160,000, 200,000, 240,000, 280,000, 300,000). At 6 of 6 warm restarts the first evaluation after "
        "it was worse than the one at the restart, and each cycle ended below the previous one."
    )
    (panda,) = page.learning_curve_paragraphs(committed["panda"], page.paper_errors("panda"))
    assert "SE(3), stood at 6.7° → 4.2°" in panda
    no_paper = {f: {**v, "orn_deg": None} for f, v in paper.items()}
    assert "The one with the largest orientation error at the end" in page.learning_curve_paragraphs(ur5, no_paper)[0]


def test_learning_curve_paragraph_counts_cycles_that_ended_lower(ur5, paper):
    curve = ur5["learning_curve"]
    steps, orn = curve["steps"], curve["families"]["se3"]["orn_deg"]
    ends = [steps.index(s) for s, _ in ur5["cycles"][1:]] + [len(steps) - 1]
    for i, value in zip(ends, (20.0, 12.0, 8.0, 6.0, 5.0, 4.5, 4.25)):  # drops 8, 4, 2, 1, 0.5, 0.25: shrinking
        orn[i] = value
    assert page.learning_curve_paragraphs(ur5, paper)[0].endswith(
        "each cycle ended below the previous one, by less each time."
    )
    orn[ends[3]] = 9.0  # the fourth cycle ends above the third
    assert page.learning_curve_paragraphs(ur5, paper)[0].endswith("5 of 6 cycles ended below the previous one.")
    for i in ends[:-1]:  # no restart makes the next evaluation worse
        orn[i + 1] = orn[i] - 0.01
    assert "At 0 of 6 warm restarts" in page.learning_curve_paragraphs(ur5, paper)[0]


def test_learning_curve_paragraphs_without_restarts_or_evaluations(ur5, paper):
    ur5["cycles"] = ur5["cycles"][:1]
    assert page.learning_curve_paragraphs(ur5, paper) == []
    ur5["learning_curve"]["steps"] = []
    assert page.learning_curve_paragraphs(ur5, paper) == ["No held-out evaluations were logged for this checkpoint."]


def test_the_committed_statistics_are_those_of_the_held_out_samples(committed):
    for robot in ("ur5", "panda"):
        for e in committed[robot]["families"].values():
            for d in (e["heldout"]["pos_mm"], e["heldout"]["orn_deg"]):
                assert d is None or d["median"] < d["mean"]  # errors with a long tail: the mean is not the median


def test_paper_placement_names_the_enclosing_and_the_nearest_statistic():
    run = {"median": 1.0, "mean": 4.0, "p90": 2.0}  # a mean above the 90th percentile: ordered by value
    assert page.paper_placement(run, 8.0) == ("above all three", "mean")
    assert page.paper_placement(run, 0.5) == ("below all three", "median")
    assert page.paper_placement(run, 1.2) == ("between the median and the 90th percentile", "median")
    assert page.paper_placement(run, 1.9) == ("between the median and the 90th percentile", "90th percentile")
    assert page.paper_placement(run, 2.7) == ("between the 90th percentile and the mean", "90th percentile")
    assert page.paper_placement(run, 2.9) == ("between the 90th percentile and the mean", "mean")  # √8 ≈ 2.83 splits
    assert page.paper_placement(run, 2.0) == ("between the 90th percentile and the mean", "90th percentile")
    assert page.paper_placement(run, 4.0) == ("between the 90th percentile and the mean", "mean")
    assert page.paper_placement(run, 1.0) == ("between the median and the 90th percentile", "median")
    ordered = {"median": 1.0, "mean": 2.0, "p90": 4.0}
    assert page.paper_placement(ordered, 1.5) == ("between the median and the mean", "mean")  # √2 splits 1 and 2
    assert page.paper_placement(ordered, 1.4) == ("between the median and the mean", "median")


def test_sample_error_table_has_one_row_per_constrained_error(ur5, paper):
    lines = page.sample_error_table(ur5, paper).splitlines()
    assert lines[0] == (
        "| constraint | ID | error | paper | median [95 % CI] | mean | 90th percentile | median ÷ paper | "
        "the paper's value lies |"
    )
    assert len(lines) == 2 + 10  # three families constrain position or orientation only, four both
    assert (
        "| Plane | 5 | position [mm] | 4.7 | 0.5 [0.5, 0.6] | 0.9 | 1.6 | ×0.12 | above all three, nearest the 90th "
        "percentile |"
    ) in lines
    assert (
        "| SE(3) | 0 | orientation [°] | 2.3 | 1.6 [1.2, 1.9] | 7.6 | 16.1 | ×0.69 | between the median and the "
        "mean, nearest the median |"
    ) in lines
    assert (
        "| Line + Orientation | 2 | position [mm] | 7.8 | 2.9 [2.5, 3.1] | 6.2 | 9.7 | ×0.37 | between the mean and "
        "the 90th percentile, nearest the 90th percentile |"
    ) in lines
    assert (
        "| Line | 4 | position [mm] | 7.2 | 1.4 [1.3, 1.6] | 3.4 | 3.2 | ×0.20 | above all three, nearest the mean |"
        in (lines)
    )  # Line's mean lies above its 90th percentile
    paper["plane"]["pos_mm"] = None  # not reported: this run's statistics alone
    assert "| Plane | 5 | position [mm] | – | 0.5 [0.5, 0.6] | 0.9 | 1.6 | – | – |" in (
        page.sample_error_table(ur5, paper).splitlines()
    )


def test_paper_statistic_paragraph_on_the_committed_results(committed, paper):
    assert page.paper_statistic_paragraph(committed["ur5"], paper) == (
        "Table tab:size-sweep-compare does not state whether its values are medians, means or another statistic. "
        "Of its 10 values for the UR5, 4 lie above this run's median, mean and 90th percentile alike, 6 between two "
        "of them and 0 below all three. Where the paper's value lies above all three, this run's error is lower "
        "whichever of them it holds. In ratio, it lies nearest this run's median for 3 of them, mean for 2 and "
        "90th percentile for 5. The count below and the scorecard's verdict compare this run's median with the "
        "paper's value, so they treat the paper's values as medians."
    )
    panda = page.paper_statistic_paragraph(committed["panda"], page.paper_errors("panda"))
    assert "Of its 10 values for the Franka, 2 lie above" in panda and "median for 5 of them, mean for 2" in panda


def test_paper_statistic_paragraph_other_branches(ur5, paper):
    for e in ur5["families"].values():  # this run's errors ten times the paper's: every value below all three
        for metric in ("pos_mm", "orn_deg"):
            if e["heldout"][metric] is not None:
                e["heldout"][metric] = {k: v * 100 for k, v in e["heldout"][metric].items()}
    text = page.paper_statistic_paragraph(ur5, paper)
    assert "0 lie above this run's median, mean and 90th percentile alike, 0 between two of them and 10 below" in text
    assert "Where it lies below all three, this run's error is higher whichever of them it holds. " in text
    assert "lies above all three" not in text and "median for 10 of them, mean for 0 and 90th percentile for 0" in text
    none = {f: {"pos_mm": None, "orn_deg": None} for f in paper}
    assert page.paper_statistic_paragraph(ur5, none) == "The paper reports no sample errors for the UR5."


def test_paper_agreement_names_misses_undecided_and_far_lower_ones(ur5, paper):
    low = (
        " 7 of them lie below 1/2 of the paper's (Plane position ×0.12, Line position ×0.20, Position position "
        "×0.13, Plane + Orientation position ×0.18, Line + Orientation position ×0.37, Line + Orientation "
        "orientation ×0.24, SE(3) position ×0.37): an error that much lower than the paper's is a difference to "
        "explain, not agreement with it."
    )
    assert page.paper_agreement_paragraph(ur5, paper) == "All 10 medians of the UR5 are within 2× of the paper's." + low
    ur5["families"]["se3"]["heldout"]["pos_mm"] = {"median": 30.0, "ci_low": 25.0, "ci_high": 35.0}
    assert page.paper_agreement_paragraph(ur5, paper).startswith(
        "9 of 10 medians of the UR5 are within 2× of the paper's; 1 are not: SE(3) position (30.0 mm, 3.30×). "
        "6 of them lie below 1/2"
    )
    ur5["families"]["se3"]["heldout"]["pos_mm"]["ci_low"] = 15.0  # 2 × 9.1 mm lies inside [15, 35]
    assert (
        " For SE(3) 2× the paper's value lies inside the 95 % interval, so with this many targets the miss cannot be "
        "told apart from a value just within 2×. 6 of them"
    ) in page.paper_agreement_paragraph(ur5, paper)
    for f, e in ur5["families"].items():  # every median at the paper's value: none far below it
        for metric in ("pos_mm", "orn_deg"):
            if e["heldout"][metric] is not None:
                e["heldout"][metric] = {"median": paper[f][metric], "ci_low": 0.0, "ci_high": 99.0}
    assert page.paper_agreement_paragraph(ur5, paper) == "All 10 medians of the UR5 are within 2× of the paper's."
    none = {f: {"pos_mm": None, "orn_deg": None} for f in paper}
    assert page.paper_agreement_paragraph(ur5, none) == "The paper reports no sample errors for the UR5."


def test_causes_paragraph_on_the_committed_results(committed):
    text = page.causes_paragraph(committed["ur5"])
    assert text.startswith(
        "Training targets against held-out targets: the error ratio ranges from 0.79 to 1.10 "
        "(median 1.02). The model errs about as much"
    )
    assert (
        "Starting from the exact marginal changes the orientation errors by a factor of 0.62–0.91 (largest gain: "
        "SE(3), 1.6° → 1.0°) and the position errors by 0.72–0.94. "
    ) in text
    assert text.endswith(
        "recovers a median 102 % of the exact start's gain, over the errors where that gain exceeds "
        "10 %; in orientation: Orientation 1.3° → 1.1°, Plane + Orientation 1.0° → 0.8°, Line + "
        "Orientation 0.9° → 0.7°, SE(3) 1.6° → 1.1°."
    )
    assert "recovers a median 65 %" in page.causes_paragraph(committed["panda"])


def test_causes_paragraph_other_branches(ur5):
    for e in ur5["families"].values():  # training targets err three times as much
        for metric in ("pos_mm", "orn_deg"):
            if e["train"][metric] is not None:
                e["train"][metric]["median"] *= 3
    assert "The errors on training and held-out targets differ markedly; see the figure. " in page.causes_paragraph(ur5)
    for e in ur5["families"].values():  # the exact start gains nothing: no renoised sentence
        e["exact_start"] = copy.deepcopy(e["heldout"])
    text = page.causes_paragraph(ur5)
    assert "Without using the answer" not in text and text.endswith("it explains is not known.")
    for e in ur5["families"].values():  # no family constrains the orientation
        e["heldout"]["orn_deg"] = None
    assert "changes the position errors by a factor of 1.00–1.00. " in page.causes_paragraph(ur5)


def test_row_error_table_has_one_row_per_family(ur5):
    lines = page.row_error_table(ur5).splitlines()
    assert len(lines) == 2 + len(FAMILY_NAMES)
    assert "| Plane | p_z: 0.55 (0.51) |" in lines


def test_roll_paragraph_counts_the_flange_roll(committed, ur5):
    assert page.roll_paragraphs(ur5) == [
        "On 3 of the 3 families that fix the whole orientation, the largest rotation row is rot z*, the roll about the "
        "flange axis (Orientation, Plane + Orientation, SE(3)); on 3 of them the exact start lowers rot z* by more "
        "degrees than any other rotation row."
    ]
    assert "; on 2 of them the exact start" in page.roll_paragraphs(committed["panda"])[0]
    for e in ur5["families"].values():  # rot x* becomes the largest row and drops most everywhere
        if "rot x*" in e["heldout"]["rows"]:
            e["heldout"]["rows"]["rot x*"] = 10.0
    assert page.roll_paragraphs(ur5)[0].startswith(
        "On 0 of the 3 families that fix the whole orientation, the largest rotation row is rot z*, the roll about the "
        "flange axis; on 0 of them"
    )
    for e in ur5["families"].values():
        e["heldout"]["rows"].pop("rot z*", None)
    assert page.roll_paragraphs(ur5) == []
