"""The intrinsic-dimension page's tables and sentences (ikgeo.report.intrinsic_dimension), on the committed cpu
results files and on edited copies that take each prose branch."""

import copy

import pytest

from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.report import intrinsic_dimension as page


@pytest.fixture(scope="module", params=["ur5", "panda"])
def committed(request):
    """(robot, intrinsic_dim.json of the committed cpu run): read-only, tests edit copies."""
    return request.param, read_results("cpu", request.param, "intrinsic_dim")


def _rows(table: str) -> list[list[str]]:
    """The body rows of a Markdown table, split into cells."""
    lines = table.splitlines()
    assert lines[1].startswith("| --- |")
    return [[c.strip() for c in line.strip("|").split(" | ")] for line in lines[2:]]


def test_glued_values_come_from_the_file(committed):
    _, r = committed
    values = page.glued_values(r)
    assert values == {
        "n_targets": str(r["params"]["targets_per_family"]),
        "n_samples": str(r["params"]["samples_per_target"]),
        "n_base": str(r["params"]["baseline_samples_per_target"]),
        "valid_pos": "20",
        "valid_orn": "5",
        "n_draws": str(r["params"]["spread_draws"]),
    }


def test_estimates_table_has_a_row_per_family_with_the_files_values(committed):
    robot, r = committed
    rows = _rows(page.estimates_table(r, robot))
    assert [row[0] for row in rows] == [FAMILIES[f].label for f in FAMILY_NAMES]
    assert len(rows[0]) == 2 + 7
    for row, fam in zip(rows, FAMILY_NAMES):
        e = r["families"][fam]
        assert row[1] == str(e["analytic_id"])
        assert f"**{e['score_svd_dagger']:.1f}**" in row[-1]  # Score-SVD† is exact everywhere in this run
        assert f"{e['mle_nn10']:.1f}" in row[3].split(" / ")[1]
    if robot == "ur5":
        assert rows[-1][-2] == "3 / 7.0 (+4.0)"  # Score-SVD on SE(3): far from 0, not bold


def test_estimates_table_bolds_only_exact_values(committed):
    robot, r = committed
    edited = copy.deepcopy(r)
    edited["families"]["plane"]["score_svd_dagger"] = edited["families"]["plane"]["analytic_id"] + 1.0
    row = _rows(page.estimates_table(edited, robot))[0]
    assert "**" not in row[-1] and f"{edited['families']['plane']['score_svd_dagger']:.1f}" in row[-1]


def test_dagger_sentence_both_ways(committed):
    robot, r = committed
    assert page.dagger_sentence(r, robot).startswith(
        f"Score-SVD† recovers the analytic dimension on **{len(FAMILY_NAMES)} of {len(FAMILY_NAMES)}** conditions "
        "of this robot, every one."
    )
    edited = copy.deepcopy(r)
    analytic = edited["families"]["position"]["analytic_id"]
    edited["families"]["position"]["score_svd_dagger"] = analytic + 1.0
    text = page.dagger_sentence(edited, robot)
    assert f"**{len(FAMILY_NAMES) - 1} of {len(FAMILY_NAMES)}**" in text
    assert (
        f"; it misses Position: {analytic + 1} vs {analytic}. The last section of this page tests every claim"
    ) in text


def test_seed_spread_table_and_sentence(committed):
    _, r = committed
    table, sentence = page.seed_spread_paragraphs(r)
    rows = _rows(table)
    draws = r["params"]["spread_draws"]
    assert len(rows) == len(FAMILY_NAMES)
    plane = r["families"]["plane"]["seed_spread"]
    assert rows[0][3] == f"{plane['exact_draws']} of {draws}"
    assert rows[0][4] == f"{min(plane['score_svd_dagger']):g}–{max(plane['score_svd_dagger']):g}"
    assert sentence == "Every redraw of every family lands on n − k: no verdict above rests on the draw."


def test_seed_spread_names_the_families_at_the_margin(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    edited["families"]["line"]["seed_spread"]["exact_draws"] = 11
    edited["families"]["se3"]["seed_spread"]["exact_draws"] = 3
    _, sentence = page.seed_spread_paragraphs(edited)
    assert sentence.startswith("Not every redraw lands on n − k for Line (11 of 20) and SE(3) (3 of 20). There")


def test_seed_spread_without_redraws_is_one_note(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    edited["params"]["spread_draws"] = 0
    assert page.seed_spread_paragraphs(edited) == ["No redraws were made (`spread_draws = 0`)."]


def test_anatomy_paragraph_on_the_committed_run():
    r = read_results("cpu", "ur5", "intrinsic_dim")
    assert page.anatomy_paragraph(r) == (
        "The learned normal strengths lie between 13.9 and 15.8 (weakest direction per family), against 16.1 for an "
        "exact score. The strongest tangent component is 1.4 (median) on the position-only families and 2.9 on the "
        "families that constrain orientation. Fewer than three in four single samples are exact on: Orientation "
        "(63 %, contrast 2.9)."
    )


def test_anatomy_paragraph_branches(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    for e in edited["families"].values():
        e["exact_fraction"] = 1.0
    assert page.anatomy_paragraph(edited).endswith(" At least three in four single samples are exact on every family.")
    edited["families"]["line"]["score_anatomy"]["constraint_rows"] = [3.0, 14.0]  # p_y far below the off-torus
    edited["families"]["orientation"]["exact_fraction"] = 0.5
    edited["families"]["orientation"]["score_anatomy"]["contrast"] = None
    text = page.anatomy_paragraph(edited)
    assert (
        "Constraint rows learned more loosely than the off-torus directions (below 85 % of them): p_y on Line (3.0)."
    ) in text
    assert text.endswith("Fewer than three in four single samples are exact on: Orientation (50 %, contrast –).")
    assert "The strongest tangent component" in text
    for fam in ("plane", "line", "position"):  # no position-only family with a tangent direction left
        edited["families"][fam]["score_anatomy"]["tangent"] = []
    assert "The strongest tangent component" not in page.anatomy_paragraph(edited)


def test_t_range_table_both_ways(committed):
    _, r = committed
    rows = _rows(page.t_range_table(r))
    assert len(rows) == len(FAMILY_NAMES) and all(row[3] == "yes" for row in rows)
    if r["params"]["robot"] == "ur5":
        assert rows[0] == ["Plane", "5", "1–50", "yes"]
    edited = copy.deepcopy(r)
    for s in edited["t_sweep"]["families"]["se3"]["score_svd_dagger"]:
        s["median"] = 3.0
    analytic = str(r["families"]["se3"]["analytic_id"])  # 0 on the UR5, 1 on the Panda
    assert _rows(page.t_range_table(edited))[-1] == ["SE(3)", analytic, "none", "**no**"]


def test_claims_section(committed):
    robot, r = committed
    text = page.claims_section(r, robot)
    assert text.startswith("An estimate, a median over targets, counts as exact within 0.5 of n − k.\n\n| claim")
    rows = _rows(text.split("\n\n", 1)[1])
    assert len(rows) == 5 and rows[0][1] == "holds (7 of 7, t = 15, K = 50)"
