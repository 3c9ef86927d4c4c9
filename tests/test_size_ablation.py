"""Size ablation at the smoke preset: cells run, are cached and skipped, and collect into the results file."""

import json

import pytest
from conftest import smoke_environment

from ikgeo.analysis import size_ablation as sa
from ikgeo.presets import ABLATIONS


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    mp = smoke_environment(tmp_path_factory.mktemp("abl"), [])
    yield
    mp.undo()


def test_cells_run_once_then_are_skipped(env):
    todo = sa.cells(["ur5"], "smoke", ["plane", "se3"])
    assert len(todo) == 2 * len(ABLATIONS["smoke"].sizes)
    assert todo[0].size == max(ABLATIONS["smoke"].sizes)  # largest first
    first = sa.run_sweep(todo, jobs=1, progress=False)
    assert [r["size"] for r in first] == [c.size for c in todo]
    for r in first:
        assert r["pos_mm"] > 0 and r["samples"] == r["targets"] * ABLATIONS["smoke"].samples_per_target
    assert first[0]["orn_deg"] is None and first[-1]["orn_deg"] > 0  # plane fixes no orientation, se3 does
    done = sa.cell_dir(todo[0]) / "result.json"
    stamp = done.stat().st_mtime_ns
    again = sa.run_sweep(todo, jobs=1, progress=False)
    assert again == first and done.stat().st_mtime_ns == stamp
    assert not (sa.cell_dir(todo[0]) / "resume.pt").exists()


def test_a_cell_reports_all_its_training_time(env, monkeypatch):
    """wall_s is the training time ``meta.json`` records (summed over the parts of a resumed cell, here stood in
    for by an earlier part of 1,000 s) plus the evaluation, not only the time of the last process."""
    real = sa.train

    def resumed(*args, **kwargs):
        out = real(*args, **kwargs)
        meta = kwargs["out_dir"] / "meta.json"
        meta.write_text(json.dumps({**json.loads(meta.read_text()), "wall_seconds": 1000.0}))
        return out

    monkeypatch.setattr(sa, "train", resumed)
    result = sa.run_cell(sa.Cell("ur5", "line", min(ABLATIONS["smoke"].sizes), "smoke"))
    assert 1000.0 <= result["wall_s"] < 1000.0 + 600


def test_collect_needs_every_cell_and_names_the_command(env):
    with pytest.raises(FileNotFoundError, match="python -m ikgeo ablation --preset smoke --robot panda"):
        sa.collect("panda", "smoke")


def test_collect_writes_results(env):
    sa.run_sweep(sa.cells(["ur5"], "smoke"), jobs=2, progress=False)
    res = sa.collect("ur5", "smoke")
    fam = res["families"]["line+orientation"]
    assert fam["sizes"] == sorted(ABLATIONS["smoke"].sizes) and fam["k"] == 4 and fam["analytic_id"] == 2
    assert len(fam["pos_mm"]) == len(fam["orn_deg"]) == len(fam["sizes"])
    from ikgeo.paths import results_dir

    assert json.loads((results_dir("smoke", "ur5") / "size_ablation.json").read_text()) == res


def test_bad_input_is_named(env):
    with pytest.raises(ValueError, match="robot"):
        sa.cells(["kuka"], "smoke")
    with pytest.raises(ValueError, match="sizes"):
        sa.cells(["ur5"], "smoke", sizes=[0])
    with pytest.raises(ValueError, match="executor"):
        sa.run_sweep([], executor="pbs")
    with pytest.raises(ValueError, match="exceeds"):
        sa.run_cell(sa.Cell("ur5", "plane", 10**7, "smoke"))


def test_slurm_executor_path_runs_through_submitit(env, tmp_path):
    """``--executor slurm`` submits one submitit job per cell; where no Slurm is installed submitit's
    AutoExecutor runs the same jobs as local processes, so the code path is exercised end to end."""
    pytest.importorskip("submitit")
    todo = sa.cells(["ur5"], "smoke", ["position"], sizes=[20])
    res = sa.run_sweep(
        todo, executor="slurm", progress=False, slurm_folder=tmp_path / "logs", slurm_params={"timeout_min": 10}
    )
    assert [r["size"] for r in res] == [20] and res[0]["pos_mm"] > 0
    assert (sa.cell_dir(todo[0]) / "result.json").exists()


def test_section_results_checks_every_parameter_first():
    with pytest.raises(ValueError, match="robot must be one of"):
        sa.section_results("kuka", "cpu")
    with pytest.raises(ValueError, match="preset"):
        sa.section_results("ur5", "huge")
    with pytest.raises(ValueError, match="rerun must be True or False, got 'yes'"):
        sa.section_results("ur5", "cpu", rerun="yes")
    for jobs in (0, True, 1.5):  # checked even where the committed file is read and nothing runs
        with pytest.raises(ValueError, match="jobs must be a positive integer"):
            sa.section_results("ur5", "cpu", jobs=jobs)


def test_section_results_read_the_stored_file_as_it_is(monkeypatch):
    from ikgeo.paths import REPO

    monkeypatch.setenv("IKGEO_RESULTS", str(REPO / "results"))
    path = REPO / "results" / "cpu" / "panda" / "size_ablation.json"
    before = path.read_bytes()
    assert sa.section_results("panda", "cpu") == json.loads(before)
    assert path.read_bytes() == before


def test_section_results_run_and_collect_the_missing_cells(env):
    from ikgeo.paths import results_dir

    path = results_dir("smoke", "ur5") / "size_ablation.json"
    path.unlink(missing_ok=True)
    res = sa.section_results("ur5", "smoke", jobs=1)  # no file: the sweep runs (cached cells are read back)
    assert json.loads(path.read_text()) == res and res["params"]["preset"] == "smoke"
    path.write_text(json.dumps({"params": {}, "families": {}}))
    assert sa.section_results("ur5", "smoke") == {"params": {}, "families": {}}  # a stored file is read, not rerun
    assert sa.section_results("ur5", "smoke", rerun=True, jobs=1) == res  # rerun collects again
