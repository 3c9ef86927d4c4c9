"""The training-set-size page's Markdown (``ikgeo.report.size_ablation``) on the committed ``cpu`` results files and
on edited copies of them: each table has a row per family or finding and shows the file's values, and each
sentence follows its branch."""

import copy
import shutil

import pytest

from ikgeo.analysis.size_ablation import findings
from ikgeo.paths import REPO, read_results
from ikgeo.report import size_ablation as page


@pytest.fixture(scope="module")
def ur5():
    return read_results("cpu", "ur5", "size_ablation")


@pytest.fixture(scope="module")
def panda():
    return read_results("cpu", "panda", "size_ablation")


def _trained(result: dict) -> dict:
    """A copy of ``result`` whose jointly-trained errors equal the per-family ones at the largest N (no family is
    undertrained) and whose orientation errors there are 5° (every model follows the target orientation)."""
    out = copy.deepcopy(result)
    for e in out["families"].values():
        if e["orn_deg"][-1] is not None:
            e["orn_deg"][-1] = 5.0
        e["joint"] = {m: e[m][-1] for m in ("pos_mm", "orn_deg")}
    return out


def test_other_arm_results_are_the_other_paper_arm(ur5, panda):
    assert page.other_arm_results("ur5", "cpu") == [panda]
    assert page.other_arm_results("panda", "cpu") == [ur5]
    assert page.other_arm_results("my_arm", "cpu") == []  # an arm outside the paper has no other arms to add


def test_other_arm_results_are_none_when_one_is_missing(tmp_path, monkeypatch):
    shutil.copytree(REPO / "results" / "cpu" / "ur5", tmp_path / "cpu" / "ur5")
    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path))
    assert page.other_arm_results("ur5", "cpu") is None


def test_setup_paragraph_on_the_committed_file(ur5, panda):
    text = page.setup_paragraph(ur5, "cpu", [panda])
    assert text.startswith(
        "N grid: 500, 4,500, 40,000 configurations. Every per-family model: width 128, 3 residual "
        "blocks, 2× inner width (0.37M parameters), 8,000 steps at batch 256 (lr 0.001, cosine), 10 "
        "samples per held-out target."
    )
    assert "Training and evaluating the 21 cells of this robot took 49.0 minutes summed over cells" in text
    assert text.endswith(
        " Both robots together: 96 minutes summed over cells, so about 48 minutes of wall time at "
        "the default two cells at a time on a 2-core machine (the budget at `cpu` is 60 minutes)."
    )


def test_setup_paragraph_branches(ur5, panda):
    assert page.setup_paragraph(ur5, "cpu", None).endswith("(one torch thread each).")  # the other arm is missing
    assert page.setup_paragraph(ur5, "cpu", []).endswith(
        " Both robots together: 49 minutes summed over cells, so "
        "about 25 minutes of wall time at the default two cells at a "
        "time on a 2-core machine (the budget at `cpu` is 60 minutes)."
    )
    assert page.setup_paragraph(ur5, "paper", [panda]).endswith("at a time on a 2-core machine.")


def test_comparison_table_has_one_row_per_family(ur5, panda):
    lines = page.comparison_table(ur5).splitlines()
    assert lines[0] == (
        "| constraint | ID | per-family pos [mm] (N=40,000) | per-family orn [°] | joint pos [mm] | joint orn [°] |"
    )
    assert len(lines) == 2 + len(ur5["families"]) == 9
    assert lines[2] == "| Plane | 5 | 8.9 / 6.4 (×0.72) | – | 4.7 / 0.7 (×0.14) | – |"
    assert (
        lines[-1]
        == "| SE(3) | 0 | 12.4 / 108.9 (×8.78) | 3.4 / 129.7 (×38.15) | 9.1 / 3.6 (×0.39) | 2.3 / 1.9 (×0.82) |"
    )
    assert "| Plane | 6 | 9.7 / 30.6 (×3.16) |" in page.comparison_table(panda)  # the Franka's paper values


def test_comparison_table_without_the_joint_model(ur5):
    edited = copy.deepcopy(ur5)
    for e in edited["families"].values():
        e["joint"] = None  # no samples.json of the jointly-trained model
    assert page.comparison_table(edited).splitlines()[2] == "| Plane | 5 | 8.9 / 6.4 (×0.72) | – | 4.7 / – | – |"


def test_findings_table_has_one_row_per_finding(ur5, panda):
    lines = page.findings_table(ur5).splitlines()
    assert lines[0] == "| finding (paper) | holds here | measured | caveat |"
    assert len(lines) == 2 + len(findings(ur5)) == 6
    assert lines[2].startswith(
        "| low-codimension families reach low error with little data | **no** | gain from "
        "N_min to N_max: k ≤ 2: plane 3.22×, line 2.70×;"
    )
    assert lines[4] == (
        "| UR5 SE(3) is the hardest condition | yes | SE(3) position error at N_min 100.1 mm ranks 1 "
        "of 6 | undertrained: SE(3) |"
    )
    assert "| Franka SE(3) behaves like a low-codimension family | **no** |" in page.findings_table(panda)


def test_findings_table_follows_the_data(ur5):
    edited = _trained(ur5)
    edited["families"]["plane"]["pos_mm"] = [6.5, 6.4, 6.38]  # low codimension: little gain from more data
    edited["families"]["line"]["pos_mm"] = [16.2, 16.1, 16.09]
    row = page.findings_table(edited).splitlines()[2]
    assert row.startswith("| low-codimension families reach low error with little data | yes | ")
    assert row.endswith(" | – |")  # no undertrained family: no caveat


def test_undertrained_paragraph_on_the_committed_file(ur5):
    assert page.undertrained_paragraph(ur5, "cpu") == (
        "On the UR5, 7 of 7 per-family models err more than 5× the jointly-trained model at the largest N (Plane, "
        "Line, Position, Orientation, Plane + Orientation, Line + Orientation, SE(3)). The orientation error of "
        "Orientation, Plane + Orientation, Line + Orientation, SE(3) at N = 40,000 is 77°, 111°, 93°, 130°, against "
        "132° for a rotation drawn uniformly at random: at this budget those models have not learned to follow the "
        "target orientation, so the orientation rows of the table and the orientation curves of the figure measure "
        "the budget, not the effect of N. The `cpu` grid and per-cell size were chosen to fit the 60-minute budget "
        "for both robots on the 2-core machine; the `paper` preset (the joint model's network and schedule per cell) "
        "is the one that can test these findings, on a GPU."
    )


def test_undertrained_paragraph_branches(ur5):
    edited = _trained(ur5)
    assert page.undertrained_paragraph(edited, "paper") == (
        "On the UR5, 0 of 7 per-family models err more than 5× the jointly-trained model at the largest N (none)."
    )
    edited["families"]["se3"]["orn_deg"][-1] = 60.0  # above a third of a random rotation's 132°
    text = page.undertrained_paragraph(edited, "cpu")
    assert " The orientation error of SE(3) at N = 40,000 is 60°, against 132° for a rotation" in text
    assert text.endswith("can test these findings, on a GPU.")
