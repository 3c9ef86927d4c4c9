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
    res = sa.run_sweep(todo, executor="slurm", progress=False, slurm_folder=tmp_path / "logs",
                       slurm_params={"timeout_min": 10})
    assert [r["size"] for r in res] == [20] and res[0]["pos_mm"] > 0
    assert (sa.cell_dir(todo[0]) / "result.json").exists()
