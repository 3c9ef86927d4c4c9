"""The summary page's Markdown (``ikgeo.report.summary``) on the committed ``cpu`` results files and on edited copies
of them: each table has a row per claim and shows the file's verdicts, and each sentence follows its branch."""

import copy

import pytest

from ikgeo.analysis.scorecard import error_ratios, scorecard
from ikgeo.paths import read_results
from ikgeo.report import summary as page

ROBOTS = ["ur5", "panda"]


@pytest.fixture(scope="module")
def verdicts():
    return scorecard("cpu", ROBOTS)  # write=False: the committed summary.json stays as it is


@pytest.fixture(scope="module")
def committed():
    return {
        s: page.results_of("cpu", ROBOTS, s)
        for s in ("intrinsic_dim", "interpolation", "samples", "training_history", "width_probe")
    }


def test_results_of_reads_each_robot_in_order():
    ids = page.results_of("cpu", ROBOTS, "intrinsic_dim")
    assert [r["params"]["robot"] for r in ids] == ROBOTS
    assert ids[0] == read_results("cpu", "ur5", "intrinsic_dim")
    assert page.results_of("cpu", ["ur5"], "no_such_section") == [None]


def test_headline_counts_measured_and_held(verdicts):
    assert page.headline(verdicts, ROBOTS, "cpu") == (
        "Of the 25 verdicts on this page (2 arms, preset `cpu`), **19 hold** and 6 miss."
    )
    one = [v for v in verdicts if v["robot"] == "ur5"]
    one[0] = {**one[0], "holds": None}  # a section that has not run is not counted
    held = sum(bool(v["holds"]) for v in one)
    assert page.headline(one, ["ur5"], "cpu") == (
        f"Of the {len(one) - 1} verdicts on this page (1 arm, preset "
        f"`cpu`), **{held} hold** and {len(one) - 1 - held} miss."
    )


def test_claims_table_has_one_row_per_claim_and_links_the_pages(verdicts):
    table = page.claims_table(verdicts, ROBOTS, ["intrinsic_dim"])
    lines = table.splitlines()
    claims = {v["claim"] for v in verdicts if v["section"] == "intrinsic_dim"}
    assert lines[0] == "| claim (the test applied) | UR5 | Franka |"
    assert len(lines) == 2 + len(claims) == 7
    assert (
        "| Score-SVD† (median over targets) equals n − k on every condition | [✓ holds (7 of 7, t = 15, K = 50)]"
        "(intrinsic_dimension_ur5.ipynb) | [✓ holds (7 of 7, t = 15, K = 50)](intrinsic_dimension_panda.ipynb) |"
        in lines
    )
    assert "[✗ **misses** (6 of 7, K ≥ 24)](intrinsic_dimension_ur5.ipynb)" in table
    interp = page.claims_table(verdicts, ROBOTS, ["interpolation"]).splitlines()
    discrete = next(line for line in interp if line.startswith("| on a discrete (ID 0) condition"))
    assert discrete.endswith("(interpolation_ur5.ipynb) | – |")  # the Franka has no ID-0 condition
    both = page.claims_table(verdicts, ROBOTS, ["samples", "size_ablation"])
    assert "(diffusion_ur5.ipynb)" in both and "(size_ablation_panda.ipynb)" in both
    assert "(interpolation_ur5.ipynb)" not in both


def test_a_flipped_verdict_shows_as_a_miss(verdicts):
    flipped = copy.deepcopy(verdicts)
    v = next(v for v in flipped if v["robot"] == "panda" and v["section"] == "intrinsic_dim")
    v["holds"], v["passed"] = False, 6
    assert "[✗ **misses** (6 of 7, t = 15, K = 50)](intrinsic_dimension_panda.ipynb)" in page.claims_table(
        flipped, ROBOTS, ["intrinsic_dim"]
    )


def test_misses_list_names_the_conditions_and_caveats(verdicts):
    assert page.misses_list(verdicts, ["intrinsic_dim"]) == (
        "* UR5, *Score-SVD† settles at n − k once K reaches twice the ambient dimension (the first K of the sweep at "
        "or above it) and stays there*: Orientation: exact from K = 32."
    )
    ablation = page.misses_list(verdicts, ["samples", "size_ablation"]).splitlines()
    assert len(ablation) == 8
    assert ablation[2] == (
        "* UR5, *UR5 SE(3) is the hardest condition*: holds. Caveat: undertrained per-family models: SE(3)."
    )


def test_misses_list_says_so_when_every_condition_meets_every_claim(verdicts):
    clean = [{**v, "misses": [], "caveat": "", "holds": True} for v in verdicts]
    assert page.misses_list(clean, ["intrinsic_dim"]) == "Every condition meets every claim."
    caveat_only = [{**clean[0], "holds": False, "caveat": "a reason"}]
    assert page.misses_list(caveat_only, ["intrinsic_dim"]).endswith(": misses. Caveat: a reason.")


def test_redraw_notes_name_the_conditions_exact_in_only_some_redraws(committed):
    ids = committed["intrinsic_dim"]
    assert page.redraw_notes(ids, ROBOTS) == []  # every committed redraw is exact
    edited = copy.deepcopy(ids)
    edited[0]["families"]["plane"]["seed_spread"]["exact_draws"] = 17
    edited[1]["families"]["line"]["seed_spread"]["exact_draws"] = 3
    edited[1]["families"]["se3"]["seed_spread"]["exact_draws"] = 19
    notes = page.redraw_notes(edited, ROBOTS)
    assert len(notes) == 1
    assert (
        "land on n − k on the UR5, Plane in 17 of 20; on the Franka, Line in 3 of 20 and SE(3) in 19 of 20, and in "
        "all of them on every other condition."
    ) in notes[0]
    assert page.redraw_notes([None, edited[1]], ROBOTS)[0].count("on the ") == 1  # a missing file is passed over


def test_overview_notes_only_when_a_file_is_missing(committed):
    ids, interps = committed["intrinsic_dim"], committed["interpolation"]
    assert page.overview_notes(ids, interps) == []
    missing = ["The intrinsic-dimension and interpolation results of every arm are needed for this figure."]
    assert page.overview_notes([ids[0], None], interps) == missing
    assert page.overview_notes(ids, [interps[0], None]) == missing
    assert page.overview_notes(ids, [None, interps[1]]) == []  # panel (c) draws the last arm only


def test_arms_with_both_keeps_the_complete_arms(committed):
    ids, interps = committed["intrinsic_dim"], committed["interpolation"]
    assert page.arms_with_both(ids, interps) == (ids, interps)
    assert page.arms_with_both(ids, [None, interps[1]]) == ([ids[1]], [interps[1]])
    assert page.arms_with_both([None, None], interps) == ([], [])


def test_paper_ratio_rows_go_robot_after_robot(committed):
    samples, interps = committed["samples"], committed["interpolation"]
    rows = page.paper_ratio_rows(ROBOTS, samples, interps)
    expected = (
        error_ratios("samples", samples[0], "ur5")
        + error_ratios("interpolation", interps[0], "ur5")
        + error_ratios("samples", samples[1], "panda")
        + error_ratios("interpolation", interps[1], "panda")
    )
    assert rows == expected and len(rows) == 40
    assert {r["section"] for r in page.paper_ratio_rows(ROBOTS, [None, None], interps)} == {"interpolation"}
    assert page.paper_ratio_rows(ROBOTS, [None, None], [None, None]) == []


def test_training_history_list_on_the_committed_files(committed):
    text = page.training_history_list(ROBOTS, committed["training_history"], committed["width_probe"])
    ur5, panda = text.splitlines()
    assert ur5 == (
        "* [UR5](training_history_ur5.ipynb): claims on samples, dimension and interpolation holding at "
        "steps 60k, 100k, 160k, 200k, 240k, 280k, 300k: 6 of 9 → 8 of 9 → 9 of 9 → 8 of 9 → 9 of 9 → 8 of "
        "9 → 8 of 9."
    )  # no error above 2×, no width probe
    assert (
        " 2 errors are still above 2× the paper's; continuing each one's trend over the checkpoints (its fitted "
        "log–log slope) brings all of them within 2× by about 425k steps (1.4× this run's training)."
    ) in panda
    assert panda.endswith(
        " This run is a wider network (384 wide, 4.2M parameters) that replaced a 256-wide run "
        "(1.85M), which held 3 of 8 at its last step, 300k (see the [width comparison]"
        "(training_history_panda.ipynb))."
    )
    only = page.training_history_list(ROBOTS, [None, committed["training_history"][1]], committed["width_probe"])
    assert only.startswith("* [Franka]") and "\n" not in only
    assert page.training_history_list(ROBOTS, [None, None], [None, None]) == (
        "No training history has been measured for these arms."
    )


def test_history_line_extrapolation_branches(committed):
    hist = copy.deepcopy(committed["training_history"][1])
    hist["extrapolation"][0]["steps_to_goal"] = None
    line = page.history_line("panda", hist, None)
    assert " 2 errors are still above 2× the paper's; continuing" in line and "brings 1 of them within 2×" in line
    hist["extrapolation"] = hist["extrapolation"][:1]
    assert line.endswith("this run's training).")  # no probe: nothing after the trend
    assert page.history_line("panda", hist, None).endswith(
        " 1 error is still above 2× the paper's; on its present trend none of them comes within 2× in reach."
    )


def test_history_line_width_probe_beside_this_run(committed):
    hist, probe = committed["training_history"][1], copy.deepcopy(committed["width_probe"][1])
    probe["params"]["probe_sha256"] = ["another run"]
    assert "wider network" not in page.history_line("panda", hist, probe)  # steps differ: a probe of another run
    probe["params"]["base_steps"] = hist["params"]["steps"]
    line = page.history_line("panda", hist, probe)
    assert line.endswith(
        " A wider network (384 wide, 4.2M parameters) trained for 300k steps holds 7 of 8, this run "
        "at the same step 3 of 8 (see the [width probe](training_history_panda.ipynb))."
    )
    probe["params"]["probe_steps"] = [60000, 290000]
    assert "trained for 290k steps holds 7 of 8 (see the [width probe]" in page.history_line("panda", hist, probe)
