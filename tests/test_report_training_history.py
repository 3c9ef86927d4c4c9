"""The training-history page's Markdown (ikgeo.report.training_history, ikgeo.report.width_probe), on the committed
cpu results files and on edited copies of them."""

import copy
import json
import shutil

import pytest

import ikgeo.report.training_history as th
import ikgeo.report.width_probe as wp
from ikgeo.paths import REPO, read_results

HISTORY = {robot: read_results("cpu", robot, "training_history") for robot in ("ur5", "panda")}
PROBE = read_results("cpu", "panda", "width_probe")


def history(robot):
    return copy.deepcopy(HISTORY[robot])


def probe():
    return copy.deepcopy(PROBE)


@pytest.fixture
def no_studies(monkeypatch):
    """Record the calls of the two studies instead of running them (each would take hours at cpu)."""
    calls = []
    monkeypatch.setattr(th, "run_history_study", lambda *a, **k: calls.append(("history", a, k)) or {"ran": True})
    return calls


# --- parameters and which results the page shows


def test_check_parameters_accepts_the_defaults_and_names_each_bad_one():
    th.check_parameters("ur5", "cpu", False, 0, {})
    with pytest.raises(ValueError, match="robot"):
        th.check_parameters("ur6", "cpu", False, 0, {})
    with pytest.raises(ValueError, match="preset"):
        th.check_parameters("ur5", "cpx", False, 0, {})
    with pytest.raises(ValueError, match="rerun must be True or False, got 'yes'"):
        th.check_parameters("ur5", "cpu", "yes", 0, {})
    with pytest.raises(ValueError, match="seed must be an integer ≥ 0, got -1"):
        th.check_parameters("ur5", "cpu", False, -1, {})
    with pytest.raises(ValueError, match="study_parameters must be a dict"):
        th.check_parameters("ur5", "cpu", False, 0, [("intrinsic_dim", {})])


def test_history_result_checks_its_parameters_before_reading(no_studies):
    """The page's one entry point validates: a bad value fails before any result is read or measured."""
    with pytest.raises(ValueError, match="rerun must be True or False"):
        th.history_result("ur5", "cpu", rerun="no", seed=0, study_parameters={})
    assert not no_studies


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_the_committed_history_is_the_current_runs(robot):
    assert not th.history_is_stale(history(robot), robot, "cpu", 0, {})
    assert th.history_is_stale(None, robot, "cpu", 0, {})
    assert th.history_is_stale(history(robot), robot, "cpu", 1, {})
    assert th.history_is_stale(history(robot), robot, "cpu", 0, {"intrinsic_dim": {"t": 25}})
    other = history(robot)
    other["params"]["sha256"][-1] = "0" * 64
    assert th.history_is_stale(other, robot, "cpu", 0, {})


def test_history_result_reads_the_kept_one_and_measures_a_stale_or_rerun_one(no_studies):
    assert th.history_result("ur5", "cpu", rerun=False, seed=0, study_parameters={}) == HISTORY["ur5"]
    assert not no_studies
    assert th.history_result("ur5", "cpu", rerun=True, seed=0, study_parameters={}) == {"ran": True}
    assert th.history_result("ur5", "cpu", rerun=False, seed=3, study_parameters={}) == {"ran": True}
    assert no_studies[-1] == ("history", ("ur5", "cpu"), {"seed": 3, "study_parameters": {}, "progress": False})


# --- checkpoints and claims


def test_checkpoints_table_has_one_row_per_checkpoint():
    rows = th.checkpoints_table(history("ur5")).splitlines()[2:]
    assert len(rows) == len(HISTORY["ur5"]["params"]["steps"]) == 7
    assert rows[0] == "| 60,000 | `337f416d23` | 1.5 h |"
    assert rows[-1] == "| 300,000 | working tree | 8.2 h |"
    h = history("ur5")
    h["params"]["wall_seconds"][0] = None
    assert th.checkpoints_table(h).splitlines()[2] == "| 60,000 | `337f416d23` | – |"


def test_trajectory_notes_only_for_a_single_checkpoint():
    assert th.trajectory_notes(history("ur5")) == []
    h = history("ur5")
    h["params"]["steps"] = [300_000]
    assert th.trajectory_notes(h) == [
        "Only one checkpoint of this run is in the history, so there is no trajectory to show."
    ]


def test_claims_table_marks_each_claim_at_each_checkpoint():
    table = th.claims_table(history("ur5")).splitlines()
    assert table[0] == "| claim | 60k | 100k | 160k | 200k | 240k | 280k | 300k |"
    assert len(table) - 2 == len(HISTORY["ur5"]["verdicts"][-1]) == 9
    assert table[2].startswith("| the median error of DDIM samples is within 2×") and table[2].endswith(
        "| 7/10 | **10/10** | **10/10** | **10/10** | **10/10** | **10/10** | **10/10** |"
    )
    assert table[-1].endswith("| **yes** | **yes** | **yes** | **yes** | **yes** | **yes** | **yes** |")
    h = history("ur5")
    h["verdicts"][0][-1]["holds"] = False  # the claim without a count misses at 60k
    del h["verdicts"][1][-1]  # … and is not tested at 100k
    assert th.claims_table(h).splitlines()[-1].endswith("| no | – | **yes** | **yes** | **yes** | **yes** | **yes** |")


def test_claims_holding_sentence():
    assert th.claims_holding_sentence(history("ur5")) == (
        "Claims holding on the UR5: 6 of 9 → 7 of 9 → 9 of 9 → 8 of 9 → 9 of 9 → 8 of 9 → 8 of 9 at steps 60,000, "
        "100,000, 160,000, 200,000, 240,000, 280,000, 300,000."
    )


# --- extrapolation


def test_nothing_to_extrapolate_for_the_ur5():
    assert th.extrapolation_outputs(history("ur5"), "cpu") == [
        "Every sample and interpolation error of the UR5 is within 2× of the paper's at step 300,000; there is "
        "nothing to extrapolate."
    ]


def test_extrapolation_table_has_one_row_per_error_above_the_factor():
    table, paragraph = th.extrapolation_outputs(history("panda"), "cpu")
    rows = table.splitlines()[2:]
    assert len(rows) == len(HISTORY["panda"]["extrapolation"]) == 2
    assert rows[0] == (
        "| interpolation | Plane + Orientation, orientation | 0.25° | 5.02× → 3.65× → 3.06× → 2.73× → "
        "2.64× → 2.33× | -0.46 | 419k (1.4× the steps so far) | ≈ 4 h more |"
    )
    assert rows[1].endswith("| 343k (1.1× the steps so far) | ≈ 2 h more |")
    assert paragraph == th.extrapolation_paragraph(history("panda"), "cpu")


def test_extrapolation_paragraph_of_the_committed_franka():
    text = th.extrapolation_paragraph(history("panda"), "cpu")
    assert text.startswith(
        "2 errors of the Franka are above 2× the paper's at step 300,000. Extrapolated, the last "
        "of them would come within 2× at about 419k steps, 1.4× the training so far, ≈ 4 h more "
        "on this machine at this size. "
    )
    assert "a whole cycle (20,000 steps like the last one, ≈ 44 min here). " in text
    assert "The cycles from step 280,000 on also drew a share 0.5 of each batch's noise levels from t < 30" in text
    assert "does not fall" not in text


def test_extrapolation_of_errors_that_do_not_fall_or_fall_too_slowly():
    h = history("panda")
    flat, slow = h["extrapolation"]
    flat.update(slope=0.1, steps_to_goal=None)
    slow.update(steps_to_goal=None)
    rows = th.extrapolation_table(h).splitlines()[2:]
    assert rows[0].endswith("| 0.10 | not falling | – |")
    assert rows[1].endswith("| -1.58 | beyond 1000× the steps so far | – |")
    text = th.extrapolation_paragraph(h, "cpu")
    assert "Extrapolated" not in text
    assert text.endswith(
        "The trend does not fall for Plane + Orientation orientation (interpolation), so more steps "
        "alone are not indicated there. "
    )


def test_extrapolation_of_one_error_without_training_times_or_restarts():
    h = history("panda")
    del h["extrapolation"][1]
    h["params"]["wall_seconds"][-1] = None
    assert th.extrapolation_table(h).splitlines()[2].endswith("| 419k (1.4× the steps so far) | – |")
    text = th.extrapolation_paragraph(h, "smoke")  # no restarts, no low_t
    assert text == (
        "1 error of the Franka is above 2× the paper's at step 300,000. Extrapolated, the last of them "
        "would come within 2× at about 419k steps, 1.4× the training so far. "
    )
    assert "whole cycle" not in th.extrapolation_paragraph(h, "cpu")  # no pace to time a cycle at


def test_low_t_is_named_only_when_the_trajectory_reaches_it():
    h = history("panda")
    h["params"]["steps"][-1] = 270_000  # before the low_t cycles of the cpu preset (from 280,000)
    assert "low_t" not in th.extrapolation_paragraph(h, "cpu")


# --- intrinsic dimension


def test_id_outputs_of_the_committed_runs():
    assert th.id_outputs(history("ur5")) == [
        "Score-SVD† at t = 15 equals n − k on every family of the UR5 at step 300,000; the figure shows from which "
        "checkpoint on.",
        "Every one of the ID study's 20 redraws of each estimate (the ID page's spread) is exact at step 300,000.",
    ]


def test_id_paragraph_names_a_family_that_misses():
    h = history("ur5")
    plane = h["intrinsic_dim"]["plane"]
    plane["score_svd_dagger"][-1] = plane["analytic_id"] + 1
    text = th.id_paragraph(h)
    assert text.startswith(
        "Score-SVD† at t = 15 misses the analytic dimension on the UR5 for Plane (n − k = 5; exact "
        "on " + " → ".join(str(x) for x in plane["exact_targets"]) + " of 15 targets, median "
    )
    assert "where it stalls, it is not." in text


def test_redraws_paragraph_names_a_family_at_the_margin_and_none_without_redraws():
    h = history("ur5")
    h["intrinsic_dim"]["se3"]["exact_draws"][-1] = 17
    (text,) = th.redraws_paragraphs(h)
    assert text.startswith("The ID study also redraws each estimate 20 times")
    assert "exact at the last step on SE(3) (" in text and "→ 17 of 20)" in text
    for e in h["intrinsic_dim"].values():
        e["spread_draws"] = 0
    assert th.redraws_paragraphs(h) == []
    assert len(th.id_outputs(h)) == 1


# --- the width probe


def test_the_committed_probe_is_fresh_and_read(no_studies):
    assert wp.probe_is_fresh(probe(), "panda", "cpu", 0, history("panda"))
    assert not wp.probe_is_fresh(probe(), "panda", "cpu", 1, history("panda"))
    assert not wp.probe_is_fresh(None, "panda", "cpu", 0, history("panda"))
    other = history("panda")
    other["params"]["study_parameters"] = {"intrinsic_dim": {"t": 25}}
    assert not wp.probe_is_fresh(probe(), "panda", "cpu", 0, other)
    assert wp.width_probe_result("panda", "cpu", history("panda"), seed=0) == PROBE
    assert wp.width_probe_result("ur5", "cpu", history("ur5"), seed=0) is None  # no UR5 probe
    assert not no_studies


def test_a_stale_probe_is_not_shown(no_studies):
    """A kept probe measured at another seed is not this page's (the probe script measures it again)."""
    assert wp.width_probe_result("panda", "cpu", history("panda"), seed=1) is None
    assert not no_studies


def test_an_unfinished_probe_is_not_shown(no_studies, tmp_path, monkeypatch):
    for name in ("panda-cpu", "panda-cpu-w384"):
        (tmp_path / name).mkdir()
        shutil.copy(REPO / "models" / name / "meta.json", tmp_path / name / "meta.json")
    meta_file = tmp_path / "panda-cpu-w384" / "meta.json"
    meta = json.loads(meta_file.read_text())
    meta["steps"] = 200_000
    meta_file.write_text(json.dumps(meta))
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path))
    assert wp.width_probe_result("panda", "cpu", history("panda"), seed=1) is None
    assert not no_studies


def test_absent_probe_notes():
    assert wp.absent_probe_notes(probe(), "panda", "cpu") == []
    assert wp.absent_probe_notes(None, "ur5", "cpu") == [
        "No finished wider network of the UR5 is measured at this preset; `python models/probes/width/probe.py --robot "
        "ur5 --preset cpu` trains and measures one (384 wide, 300,000 steps)."
    ]
    assert wp.absent_probe_notes(None, "ur5", "paper") == [
        "No finished wider network of the UR5 is measured at this preset (the paper preset has none)."
    ]


def test_probe_outputs_are_empty_without_a_probe():
    assert wp.probe_outputs(None) == []
    assert wp.probe_outputs(probe()) == [wp.probe_table(probe()), wp.probe_paragraph(probe())]


def test_probe_table_of_the_committed_franka():
    lines = wp.probe_table(probe()).splitlines()
    assert lines[0].startswith("| error | paper | 256 wide at 60k | 384 wide at 60k | 256 wide at 100k |")
    assert lines[0].endswith("| 256 wide at 300k | 384 wide at 300k |")
    rows = lines[2:]
    errors = [r for r in rows if r.startswith(("| samples:", "| interpolation:"))]
    assert len(errors) == 15  # the errors above 2× in some column, of the 20 the paper reports
    assert errors[0] == (
        "| samples: Orientation, orientation | 2.3° | **3.44×** | 1.72× | **2.16×** | 1.20× | 1.64× "
        "| 0.92× | 1.44× | 0.79× | 1.35× | 0.75× | 1.20× | 0.65× |"
    )
    assert [r.split(" | ")[0] for r in rows if "Score-SVD†" in r] == [
        "| Score-SVD†: Line + Orientation, exact targets",
        "| Score-SVD†: Line + Orientation, exact redraws",
        "| Score-SVD†: SE(3), exact targets",
        "| Score-SVD†: SE(3), exact redraws",
    ]
    assert rows[-1].startswith("| claims holding (summary page's tests) |  | ")
    assert len(rows) == 15 + 4 + 1


def test_probe_table_of_a_probe_short_of_the_runs_last_step():
    short = _truncated(probe(), 5)  # the probe's checkpoints up to 240k
    r = next(r for r in short["ratios"] if r["section"] == "samples" and r["family"] == "orientation")
    r["probe"][0] = None
    lines = wp.probe_table(short).splitlines()
    assert lines[0].endswith("| 256 wide at 240k | 384 wide at 240k | 256 wide at 300k |")  # the run's last
    assert lines[2] == (
        "| samples: Orientation, orientation | 2.3° | **3.44×** | – | **2.16×** | 1.20× | 1.64× | "
        "0.92× | 1.44× | 0.79× | 1.35× | 0.75× | 1.20× |"
    )


def _truncated(p, n):
    """A copy of a width probe's results with the probe's first ``n`` checkpoints only."""
    pp = p["params"]
    for key in ("probe_steps", "probe_compute", "probe_wall_seconds", "probe_commits", "probe_sha256"):
        pp[key] = pp[key][:n]
    for r in p["ratios"]:
        r["probe"] = r["probe"][:n]
    for e in p["intrinsic_dim"].values():
        for key in ("exact_targets", "score_svd_dagger", "exact_draws"):
            e[key]["probe"] = e[key]["probe"][:n]
    p["verdicts"]["probe"] = p["verdicts"]["probe"][:n]
    return p


def test_probe_paragraph_of_the_committed_franka():
    text = wp.probe_paragraph(probe())
    assert text.startswith(
        "The Franka's run above is this 384-wide network; the 256-wide run it replaced, 300,000 "
        "steps, is the narrower one here. The 384-wide network has 4.16M parameters against the "
        "256-wide run's 1.85M (2.2×) and trained for 300,000 steps in 11.1 h ("
    )
    assert (
        "At the same step it is below the 256-wide run on 15 of the 15 errors in the table at 60k and on 15 of 15 "
        "at 100k and on"
    ) in text
    assert (
        "it is below that run on 7 of 15 at 60k (249 × 10⁹ parameter-steps, between that run's 100k and 160k)" in text
    )
    assert text.endswith("On these errors width buys more per unit of work as well as per step. ")
    assert "Against the" not in text and "Score-SVD† counts" not in text


def test_probe_paragraph_of_a_probe_that_is_not_the_robots_run():
    other = probe()
    other["params"]["robot"] = "ur5"  # the UR5's run at cpu is its own network, not the probe's
    text = wp.probe_paragraph(other)
    assert text.startswith("The 384-wide network has 4.16M parameters")


def test_probe_paragraph_of_a_probe_short_of_the_runs_last_step():
    text = wp.probe_paragraph(_truncated(probe(), 2))  # the probe at 60k and 100k
    assert (
        "Against the 256-wide run's last checkpoint, 300,000 steps, the wider one at 100,000, with 75% of its "
        "training work, is below it on "
    ) in text
    assert (
        "On the Score-SVD† counts at 100k, the wider network has on Line + Orientation, 7 of 15 targets exact" in text
    )
    assert "(that run at 300k: 4)" in text


def test_probe_paragraph_says_when_width_does_not_pay_per_unit_of_work():
    worse = probe()
    for r in worse["ratios"]:
        r["probe"] = [None if x is None else 3 * x for x in r["probe"]]
    text = wp.probe_paragraph(worse)
    assert "At the same step it is below the 256-wide run on 0 of the " in text
    assert text.endswith("On these errors width buys more per step, but not per unit of work. ")
    assert wp._work_verdict(0.5).startswith("On these errors the two widths are about even per unit of work")


def test_between_names_one_checkpoint_at_the_runs_last_work():
    pp = PROBE["params"]
    assert wp._between(pp["base_compute"][-1], pp) == "300k"
    assert wp._between(pp["probe_compute"][0], pp) == "100k and 160k"
