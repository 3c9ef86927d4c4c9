"""Every notebook source executes at the smoke preset through papermill (fresh smoke models)."""

import json

import nbformat
import pytest
from conftest import smoke_environment

from ikgeo import book

# small papermill parameters per section, so each smoke page runs in seconds
SMOKE_PARAMETERS = {
    "dataset": {"rank_samples": 3, "flange_samples": 500},
    "diffusion": {"train_targets": 2, "samples_per_target": 2},
    "intrinsic_dimension": {"baseline_samples": 20, "t": 10, "K": 30, "spread_draws": 5},
    "interpolation": {"targets": 2, "n_alpha": 3, "sweep_targets": 1},
    "size_ablation": {"jobs": 1},
    "training_history": {
        "study_parameters": {
            "intrinsic_dim": {"baseline_samples": 20, "t_sweep": [5, 15], "K_sweep": [10, 30]},
            "interpolation": {"targets": 2, "n_alpha": 3, "t_bar_grid": [5, 10]},
        }
    },
}


@pytest.fixture(scope="module")
def smoke_env(tmp_path_factory):
    root = tmp_path_factory.mktemp("nb")
    mp = smoke_environment(root, ["ur5", "panda"])
    yield root
    mp.undo()


@pytest.mark.parametrize("section", list(book.SECTIONS))
def test_notebook_executes_at_smoke(smoke_env, section):
    params = SMOKE_PARAMETERS[section]
    id_file = smoke_env / "results" / "smoke" / "ur5" / "intrinsic_dim.json"
    if section == "interpolation" and not id_file.exists():  # its Figure 2 reads the ID results (when run alone)
        book.execute(
            ["intrinsic_dimension"],
            ["ur5"],
            "smoke",
            parameters=SMOKE_PARAMETERS["intrinsic_dimension"],
            out_dir=smoke_env / "book",
            progress=False,
        )
    paths = book.execute([section], ["ur5"], "smoke", parameters=params, out_dir=smoke_env / "book", progress=False)
    nb = nbformat.read(paths[0], as_version=4)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.get("output_type") == "error"]
    assert not errors
    assert nb.cells[0].source.startswith("# ") and "UR5" in nb.cells[0].source.splitlines()[0]
    if section == "intrinsic_dimension":
        res = json.loads((smoke_env / "results" / "smoke" / "ur5" / "intrinsic_dim.json").read_text())
        assert res["params"]["t"] == 10 and res["params"]["K"] == 30  # the papermill parameters reached the run
        shown = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
        assert "t = 10" in shown.source and "K = 30" in shown.source  # … and the page shows them
        injected = next(c for c in nb.cells if "injected-parameters" in c.metadata.get("tags", []))
        assert "remove-cell" in injected.metadata["tags"]
        assert set(res["families"]["plane"]) >= {
            "analytic_id",
            "score_svd",
            "score_svd_dagger",
            "mle_nn2",
            "mle_nn10",
            "pca90",
            "pca99",
            "twonn",
            "exact_fraction",
            "score_anatomy",
            "seed_spread",
        }
        anatomy = res["families"]["plane"]["score_anatomy"]
        assert len(anatomy["constraint_rows"]) == 1 and len(anatomy["tangent"]) == 5  # UR5 plane: k = 1, n − k = 5
    pngs = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert (
        pngs
        == {
            "dataset": 1,
            "diffusion": 2,
            "intrinsic_dimension": 6,
            "interpolation": 5,
            "size_ablation": 1,
            "training_history": 1,
        }[section]
    )
    if section == "diffusion":
        res = json.loads((smoke_env / "results" / "smoke" / "ur5" / "diffusion.json").read_text())
        assert res["params"]["samples_per_target"] == 2 and res["params"]["train_targets"] == 2
        assert set(res["families"]["se3"]) >= {"k", "heldout", "train", "exact_start", "renoised"}
        assert set(res["families"]["se3"]["heldout"]["orn_deg"]) == {"median", "ci_low", "ci_high", "mean", "p90"}
        assert list(res["families"]["se3"]["exact_start"]["rows"]) == [
            "p_x",
            "p_y",
            "p_z",
            "rot x*",
            "rot y*",
            "rot z*",
        ]
    if section == "dataset":
        res = json.loads((smoke_env / "results" / "smoke" / "ur5" / "dataset.json").read_text())
        assert res["workspace"] == {"r_min": 0.20, "r_max": 0.70, "z_min": -0.10, "z_max": 0.80}
        for name, e in res["families"].items():
            assert e["rank_id"] == e["analytic_id"], name  # the data's rank Dh_c agrees with n − k
            for split in ("train", "eval"):
                assert e[split]["max_pos_mm"] is None or e[split]["max_pos_mm"] < 1e-6, (name, split)
                assert e[split]["max_orn_deg"] is None or e[split]["max_orn_deg"] < 1e-6, (name, split)
        text = "".join(c.source for c in nb.cells if c.cell_type == "code")
        assert "rank_samples = 3" in text
    if section == "size_ablation":
        res = json.loads((smoke_env / "results" / "smoke" / "ur5" / "size_ablation.json").read_text())
        assert set(res["families"]["se3"]) >= {"sizes", "pos_mm", "orn_deg", "joint", "k", "analytic_id"}
    if section == "training_history":
        res = json.loads((smoke_env / "results" / "smoke" / "ur5" / "training_history.json").read_text())
        assert res["params"]["steps"] == [40] and res["params"]["commits"] == [None]  # no git: the current one
        assert res["params"]["study_parameters"]["interpolation"]["t_bar_grid"] == [5, 10]
    if section == "interpolation":
        res = json.loads((smoke_env / "results" / "smoke" / "ur5" / "interpolation.json").read_text())
        assert res["params"]["n_alpha"] == 3 and res["params"]["targets"] == 2
        e = res["families"]["position"]
        assert set(e) >= {"t_bar", "lin", "sph", "rho_med", "nu_med", "tau_med", "tau_p5", "tau_rand", "delta_rel"}


def test_summary_page_reads_the_sections_results(smoke_env):
    """From the smoke results files of the pages above (same module environment; run here when this test runs
    alone)."""
    needs = {"intrinsic_dimension": "intrinsic_dim.json", "interpolation": "interpolation.json"}
    for section, name in needs.items():
        if not (smoke_env / "results" / "smoke" / "ur5" / name).exists():
            book.execute(
                [section],
                ["ur5"],
                "smoke",
                parameters=SMOKE_PARAMETERS[section],
                out_dir=smoke_env / "book",
                progress=False,
            )
    paths = book.execute(["summary"], ["ur5"], "smoke", out_dir=smoke_env / "book", progress=False)
    assert paths == [smoke_env / "book" / "summary.ipynb"]
    nb = nbformat.read(paths[0], as_version=4)
    assert not [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.get("output_type") == "error"]
    assert nb.cells[0].source.startswith("# What reproduces")  # no robot appended: one page for all arms
    res = json.loads((smoke_env / "results" / "smoke" / "summary.json").read_text())
    assert res["robots"] == ["ur5"] and {v["section"] for v in res["verdicts"]} == {
        "intrinsic_dim",
        "interpolation",
        "samples",
        "size_ablation",
    }
    pngs = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert pngs == 3  # the two tests at a glance (Figure 1's stand-in), the error ratios, Figure 2 (here one arm)


def test_bad_parameter_fails_in_first_cell(smoke_env):
    import papermill as pm

    with pytest.raises(pm.PapermillExecutionError, match="t must be an integer in 1…99"):
        book.execute(
            ["intrinsic_dimension"], ["ur5"], "smoke", parameters={"t": 0}, out_dir=smoke_env / "bad", progress=False
        )


def test_unknown_section():
    with pytest.raises(ValueError, match="section must be one of"):
        book.execute(["interpolation_typo"], ["ur5"], "smoke")


def test_parallel_execution_reports_a_notebook_error(smoke_env):
    """Two notebooks at once (one kernel per process): a failing one raises its own error, and no page is left."""
    import papermill as pm

    with pytest.raises(pm.PapermillExecutionError, match="t must be an integer in 1…99"):
        book.execute(
            ["intrinsic_dimension"],
            ["ur5", "panda"],
            "smoke",
            parameters={"t": 0},
            out_dir=smoke_env / "bad2",
            progress=False,
            jobs=2,
        )
    assert not list((smoke_env / "bad2").glob("*.ipynb"))
    with pytest.raises(ValueError, match="jobs must be a positive integer"):
        book.execute(["intrinsic_dimension"], ["ur5"], "smoke", jobs=0)


def test_pages_that_read_other_pages_run_after_them(tmp_path, monkeypatch, capsys):
    """A page starts only after the pages it reads (interpolation: the ID page; training_history: the ID and
    interpolation pages' results of the newest checkpoint), whatever order the sections are named in, and the
    summary last; each page is reported with its wall time."""
    order = []

    def record(section, robot, *args):
        order.append((section, robot))
        return tmp_path / f"{section}_{robot}.ipynb", 61.0

    monkeypatch.setattr(book, "_execute_one", record)
    paths = book.execute(
        ["summary", "training_history", "interpolation", "intrinsic_dimension"],
        ["ur5"],
        "smoke",
        out_dir=tmp_path,
        progress=True,
        jobs=1,
    )
    assert "executed interpolation_ur5.ipynb in 1 min 01 s" in capsys.readouterr().out
    assert order == [
        ("intrinsic_dimension", "ur5"),
        ("interpolation", "ur5"),
        ("training_history", "ur5"),
        ("summary", None),
    ]
    assert [p.name for p in paths] == [
        "training_history_ur5.ipynb",
        "interpolation_ur5.ipynb",
        "intrinsic_dimension_ur5.ipynb",
        "summary_None.ipynb",
    ]  # as named


def test_long_pages_start_first(tmp_path, monkeypatch):
    """Pages start in the order of their expected run time, the wider network's first within a section, so two
    kernels share the long pages instead of one kernel getting all of one arm's, each once the pages it reads are
    done (an interpolation page after the same arm's ID page)."""
    order = []
    monkeypatch.setattr(book, "_execute_one", lambda s, r, *a: order.append((s, r)) or (tmp_path / f"{s}_{r}", 0.0))
    book.execute(
        ["dataset", "diffusion", "intrinsic_dimension", "interpolation"],
        ["ur5", "panda"],
        "cpu",
        out_dir=tmp_path,
        progress=False,
        jobs=1,
    )
    assert order == [
        ("intrinsic_dimension", "panda"),
        ("interpolation", "panda"),
        ("intrinsic_dimension", "ur5"),
        ("interpolation", "ur5"),
        ("diffusion", "panda"),
        ("diffusion", "ur5"),
        ("dataset", "panda"),
        ("dataset", "ur5"),
    ]


def test_executed_pages_get_positional_cell_ids(tmp_path):
    """Two executions of a page write the same cell ids (jupytext's are random), so the committed pages' diffs
    show only what changed."""
    import nbformat

    def page(path):
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# Title"), nbformat.v4.new_code_cell("1")])
        nbformat.write(nb, path)
        book._sanitize(path, None)
        return path.read_bytes()

    first, second = page(tmp_path / "a.ipynb"), page(tmp_path / "b.ipynb")
    assert first == second
    assert [c.id for c in nbformat.read(tmp_path / "a.ipynb", as_version=4).cells] == ["cell-000", "cell-001"]
