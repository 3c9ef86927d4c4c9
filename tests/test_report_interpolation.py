"""The interpolation page's tables and sentences (ikgeo.report.interpolation), on the cpu results files and on
edited copies that take each prose branch.

The fixture reads each arm's ``interpolation.json``; a file without the lowest-error comparison
(``params.lowest_error``) gets the keys of the study's schema built onto a copy (the table's t̄ read off the
committed ID study by the paper's rule, the file's own lowest-error level as ``lowest_error``), so the tests run
on the study's schema either way."""

import copy

import pytest

from ikgeo.analysis.scorecard import error_ratios, interp_verdicts
from ikgeo.analysis.t_bar_rule import CLOSE, divergence_levels, table_levels
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.paths import read_results
from ikgeo.presets import get_preset
from ikgeo.reference import paper_reference, paper_values
from ikgeo.report import interpolation as page
from ikgeo.robots import ROBOTS, load_robot


def in_study_schema(r: dict, robot: str) -> dict:
    """``r`` itself when it has the lowest-error comparison; else a copy with the study's keys built onto it."""
    if "lowest_error" in r["params"]:
        return r
    r, id_res, n = copy.deepcopy(r), read_results("cpu", robot, "intrinsic_dim"), load_robot(robot).n
    levels, table = divergence_levels(id_res), table_levels(id_res, get_preset("cpu").diffusion.T)
    p = r["params"]
    p.update(t_bar="divergence", lowest_error=True, t_bar_levels=levels)
    p.update(id_checkpoint_step=id_res["params"]["checkpoint_step"], id_t=id_res["params"]["t"])
    for f, e in r["families"].items():
        lowest, sep = e["t_bar"], e["nu_med"] / e["rho_med"]
        e.update(t_bar=table[f], divergence=levels[f], latent_distance_med=sep)
        e["sweep"]["latent_distance"] = [sep * t / 99 for t in e["sweep"]["t_bar"]]
        e["example"]["q"] = [[[0.0] * n for _ in pair] for pair in e["example"]["ee_positions"]]
        low = {"lin": copy.deepcopy(e["lin"]), "rho_med": e["rho_med"], "nu_med": e["nu_med"]}
        low["latent_distance_med"] = sep
        # at the table's level: half the separation and ν (as ν = ‖x_b − x_a‖·ρ), or the same runs where the levels meet
        at_table = copy.deepcopy(low) if lowest == table[f] else low | {"nu_med": low["nu_med"] / 2}
        at_table["latent_distance_med"] = sep if lowest == table[f] else sep / 2
        e["lowest_error"] = {
            "t_bar": lowest,
            "selection_targets": p["sweep_targets"],
            "report_targets": p["targets"] - p["sweep_targets"],
            **copy.deepcopy(low),
            "at_table_t_bar": at_table,
        }
    return r


@pytest.fixture(scope="module", params=["ur5", "panda"])
def committed(request):
    """(robot, interpolation.json of the cpu run in the study's schema): read-only, tests edit copies."""
    return request.param, in_study_schema(read_results("cpu", request.param, "interpolation"), request.param)


def _rows(table: str) -> list[list[str]]:
    """The body rows of a Markdown table, split into cells."""
    lines = table.splitlines()
    assert lines[1].startswith("| --- |")
    return [[c.strip() for c in line.strip("|").split(" | ")] for line in lines[2:]]


def _header(table: str) -> list[str]:
    return [c.strip() for c in table.splitlines()[0].strip("|").split(" | ")]


def test_fixture_has_the_study_schema(committed):
    _, r = committed
    assert r["params"]["t_bar"] == "divergence" and r["params"]["t_bar_levels"]
    for f, e in r["families"].items():
        assert e["divergence"] == r["params"]["t_bar_levels"][f]
        assert e["t_bar"] == (e["divergence"] if e["divergence"] is not None else get_preset("cpu").diffusion.T - 1)
        assert {"t_bar", "report_targets", "lin", "nu_med", "latent_distance_med", "at_table_t_bar"} <= set(
            e["lowest_error"]
        )


def test_rule_sentence_under_the_paper_rule(committed):
    _, r = committed
    p = r["params"]
    text = page.rule_sentence(r)
    assert text.startswith(
        f"Each family's t̄ is the first level of the ID study's t sweep (checkpoint step {p['id_checkpoint_step']}), "
        f"at or above its canonical t = {p['id_t']}, whose Score-SVD† median lies {CLOSE:g} or more from n − k."
    )
    never = [f for f, e in r["families"].items() if e["divergence"] is None]
    assert ("uses T − 1" in text) == bool(never)
    edited = copy.deepcopy(r)
    edited["families"]["se3"]["divergence"] = None
    edited["families"]["se3"]["t_bar"] = 99
    assert "Where the estimate stays at n − k to the end of the sweep the table uses T − 1: " in page.rule_sentence(
        edited
    )
    assert page.rule_sentence(edited).endswith("SE(3) (t̄ = 99).")


def test_rule_sentence_for_a_fixed_level(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    edited["params"]["t_bar"] = 50
    assert page.rule_sentence(edited) == "t̄ is fixed at 50 for every family, so there is no rule to apply."


def test_t_bar_paragraphs_margins_of_the_lowest_error_level(committed):
    _, r = committed
    rule, table, ties = page.t_bar_paragraphs(r)
    assert rule == page.rule_sentence(r)
    assert _header(table) == ["constraint", "t̄ of the table", "lowest-error t̄", "runner-up", "runner-up's sweep median"]
    rows = _rows(table)
    assert [row[0] for row in rows] == [FAMILIES[f].label for f in FAMILY_NAMES]
    for row, f in zip(rows, FAMILY_NAMES):
        e = r["families"][f]
        medians = {int(k): v for k, v in e["sweep"]["all"].items()}
        best = e["lowest_error"]["t_bar"]
        runner = min((t for t in medians if t != best), key=medians.get)
        table_cell = f"{e['t_bar']} (T − 1)" if e["divergence"] is None else str(e["t_bar"])
        margin = f"+{100 * (medians[runner] / medians[best] - 1):.1f} %"
        assert row == [FAMILIES[f].label, table_cell, str(best), str(runner), margin]
    assert (
        ties.startswith("Within 2 %, i.e. ties: ")
        or ties == "Every lowest-error level beats its runner-up by 2 % or more."
    )


def test_t_bar_paragraphs_ties_and_no_ties(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    for e in edited["families"].values():  # every other level 50 % worse than the lowest-error one
        best = e["lowest_error"]["t_bar"]
        e["sweep"]["all"] = {k: v * (1 if int(k) == best else 1.5) for k, v in e["sweep"]["all"].items()}
    _, table, ties = page.t_bar_paragraphs(edited)
    assert all(float(row[4].strip("+ %")) >= 50 for row in _rows(table))
    assert ties == "Every lowest-error level beats its runner-up by 2 % or more."
    plane = edited["families"]["plane"]
    plane["lowest_error"]["t_bar"] = 70
    plane["sweep"]["all"] = {"50": 2.0, "70": 1.0, "99": 1.006}
    _, _, ties = page.t_bar_paragraphs(edited)
    assert ties == "Within 2 %, i.e. ties: Plane (70 over 99, +0.6 %)."


def test_t_bar_paragraphs_when_the_levels_coincide(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    line = edited["families"]["line"]
    line["t_bar"] = line["lowest_error"]["t_bar"] = 70
    line["divergence"] = 70
    line["sweep"]["all"] = {"50": 1.5, "70": 1.0, "99": 1.1}
    row = _rows(page.t_bar_paragraphs(edited)[1])[FAMILY_NAMES.index("line")]
    assert row == ["Line", "70", "70", "99", "+10.0 %"]


def _fixed_level(result: dict, level: int) -> dict:
    """A copy of ``result`` as the study writes it with one fixed t̄ for every family."""
    edited = copy.deepcopy(result)
    edited["params"]["t_bar"] = level
    for e in edited["families"].values():
        e.update(t_bar=level, divergence=None)
    return edited


def test_t_bar_paragraphs_for_a_fixed_level(committed):
    _, r = committed
    edited = _fixed_level(r, 50)
    rule, table, _ = page.t_bar_paragraphs(edited)
    assert rule == "t̄ is fixed at 50 for every family, so there is no rule to apply."
    assert {row[1] for row in _rows(table)} == {"50"}  # no T − 1 mark without the rule


def test_t_bar_paragraphs_without_lowest_error(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    for e in edited["families"].values():
        del e["lowest_error"]
    assert page.t_bar_paragraphs(edited) == [
        page.rule_sentence(edited),
        "This results file has no lowest-error comparison, so there is no margin to weigh.",
    ]


def _ci(x: dict | None) -> str:
    return "–" if x is None else f"{x['median']:.2f} [{x['ci_low']:.2f}, {x['ci_high']:.2f}]"


def test_levels_comparison_table_holds_both_levels_numbers(committed):
    _, r = committed
    table = page.levels_comparison_table(r)
    assert _header(table) == [
        "constraint", "targets", "t̄", "pos lin [mm]", "orn lin [°]", "ρ_med", "ν_med", "‖x_b − x_a‖ med"
    ]  # fmt: skip
    rows = _rows(table)
    assert [row[0] for row in rows] == [FAMILIES[f].label for f in FAMILY_NAMES]
    for row, f in zip(rows, FAMILY_NAMES):
        e = r["families"][f]
        low, tab = e["lowest_error"], e["lowest_error"]["at_table_t_bar"]
        assert row[1] == str(low["report_targets"]) and row[2] == f"{e['t_bar']} → {low['t_bar']}"
        for cell, metric in zip(row[3:5], ("pos_mm", "orn_deg")):
            pair = (tab["lin"][metric], low["lin"][metric])
            assert cell == ("–" if pair == (None, None) else f"{_ci(pair[0])} → {_ci(pair[1])}")
        assert row[6] == f"{tab['nu_med']:.2f} → {low['nu_med']:.2f}"
        assert row[7] == f"{tab['latent_distance_med']:.2f} → {low['latent_distance_med']:.2f}"
    assert rows[FAMILY_NAMES.index("orientation")][3] == "–"  # Orientation fixes no position


def test_levels_comparison_without_lowest_error(committed):
    _, r = committed
    edited = copy.deepcopy(r)
    for e in edited["families"].values():
        e.pop("lowest_error")
    assert page.levels_comparison_table(edited) == (
        "*This results file has no lowest-error comparison (the study ran with `lowest_error` off).*"
    )
    assert page.levels_comparison_sentence(edited) == ""


def _pair(t_bar: int, lowest: int, table: tuple, low: tuple) -> dict:
    """One family's entry: (ρ_med, ν_med, ‖x_b − x_a‖) at the table's level and at the lowest-error level."""

    def summary(rho, nu, sep):
        return {"lin": {"pos_mm": None, "orn_deg": None}, "rho_med": rho, "nu_med": nu, "latent_distance_med": sep}

    return {"t_bar": t_bar, "lowest_error": {"t_bar": lowest, "report_targets": 20, **summary(*low),
                                             "at_table_t_bar": summary(*table)}}  # fmt: skip


def test_levels_comparison_sentence_when_nu_follows_the_separation():
    lo, hi = paper_reference()["interpolation_statements"]["nu_range"]
    pooled = paper_reference()["interpolation_statements"]["nu_pooled_median"]
    result = {
        "families": {
            "plane": _pair(60, 99, (0.5, 1.0, 2.0), (0.5, 3.0, 6.0)),  # ν ×3 with the separation ×3
            "line": _pair(70, 70, (0.5, 1.2, 2.4), (0.5, 1.2, 2.4)),  # the levels coincide
            "position": _pair(60, 99, (0.5, 1.0, 2.0), (0.6, 2.0, 3.2)),  # ν ×2: separation ×1.6, ρ ×1.2
        }
    }
    assert page.levels_comparison_sentence(result) == (
        "The two levels coincide on Line: one measurement, shown twice. Where the two levels differ, ν_med is "
        "larger at the lowest-error level on 2 of 2 families (Plane and Position), and the median latent "
        "separation ‖x_b − x_a‖ is larger too on 2 of those. From the table's level to the lowest-error level "
        "ν_med changes by a median ×2.50, the separation by ×2.30 and ρ_med by ×1.10: since ν = ‖x_b − x_a‖·ρ, "
        "the change in ν follows the latent separation more than the decoder's sensitivity ρ. On these targets "
        f"ν_med lies in the paper's per-condition range {lo:g}–{hi:g} on 3 of 3 families at the table's level and "
        "on 1 of 3 at the lowest-error level; its median over the families is 1.00 at the table's level and 2.00 "
        f"at the lowest-error level (the paper's over both arms: {pooled:g}). Plane and Position lie outside it "
        "at the lowest-error level only."
    )


def test_levels_comparison_sentence_when_rho_carries_nu():
    result = {
        "families": {
            "plane": _pair(60, 99, (0.5, 1.0, 2.0), (0.25, 0.55, 2.2)),  # ν smaller, ρ halves
            "se3": _pair(99, 50, (0.01, 0.02, 2.0), (0.04, 0.08, 2.0)),  # ν ×4 from ρ alone
        }
    }
    text = page.levels_comparison_sentence(result)
    assert text.startswith(
        "Where the two levels differ, ν_med is larger at the lowest-error level on 1 of 2 families (SE(3)), and "
        "the median latent separation ‖x_b − x_a‖ is larger too on 0 of those."
    )
    assert "the change in ν follows the decoder's sensitivity ρ more than the latent separation." in text
    assert "coincide" not in text and "only" not in text  # both ν_med inside the paper's range at both levels
    result["families"]["plane"] = _pair(60, 99, (0.5, 2.0, 4.0), (0.5, 2.2, 4.4))  # outside at both levels
    assert page.levels_comparison_sentence(result).endswith(
        "Plane lies outside the range at both levels, so there the choice of level does not explain ν_med outside "
        "the paper's range."
    )


def test_levels_comparison_sentence_on_the_file(committed):
    _, r = committed
    text = page.levels_comparison_sentence(r)
    n = len(r["families"])
    assert "at the table's level and on " in text and f" of {n} at the lowest-error level;" in text
    same = [f for f, e in r["families"].items() if e["lowest_error"]["t_bar"] == e["t_bar"]]
    assert text.startswith("The two levels coincide on ") == bool(same)


def test_accuracy_table_has_a_row_per_family_with_the_files_values(committed):
    robot, r = committed
    table = page.accuracy_table(r, robot)
    assert _header(table)[:2] == ["constraint", "t̄ (ID departs)"]
    rows = _rows(table)
    assert [row[0] for row in rows] == [FAMILIES[f].label for f in FAMILY_NAMES]
    ref = paper_values("interpolation_errors", robot)
    for row, fam in zip(rows, FAMILY_NAMES):
        e = r["families"][fam]
        assert row[1] == (f"{e['t_bar']} (T − 1)" if e["divergence"] is None else str(e["t_bar"]))
        lin = e["lin"]["pos_mm"] or e["lin"]["orn_deg"]
        assert f" / {lin['median']:.2f} [{lin['ci_low']:.2f}, {lin['ci_high']:.2f}] (×" in " ".join(row)
    assert rows[3][2:4] == ["–", "–"]  # Orientation fixes no position
    plane, paper = r["families"]["plane"]["lin"]["pos_mm"], ref["plane"]["lin"]["pos_mm"][0]
    assert rows[0][2] == (
        f"{paper:g} / {plane['median']:.2f} [{plane['ci_low']:.2f}, {plane['ci_high']:.2f}] "
        f"(×{plane['median'] / paper:.2f})"
    )


def test_accuracy_table_for_a_fixed_level(committed):
    robot, r = committed
    edited = _fixed_level(r, 50)
    table = page.accuracy_table(edited, robot)
    assert _header(table)[1] == "t̄ (fixed)" and {row[1] for row in _rows(table)} == {"50"}


def test_accuracy_sentence_both_ways(committed):
    robot, r = committed
    edited, ref = copy.deepcopy(r), paper_values("interpolation_errors", robot)
    total = len(error_ratios("interpolation", r, robot))
    for fam, e in edited["families"].items():  # 1.2× the paper's, Line position 1.9×, Plane position 0.4×
        for path in ("lin", "sph"):
            for metric, paper in ref[fam][path].items():
                factor = {("line", "pos_mm"): 1.9, ("plane", "pos_mm"): 0.4}.get((fam, metric), 1.2)
                e[path][metric]["median"] = factor * paper[0]
    assert page.accuracy_sentence(edited, robot) == (
        f"**{total} of {total}** straight-line medians are at most 2× the paper's; the largest ratio is 1.9× "
        "(Line, position). More than 2× below the paper, i.e. smaller errors than it reports: Plane position "
        "(2.5× lower)."
    )
    for fam, e in edited["families"].items():  # every error 5× the paper's: none below, all above
        for path in ("lin", "sph"):
            for metric, paper in ref[fam][path].items():
                e[path][metric]["median"] = 5 * paper[0]
    text = page.accuracy_sentence(edited, robot)
    assert text.startswith(
        f"**0 of {total}** straight-line medians are at most 2× the paper's; the largest ratio is 5.0×"
    )
    assert "More than 2× below" not in text
    v = interp_verdicts(r, robot)[0]
    assert page.accuracy_sentence(r, robot).startswith(f"**{v['passed']} of {v['total']}** straight-line medians")


def test_accuracy_sentence_without_paper_errors(committed):
    robot, r = committed
    edited = copy.deepcopy(r)
    for e in edited["families"].values():
        e["lin"] = e["sph"] = {"pos_mm": None, "orn_deg": None}
    assert page.accuracy_sentence(edited, robot) == (
        f"The paper reports no interpolation errors for the {ROBOTS[robot].label}."
    )
    assert all(row[2:] == ["–"] * 4 for row in _rows(page.accuracy_table(edited, robot)))


def test_sensitivity_table_has_a_row_per_family_with_the_files_values(committed):
    robot, r = committed
    rows = _rows(page.sensitivity_table(r, robot))
    assert [row[0] for row in rows] == [FAMILIES[f].label for f in FAMILY_NAMES]
    ref = paper_values("interpolation_sensitivity", robot)
    for row, fam in zip(rows, FAMILY_NAMES):
        e = r["families"][fam]
        assert f" / {e['rho_med']:.3f} (" in row[1] and row[5] == f"{e['tau_rand']:.3f}"
        assert row[2] == f"{ref[fam]['nu_med']:g} / {e['nu_med']:.2f} ({e['nu_med'] - ref[fam]['nu_med']:+.2f})"
    if robot == "ur5":  # SE(3) of a 6-joint arm is discrete: no tangent space
        assert rows[-1][3:] == ["0 / –", "0 / –", "0.000", "–"]


def test_tangent_sentence_both_ways(committed):
    robot, r = committed
    text = page.tangent_sentence(r, robot)
    tangent = [e for e in r["families"].values() if e["analytic_id"] > 0]
    n, above = len(tangent), sum(e["tau_med"] > e["tau_rand"] for e in tangent)
    head = f"τ_med exceeds τ_rand on **{above} of {n}** families with a tangent space."
    if robot == "ur5":  # SE(3) of a 6-joint arm is discrete
        fams = r["families"]
        gap = min(e["rho_med"] for f, e in fams.items() if f != "se3") / fams["se3"]["rho_med"]
        assert text == (
            f"{head} Under the discrete condition ρ_med is {gap:.1f}× below the smallest ρ_med of the other "
            "families (the paper's Table tab:sensitivity gives ×30.4; the verdict's 10× is this project's "
            "threshold, the paper states none)."
        )
    else:
        assert text == head
    edited = copy.deepcopy(r)
    for e in edited["families"].values():
        if e["analytic_id"] > 0:
            e["tau_med"] = e["tau_rand"] + 0.01
    edited["families"]["plane"]["tau_med"] = 0.0
    assert page.tangent_sentence(edited, robot).startswith(f"τ_med exceeds τ_rand on **{n - 1} of {n}** families")
    edited["families"]["se3"]["analytic_id"] = 0  # a discrete condition on either arm
    edited["families"]["se3"]["rho_med"] = edited["families"]["plane"]["rho_med"] / 40
    assert "Under the discrete condition ρ_med is " in page.tangent_sentence(edited, robot)


def test_missing_id_results_note(tmp_path, monkeypatch):
    assert page.missing_id_results("cpu", "ur5") == []  # the committed file exists
    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path))
    (note,) = page.missing_id_results("cpu", "ur5")
    assert (
        note
        == f"*Run the intrinsic-dimension section first: `{tmp_path / 'cpu' / 'ur5' / 'intrinsic_dim.json'}` is missing.*"
    )


def test_claims_table(committed):
    robot, r = committed
    rows = _rows(page.claims_table(r, robot))
    assert len(rows) == (3 if robot == "ur5" else 2)  # the UR5 adds its discrete SE(3) claim
    n = sum(e["analytic_id"] > 0 for e in r["families"].values())
    assert rows[1][1].startswith("holds (") or rows[1][1].startswith("**misses** (")
    assert rows[1][1].endswith(f" of {n})")
