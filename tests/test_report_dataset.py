"""The data page's tables and sentences (``ikgeo.report.dataset``), on the committed results files and on edited
copies of them that take each other branch."""

import copy

import pytest

from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.report import dataset as page


@pytest.fixture(scope="module")
def committed():
    return {robot: read_results("cpu", robot, "dataset") for robot in ("ur5", "panda")}


@pytest.fixture
def ur5(committed):
    return copy.deepcopy(committed["ur5"])


def test_shell_table_sets_each_bound_beside_the_papers(ur5):
    assert page.shell_table(ur5).splitlines()[2] == (
        "| UR5 | 0.2 / 0.20 (+0.00) | 0.7 / 0.70 (+0.00) | -0.1 / -0.10 (+0.00) | 0.8 / 0.80 (+0.00) |"
    )
    ur5["workspace"]["r_max"] = 0.75
    assert "| 0.7 / 0.75 (+0.05) |" in page.shell_table(ur5)


def test_families_table_has_one_row_per_family_and_marks_a_rank_that_differs(ur5):
    lines = page.families_table(ur5, 20).splitlines()
    assert len(lines) == 2 + len(FAMILY_NAMES) and lines[0].endswith(
        "| $n$ − rank $Dh_\\mathbf{c}$ (20 configurations) |"
    )
    assert "| Plane | 001 \\| 000 | 1 | 5 / 5 (+0) | 5 |" in lines
    ur5["families"]["line"]["rank_id"] = 3
    assert "| Line | 011 \\| 000 | 2 | 4 / 4 (+0) | 3 (differs) |" in page.families_table(ur5, 20)


def test_rank_paragraph_names_the_families_that_differ(committed, ur5):
    assert page.rank_paragraph(ur5) == (
        "With $n = 6$, the rank of $D h_\\mathbf{c}$ on the training data gives the "
        "analytic dimension for every family."
    )
    assert page.rank_paragraph(committed["panda"]).startswith("With $n = 7$")
    ur5["families"]["line"]["rank_id"] = 3
    ur5["families"]["se3"]["rank_id"] = 1
    assert page.rank_paragraph(ur5).endswith(
        "for every family except Line and SE(3), where the median numerical rank differs from $k$."
    )


def test_counts_table_has_one_row_per_family(ur5):
    lines = page.counts_table(ur5).splitlines()
    assert len(lines) == 2 + len(FAMILY_NAMES)
    assert "| Orientation | 800 / 800 | 600 / 600 | grid | 274,000 / 478,707 (×1.75) | 30 / 45,769 |" in lines
    assert "| SE(3) | 8,000 / 8,000 | all / all | 1 | 62,000 / 61,346 (×0.99) | 30 / 232 |" in lines


def test_count_paragraph_names_far_and_capped_families(committed, ur5):
    (text,) = page.count_paragraphs(ur5)
    assert text.startswith(
        "5 of the 7 families come within 20 % of the paper's totals (Plane ×1.00, Line ×1.00, "
        "Position ×1.09, Plane + Orientation ×1.00, SE(3) ×0.99). Orientation (×1.75) and Line + "
        "Orientation (×1.67) differ by more. For Orientation and Line + Orientation the median "
        "target reaches its cap"
    )
    assert "Orientation (×4.53) and Line + Orientation (×4.21) differ" in page.count_paragraphs(committed["panda"])[0]
    ur5["families"]["line+orientation"]["ratio_to_paper"] = 1.1
    ur5["families"]["orientation"]["train"]["per_target"]["median"] = 500.0  # below its cap of 600
    (text,) = page.count_paragraphs(ur5)
    assert text.startswith("6 of the 7") and "Line + Orientation ×1.10, SE(3)" in text
    assert text.endswith(" Orientation (×1.75) differs by more.")  # … and, below its cap, no word about caps
    ur5["families"]["orientation"]["ratio_to_paper"] = 0.9
    assert page.count_paragraphs(ur5)[0].startswith("7 of the 7 families come within 20 %")
    assert page.count_paragraphs(ur5)[0].endswith("Line + Orientation ×1.10, SE(3) ×0.99).")
    for e in ur5["families"].values():
        e["ratio_to_paper"] = 2.0
    assert page.count_paragraphs(ur5)[0].startswith(
        "0 of the 7 families come within 20 % of the paper's totals. Plane (×2.00), Line (×2.00)"
    )
    ur5["robot"] = "an_arm_the_paper_did_not_study"
    assert page.count_paragraphs(ur5) == []


def test_residual_paragraph_bounds_the_worst_error_by_a_power_of_ten(committed, ur5):
    text = page.residual_paragraph(ur5)
    assert "Forward kinematics of all 2,580,700 configurations of both splits" in text
    assert text.endswith("gives position errors below $10^{-10}$ mm and orientation errors below $10^{-9}$°.")
    assert "below $10^{-9}$ mm and orientation errors below $10^{-10}$°" in page.residual_paragraph(committed["panda"])
    ur5["families"]["se3"]["eval"]["max_pos_mm"] = 0.02  # a wrong configuration in the held-out split
    assert "position errors below $10^{-1}$ mm" in page.residual_paragraph(ur5)
    for e in ur5["families"].values():
        for split in ("train", "eval"):
            e[split]["max_orn_deg"] = None if e[split]["max_orn_deg"] is None else 0.0
    assert page.residual_paragraph(ur5).endswith("orientation errors below $0$°.")


def test_settings_table_is_the_runs_settings():
    lines = page.settings_table("cpu", "panda").splitlines()
    assert lines[0] == "| setting | paper | `cpu` preset |"
    assert "| hidden width | 512 | 384 |" in lines and "| parameters (Franka input) | 25.6M | 4.16M |" in lines
