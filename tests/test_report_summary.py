"""The summary page's Markdown (``ikgeo.report.summary``) on the committed ``cpu`` results files and on edited copies
of them: each table has a row per claim and shows the file's verdicts, and each sentence follows its branch."""

import copy

import pytest

from ikgeo.analysis.scorecard import TO_EXPLAIN, UNTESTABLE, error_ratios, scorecard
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
        "Of the 29 verdicts on this page (2 arms, preset `cpu`), **20 hold** and 9 miss. 10 more are set aside and "
        "not counted: 2 are differences to explain and 8 are not testable at `cpu` (see below)."
    )
    one = [v for v in verdicts if v["robot"] == "ur5"]
    one[0] = {**one[0], "holds": None}  # a section that has not run is not counted
    counted = [v for v in one if v["holds"] is not None and not v["status"]]
    held = sum(bool(v["holds"]) for v in counted)
    assert page.headline(one, ["ur5"], "cpu").startswith(
        f"Of the {len(counted)} verdicts on this page (1 arm, preset "
        f"`cpu`), **{held} hold** and {len(counted) - held} miss. 5 more are set aside"
    )


def test_headline_leaves_out_the_verdicts_set_aside(verdicts):
    aside = [v for v in verdicts if v["status"]]
    assert {v["status"] for v in aside} == {TO_EXPLAIN, UNTESTABLE.format(preset="cpu")}
    held_aside = sum(bool(v["holds"]) for v in aside)  # 6 of the 10 pass their test: none of them counts as held
    assert held_aside == 6
    cleared = [{**v, "status": ""} for v in verdicts]
    assert page.headline(cleared, ROBOTS, "cpu") == (
        f"Of the 39 verdicts on this page (2 arms, preset `cpu`), **{20 + held_aside} hold** and 13 miss."
    )
    one = [{**verdicts[0], "status": TO_EXPLAIN}] + [{**v, "status": ""} for v in verdicts[1:3]]
    assert page.headline(one, ["ur5"], "cpu").endswith(
        "**2 hold** and 0 miss. 1 more are set aside and not counted: 1 is a difference to explain (see below)."
    )


def test_claims_table_has_one_row_per_claim_and_links_the_pages(verdicts):
    table = page.claims_table(verdicts, ROBOTS, ["intrinsic_dim"])
    lines = table.splitlines()
    claims = {v["claim"] for v in verdicts if v["section"] == "intrinsic_dim" and v["robot"] is not None}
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
        "or above it) and stays there*: Orientation: exact from K = 32.\n"
        "* Both arms, *the neighbourhood baselines drift as the ID grows (Appendix app:id-full-results): over all "
        "conditions of both arms, the rank correlation (Spearman) of each baseline's shortfall n − k − estimate "
        "with n − k is at least 0.5 (this project's threshold)*: PCA (99 %): 0.29 (paper's table 0.65)."
    )
    ablation = page.misses_list(verdicts, ["samples", "size_ablation"]).splitlines()
    assert len(ablation) == 10  # both sample verdicts (their caveat) and the eight size-ablation verdicts
    assert ablation[3] == (
        "* UR5, *UR5 SE(3) is the hardest condition*: holds. Caveat: undertrained per-family models: SE(3). "
        "Set aside: not testable at `cpu`."
    )
    assert (
        ablation[0].endswith("Set aside: a difference to explain.")
        and "medians, means or another statistic" in ablation[0]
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
    assert page.id_vs_interp_notes(ids, [None, interps[1]]) == []
    assert page.id_vs_interp_notes([None, None], interps) == [
        "No arm has both an intrinsic-dimension and an interpolation results file yet."
    ]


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
        "steps 60k, 100k, 160k, 200k, 240k, 280k, 300k: 6 of 9 → 7 of 9 → 9 of 9 → 8 of 9 → 9 of 9 → 8 of "
        "9 → 8 of 9."
    )  # no error above 2×, no width probe
    assert (
        " 2 errors are still above 2× the paper's; continuing each one's trend over the checkpoints (its fitted "
        "log–log slope) brings all of them within 2× by about 419k steps (1.4× this run's training)."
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


def test_pooled_table_links_every_pooled_arm(verdicts):
    table = page.pooled_table(verdicts, ["interpolation"]).splitlines()
    assert table[0] == "| claim over both arms (the test applied) | verdict | evidence |" and len(table) == 4
    assert table[3].startswith(
        "| the median of ν_med over all conditions of both arms is within 2× of the paper's 0.82"
    )
    assert table[3].endswith(
        "| ✗ **misses** (1.78 over 14 conditions, ×2.17) | [UR5](interpolation_ur5.ipynb), "
        "[Franka](interpolation_panda.ipynb) |"
    )
    assert page.pooled_table(verdicts, ["samples"]) == ""
    assert "the median of ν_med" not in page.claims_table(verdicts, ROBOTS, ["interpolation"])  # per-arm only


def test_set_aside_marks_show_the_status_and_the_test(verdicts):
    table = page.claims_table(verdicts, ROBOTS, ["samples", "size_ablation"])
    assert "[◇ a difference to explain (the test: ✓ holds (10 of 10))](diffusion_ur5.ipynb)" in table
    assert "[◇ not testable at `cpu` (the test: ✓ holds)](size_ablation_panda.ipynb)" in table


def test_fig2_table_and_dotted_line_note(committed):
    ids, interps = committed["intrinsic_dim"], committed["interpolation"]
    lines = page.fig2_table(ids, interps, ROBOTS).splitlines()
    assert len(lines) == 2 + 14
    assert "| UR5 | Plane | 60 | 50 | 35–70 | yes | 60 |" in lines  # the table's t̄ is the level where the ID leaves
    assert "| UR5 | SE(3) | never (on the sweep) | 50 | 35–70 | – | 99 |" in lines
    assert "| Franka | Line + Orientation | 60 | 70 | 50–99 | yes | 60 |" in lines
    assert page.fig2_table([None, None], interps, ROBOTS) == ""
    assert page.dotted_line_note().startswith("The paper gives the level of its dotted lines nowhere")


def test_nu_notes_and_table_state_the_contradiction(committed):
    interps = committed["interpolation"]
    notes = page.nu_notes(interps, ROBOTS)
    assert len(notes) == 4 and notes[0].startswith("**This run contradicts the paper on ν.**")
    assert (
        "at the paper's t̄, ν_med lies above 1.45 on 11 of 14 conditions, and its median over them is 1.78" in notes[0]
    )
    assert "ρ_med is 1.22× the paper's" in notes[1] and "is 1.62× the paper's" in notes[1]
    assert "ρ_med lies below the paper's on 5 and ν_med / ρ_med on 2 of the 14 conditions" in notes[1]
    assert "The two levels differ on 12 of 14 conditions (lowest-error levels 70, 99)" in notes[2]
    assert "multiplies ν_med by 1.02 (median over those conditions; higher on 11 of 12)" in notes[2]
    assert "on 11 of 14 conditions at the paper's level and on 11 at the lowest-error level" in notes[2]
    assert notes[3].startswith("So the choice of t̄ does not explain the gap")
    table = page.nu_table(interps, ROBOTS).splitlines()
    assert len(table) == 2 + 14 and sum("**" in line for line in table) == 11
    assert "| UR5 | Plane | 60 | 0.97 / **2.42** | 0.441 / 0.567 | 2.20 / 4.26 | 99: 2.45 → 2.47 |" in table
    assert "| UR5 | Orientation | 50 | 0.62 / 1.44 | 0.356 / 0.420 | 1.74 / 3.43 | 70: 1.38 → 1.32 |" in table
    agreeing = copy.deepcopy(interps)
    for res in agreeing:
        for e in res["families"].values():
            e["nu_med"] = 0.8
            e["lowest_error"]["nu_med"] = e["lowest_error"]["at_table_t_bar"]["nu_med"] = 0.8
    first, *rest = page.nu_notes(agreeing, ROBOTS)  # no contradiction: one sentence that says so, then the test
    assert first == (
        "At the paper's t̄, ν_med stays within the paper's per-condition range (0.03–1.45) on every condition, and "
        "its median over them, 0.80, is within 2× of the paper's 0.82 (Section sec:interpolation)."
    )
    assert rest[0].startswith("Is the inversion level the cause?")
    assert page.nu_notes([None, None], ROBOTS) == [] and page.nu_table([None, None], ROBOTS) == ""


def test_set_aside_notes_and_undertrained_table(verdicts):
    ablations = page.results_of("cpu", ROBOTS, "size_ablation")
    notes = page.set_aside_notes(verdicts, ablations, ROBOTS, "cpu")
    assert len(notes) == 2 and notes[0].startswith("**Not testable at `cpu`.** 8 size-ablation verdicts")
    assert "orientation errors 0.49–0.98 of the median angle to a uniformly random rotation" in notes[0]
    assert notes[1].startswith("**Differences to explain.** On UR5 and Franka")
    table = page.undertrained_table(ablations, ROBOTS).splitlines()
    assert len(table) == 2 + 14
    assert "| UR5 | Orientation | 40,000 | – / – | 77.3 / 1.7 | 0.58 |" in table
    assert "| Franka | Line | 40,000 | 87.9 / 5.6 | – / – | – |" in table
    clean = [{**v, "status": ""} for v in verdicts]
    assert page.set_aside_notes(clean, [None, None], ROBOTS, "cpu") == []
    assert page.undertrained_table([None, None], ROBOTS) == ""


def _nu_row(t_bar: int, low_t: int, table_nu: float, low_nu: float, table_sep: float = 2.0, low_sep: float = 3.0):
    """One condition of ``nu_rows`` with its lowest-error comparison (the fields ``t_bar_test`` reads)."""
    return {
        "t_bar": t_bar,
        "lowest": {
            "t_bar": low_t,
            "nu": low_nu,
            "rho": low_nu / low_sep,
            "latent_distance": low_sep,
            "table_nu": table_nu,
            "table_rho": table_nu / table_sep,
            "table_latent_distance": table_sep,
        },
    }


def test_t_bar_test_follows_each_branch():
    from ikgeo.report.summary_evidence import t_bar_test

    assert "measured without the lowest-error comparison" in t_bar_test([{"t_bar": 60, "lowest": None}])[0]
    same = t_bar_test([_nu_row(60, 60, 1.0, 1.0)])
    assert same == [
        "On all 1 conditions the level of lowest decoded error is the paper's level itself, so the choice of t̄ "
        "cannot account for ν here."
    ]
    closes = t_bar_test([_nu_row(60, 99, 1.0, 2.0), _nu_row(70, 99, 1.2, 2.4)])  # inside at 60/70, above at 99
    assert "differ on 2 of 2 conditions (lowest-error levels 99)" in closes[0]
    assert (
        "multiplies ν_med by 2.00 (median over those conditions; higher on 2 of 2), the latent separation" in closes[0]
    )
    assert "‖x_b − x_a‖ by 1.50 and ρ_med by 1.33" in closes[0]
    assert "above 1.45 on 0 of 2 conditions at the paper's level and on 2 at the lowest-error level" in closes[0]
    assert closes[1].endswith("so the choice of t̄ accounts for the gap.")
    narrows = t_bar_test([_nu_row(60, 99, 1.6, 2.0), _nu_row(70, 99, 1.2, 2.4)])
    assert "narrows the gap but does not close it: 1 conditions stay above" in narrows[1]
    neither = t_bar_test([_nu_row(60, 99, 2.0, 1.9)])
    assert neither[1].startswith("So the choice of t̄ does not explain the gap") and "×1.50 between" in neither[1]
