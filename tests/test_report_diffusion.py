"""The trained-model page's tables and sentences (``ikgeo.report.diffusion``), on the committed results files and on
edited copies of them that take each other branch."""

import copy
from types import SimpleNamespace

import pytest

from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.report import diffusion as page


@pytest.fixture(scope="module")
def committed():
    return {robot: read_results("cpu", robot, "diffusion") for robot in ("ur5", "panda")}


@pytest.fixture
def ur5(committed):
    return copy.deepcopy(committed["ur5"])


@pytest.fixture
def paper():
    return page.paper_errors("ur5")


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


def test_sample_error_table_has_one_row_per_family(ur5, paper):
    lines = page.sample_error_table(ur5, paper).splitlines()
    assert lines[0] == "| constraint | ID | position [mm] | orientation [°] |" and len(lines) == 2 + len(FAMILY_NAMES)
    assert "| Plane | 5 | 4.7 / 0.5 [0.5, 0.6] (×0.12) | – |" in lines
    assert "| SE(3) | 0 | 9.1 / 3.4 [3.0, 3.8] (×0.37) | 2.3 / 1.6 [1.2, 1.9] (×0.69) |" in lines


def test_paper_agreement_names_misses_and_undecided_ones(ur5, paper):
    assert page.paper_agreement_paragraph(ur5, paper) == "All 10 medians of the UR5 are within 2× of the paper's."
    ur5["families"]["se3"]["heldout"]["pos_mm"] = {"median": 30.0, "ci_low": 25.0, "ci_high": 35.0}
    assert page.paper_agreement_paragraph(ur5, paper) == (
        "9 of 10 medians of the UR5 are within 2× of the paper's; 1 are not: SE(3) position (30.0 mm, 3.30×)."
    )
    ur5["families"]["se3"]["heldout"]["pos_mm"]["ci_low"] = 15.0  # 2 × 9.1 mm lies inside [15, 35]
    assert page.paper_agreement_paragraph(ur5, paper).endswith(
        " For SE(3) 2× the paper's value lies inside the 95 % interval, so with this many targets the miss cannot be "
        "told apart from a value just within 2×."
    )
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
