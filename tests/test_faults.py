"""Fault injection at the `smoke` preset: processes killed with SIGKILL at chosen and at seeded-random points
(a dataset build, a training run, a size-ablation cell), two processes writing at once, and damaged kept files.
After each fault a rerun must end with exactly what an uninterrupted run writes, and no file at its final name
may ever hold anything else.

The killed processes run ``DRIVER`` in a subprocess; it patches one function of the package so that the process
kills itself at that point (before a checkpoint write, between a temporary's write and its rename, at the k-th
training step, …), which makes every kill point exact and repeatable."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest
import torch

from ikgeo import data
from ikgeo.analysis import kept_results as kr
from ikgeo.analysis import size_ablation as sa
from ikgeo.paths import REPO, SEAL, atomic_write, read_sealed_json, write_sealed_json

# the points at which the driver kills its process: "<what>:<n>" kills at the n-th call of <what>
#   save:n     ikgeo.diffusion.train._atomic_torch_save (every checkpoint step writes resume.pt, then ema.pt)
#   replace:s  os.replace onto a path ending in s: atomic_write has written the temporary in full, not renamed it
#   step:n     the training sampler, i.e. inside the n-th optimisation step of this process
#   solve:n    the dataset build's n-th IK solve of a chunk of queries
#   json:n     ikgeo.data.write_json (the dataset's manifest, written after its arrays)
DRIVER = textwrap.dedent(
    """
    import json, os, signal, sys
    import ikgeo.data

    job = json.loads(sys.argv[1])
    if job["do"] != "build":  # torch only where it is needed: a dataset build starts in a fraction of the time
        import torch
        torch.set_num_threads(1)
        import ikgeo.diffusion.train as tr
        from ikgeo.analysis import size_ablation as sa

    def killing(fn, n, when=lambda *a: True):
        calls = [0]
        def wrapper(*a, **k):
            calls[0] += when(*a)
            if calls[0] == n:
                os.kill(os.getpid(), signal.SIGKILL)
            return fn(*a, **k)
        return wrapper

    if job.get("kill"):
        what, n = job["kill"].split(":")
        if what == "replace":
            os.replace = killing(os.replace, 1, lambda src, dst: str(dst).endswith(n))
        n = int(n) if n.isdigit() else n
        if what == "save":
            tr._atomic_torch_save = killing(tr._atomic_torch_save, n)
        elif what == "step":
            tr.StratifiedSampler.__call__ = killing(tr.StratifiedSampler.__call__, n)
        elif what == "solve":
            ikgeo.data._solve = killing(ikgeo.data._solve, n)
        elif what == "json":
            ikgeo.data.write_json = killing(ikgeo.data.write_json, n)
    if job["do"] == "build":
        ikgeo.data.build(job["robot"], "smoke", job["split"], progress=False)
    elif job["do"] == "train":
        tr.train(job["robot"], "smoke", device="cpu", progress=False, out_dir=job.get("out"), resume=job["resume"])
    elif job["do"] == "cells":
        for cell in job["cells"]:
            sa.run_cell(sa.Cell(*cell), threads=1)
    """
)
SEED = 20261220  # the seeded "random" kill points


def _env(root) -> dict:
    return {
        **os.environ,
        "IKGEO_MODELS": str(root / "models"),
        "IKGEO_CACHE": str(root / "cache"),
        "IKGEO_RESULTS": str(root / "results"),
        "OMP_NUM_THREADS": "1",
        "PYTHONWARNINGS": "default::UserWarning",  # the warnings a user sees (resume's, a damaged cache's)
    }


def _start(root, **job) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, json.dumps(job)],
        cwd=REPO,
        env=_env(root),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _run(root, expect_killed: bool, **job) -> str:
    """Run the driver on ``job``; returns its standard error."""
    proc = _start(root, **job)
    out, err = proc.communicate(timeout=300)
    if expect_killed:
        assert proc.returncode == -signal.SIGKILL, f"{job} was not killed (exit {proc.returncode}): {err[-2000:]}"
    else:
        assert proc.returncode == 0, f"{job} failed: {err[-3000:]}"
    return err


def _temporaries(folder) -> list[str]:
    return sorted(p.name for p in folder.rglob(".*.tmp"))


def _files(folder, names) -> dict[str, bytes]:
    return {n: (folder / n).read_bytes() for n in names if (folder / n).exists()}


# --------------------------------------------------------------------------- dataset builds


def _dataset_files(root, robot="ur5", split="train") -> dict[str, bytes]:
    folder = root / "cache" / "datasets"
    return {p.name: p.read_bytes() for p in sorted(folder.glob(f"{robot}-{split}-*")) if not p.name.startswith(".")}


@pytest.fixture(scope="module")
def reference_dataset(tmp_path_factory):
    """An uninterrupted build of the smoke training set in a fresh cache, and its number of IK solves."""
    root = tmp_path_factory.mktemp("ref-data")
    calls = []
    solve = data._solve
    mp = pytest.MonkeyPatch()
    mp.setenv("IKGEO_CACHE", str(root / "cache"))
    mp.setattr(data, "_solve", lambda *a, **k: calls.append(1) or solve(*a, **k))
    data.build("ur5", "smoke", "train", progress=False)
    mp.undo()
    files = _dataset_files(root)
    assert sorted(n.rsplit(".", 1)[1] for n in files) == ["json", "npz"]
    return files, len(calls)


def test_killed_dataset_build_leaves_no_partial_file_and_rebuilds_identically(reference_dataset, tmp_path):
    files, solves = reference_dataset
    rng = np.random.default_rng(SEED)
    kills = [f"solve:{rng.integers(1, solves + 1)}", "replace:.npz", "json:1", "replace:.json"]
    for i, kill in enumerate(kills):
        root = tmp_path / f"kill{i}"
        _run(root, True, do="build", robot="ur5", split="train", kill=kill)
        # whatever reached its final name is complete: the arrays or the manifest as the uninterrupted build wrote
        for name, content in _dataset_files(root).items():
            assert content == files[name], f"after kill {kill}: {name} differs from the uninterrupted build's"
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a missing manifest or arrays is no damage: rebuilt without a warning
            _run(root, False, do="build", robot="ur5", split="train")
        assert _dataset_files(root) == files, f"after kill {kill} the rebuild differs from the uninterrupted build"
        assert _temporaries(root / "cache") == [], f"after kill {kill} a temporary is left behind"


def test_two_builds_of_one_dataset_at_once_both_finish_with_the_same_files(reference_dataset, tmp_path):
    files, _ = reference_dataset
    procs = [_start(tmp_path, do="build", robot="ur5", split="train") for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err[-2000:]
    assert _dataset_files(tmp_path) == files
    assert _temporaries(tmp_path / "cache") == []


# --------------------------------------------------------------------------- training runs

RUN_FILES = ["loss.csv", "eval.csv"]


def _weights(ema_file) -> dict[str, bytes]:
    """The EMA weights of a checkpoint, bit for bit (the file's bytes also hold the name of its temporary)."""
    return {k: v.numpy().tobytes() for k, v in torch.load(ema_file, weights_only=False)["state_dict"].items()}


def _state(run) -> dict:
    """Everything the run's outcome consists of: the EMA and the full training state, bit for bit, and the logs."""
    ema = torch.load(run / "ema.pt", weights_only=False)
    st = torch.load(run / "resume.pt", weights_only=False)
    return {
        "ema": _weights(run / "ema.pt"),
        "model": {k: v.numpy().tobytes() for k, v in st["model"].items()},
        "step": (ema["step"], st["step"], st["sampler_calls"]),
        "generator": st["generator"].numpy().tobytes(),
        "logs": _files(run, RUN_FILES),
    }


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("ref-train")
    _run(root, False, do="build", robot="ur5", split="train")  # the dataset, built once per root
    _run(root, False, do="train", robot="ur5", out=str(root / "run"), resume=False)
    return root, _state(root / "run")


def test_training_killed_at_every_kind_of_point_resumes_to_the_uninterrupted_run(reference_run, tmp_path):
    """The smoke schedule is 40 steps, a loss row every 10, a checkpoint (resume.pt, then ema.pt) every 20. One run
    is killed four times in a row, each leg resumed with --resume: after the loss row and resume.pt of step 20 but
    before its ema.pt; at a seeded-random step between 21 and 39; after the loss row of step 40 but before its
    checkpoint; with step 40's resume.pt fully written to its temporary but not renamed. The fifth leg finishes."""
    ref_root, reference = reference_run
    root = tmp_path
    (root / "cache").symlink_to(ref_root / "cache", target_is_directory=True)  # the same dataset, not rebuilt
    run = root / "run"
    step = int(np.random.default_rng(SEED).integers(1, 20))  # the leg resumes at step 20: killed at 20 + step
    legs = ["save:2", f"step:{step}", "save:1", "replace:resume.pt"]
    for kill in legs:
        _run(root, True, do="train", robot="ur5", out=str(run), resume=True, kill=kill)
        for name in ("ema.pt", "resume.pt"):  # a checkpoint at its final name is always a whole one
            if (run / name).exists():
                torch.load(run / name, weights_only=False)
    assert _temporaries(run), "the last kill should have left resume.pt's temporary behind"
    _run(root, False, do="train", robot="ur5", out=str(run), resume=True)
    assert _state(run) == reference
    assert _temporaries(run) == []  # the killed writer's temporary is removed by the next write of resume.pt


def test_resume_with_nothing_to_resume_says_so_and_starts_afresh(reference_run, tmp_path):
    """A run killed before its first checkpoint leaves only loss rows; --resume says there is nothing to resume,
    starts at step 0 (its loss log with one header, not two) and ends where an uninterrupted run ends."""
    ref_root, reference = reference_run
    (tmp_path / "cache").symlink_to(ref_root / "cache", target_is_directory=True)
    run = tmp_path / "run"
    _run(tmp_path, True, do="train", robot="ur5", out=str(run), resume=False, kill="save:1")
    assert not (run / "resume.pt").exists() and (run / "loss.csv").read_text().count("step") == 1
    cli = [sys.executable, "-m", "ikgeo", "train", "--robot", "ur5", "--preset", "smoke", "--resume", "--steps", "1"]
    proc = subprocess.run(
        [*cli, "--device", "cpu", "--quiet"], cwd=REPO, env=_env(tmp_path), capture_output=True, text=True
    )
    assert proc.returncode == 0 and "resume: nothing to resume" in proc.stderr, proc.stderr[-2000:]
    _run(tmp_path, False, do="train", robot="ur5", out=str(run), resume=True)
    assert _state(run)["logs"] == reference["logs"]


def test_two_trainings_of_different_robots_at_once_both_finish_valid(tmp_path):
    procs = [_start(tmp_path, do="train", robot=r, resume=False) for r in ("ur5", "panda")]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err[-2000:]
    for robot in ("ur5", "panda"):
        run = tmp_path / "models" / f"{robot}-smoke"
        meta = json.loads((run / "meta.json").read_text())
        assert meta["robot"] == robot and meta["steps"] == 40
        assert hashlib.sha256((run / "ema.pt").read_bytes()).hexdigest() == meta["ema_sha256"]
        assert torch.load(run / "resume.pt", weights_only=False)["step"] == 40
        assert (run / "loss.csv").read_text().splitlines()[-1].startswith("40,")
    assert _temporaries(tmp_path) == []


# --------------------------------------------------------------------------- size-ablation cells


def _cells() -> list[sa.Cell]:
    return sa.cells(["ur5"], "smoke", ["plane"])  # N = 60 then N = 20


def _without_timing(results: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in results]


@pytest.fixture(scope="module")
def reference_sweep(reference_run, tmp_path_factory):
    ref_root, _ = reference_run
    mp = pytest.MonkeyPatch()
    mp.setenv("IKGEO_CACHE", str(ref_root / "cache"))
    mp.setenv("IKGEO_MODELS", str(ref_root / "models"))
    results = sa.run_sweep(_cells(), jobs=1, progress=False)
    emas = [_weights(sa.cell_dir(c) / "ema.pt") for c in _cells()]
    mp.undo()
    return results, emas


def test_sweep_with_a_killed_cell_finishes_only_that_cell(reference_run, reference_sweep, tmp_path, monkeypatch):
    """The first cell finishes; the second is killed between its step-20 resume.pt and ema.pt. The rerun of the
    sweep reads the first back (its files untouched), resumes the second, and ends with the uninterrupted sweep's
    results and weights."""
    ref_root, _ = reference_run
    results, emas = reference_sweep
    cache = tmp_path / "cache"
    (cache / "datasets").mkdir(parents=True)
    for f in (ref_root / "cache" / "datasets").iterdir():
        (cache / "datasets" / f.name).symlink_to(f)
    # the first cell writes 2 checkpoints × (resume.pt, ema.pt); the 6th save is the second cell's step-20 ema.pt
    _run(tmp_path, True, do="cells", cells=[list(c) for c in _cells()], kill="save:6")
    monkeypatch.setenv("IKGEO_CACHE", str(cache))
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path / "models"))
    first, second = (sa.cell_dir(c) for c in _cells())
    assert (first / "result.json").exists() and not (second / "result.json").exists()
    state = torch.load(second / "resume.pt", weights_only=False)
    assert state["step"] == 20
    state["wall_seconds"] += 1e4  # a mark: a resumed cell's meta.json carries it on, one trained afresh does not
    torch.save(state, second / "resume.pt")
    stamp = {p.name: p.stat().st_mtime_ns for p in first.iterdir()}
    again = sa.run_sweep(_cells(), jobs=1, progress=False)
    assert {p.name: p.stat().st_mtime_ns for p in first.iterdir()} == stamp
    assert _without_timing(again) == _without_timing(results)
    assert [_weights(sa.cell_dir(c) / "ema.pt") for c in _cells()] == emas
    assert json.loads((second / "meta.json").read_text())["wall_seconds"] > 1e4  # it resumed from step 20


def test_damaged_cell_result_is_reported_and_the_cell_trained_again(reference_run, reference_sweep, monkeypatch):
    ref_root, _ = reference_run
    results, _ = reference_sweep
    monkeypatch.setenv("IKGEO_CACHE", str(ref_root / "cache"))
    monkeypatch.setenv("IKGEO_MODELS", str(ref_root / "models"))
    done = sa.cell_dir(_cells()[1]) / "result.json"
    text = done.read_text()
    done.write_text(text.replace('"size": 20', '"size": 21'))
    with pytest.warns(UserWarning, match="size-ablation cell .* does not match the hash"):
        again = sa.run_sweep(_cells(), jobs=1, progress=False)
    assert _without_timing(again) == _without_timing(results)
    assert read_sealed_json(done) is not None


# --------------------------------------------------------------------------- kept results and temporaries


def test_sealed_json_detects_an_edit_a_missing_seal_and_damage(tmp_path):
    path = tmp_path / "kept.json"
    payload = {"a": [1, 2.5, float("nan")], "b": {"c": (3, 4)}}
    write_sealed_json(path, payload)
    back = read_sealed_json(path)
    assert json.dumps(back) == json.dumps(json.loads(json.dumps(payload)))
    good = path.read_text()
    for damage, problem in [
        (good.replace("2.5", "2.6"), "content changed"),
        (json.dumps({k: v for k, v in json.loads(good).items() if k != SEAL}), "no content hash"),
        (good[: len(good) // 2], "unreadable"),
    ]:
        path.write_text(damage)
        with pytest.warns(UserWarning, match=f"does not match the hash .*{problem}"):
            assert read_sealed_json(path, "kept result") is None
    assert read_sealed_json(tmp_path / "absent.json") is None


def test_damaged_kept_history_result_is_measured_again(tmp_path):
    """A committed kept training-history file whose content is edited is not reused (its studies are missing)."""
    kept = sorted((REPO / "results" / "cpu" / "ur5" / "history").glob("*.json"))[0]
    copy = tmp_path / kept.name
    copy.write_text(kept.read_text())
    body = read_sealed_json(copy)
    keys = body["study_keys"]
    assert set(kr.read_stored(copy, keys)) == set(kr.STUDIES)
    copy.write_text(kept.read_text().replace('"step": ', '"step": 1', 1))
    with pytest.warns(UserWarning, match="kept training-history result"):
        assert kr.read_stored(copy, keys) == {}


def test_every_committed_kept_file_is_sealed_and_intact():
    files = sorted((REPO / "results").glob("*/*/history/*.json"))
    assert files
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert [f.name for f in files if read_sealed_json(f) is None] == []


def test_a_killed_writers_temporary_is_removed_and_a_live_ones_kept(tmp_path):
    target = tmp_path / "results.json"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    orphan = tmp_path / f".results.json.{int(dead.stdout)}.abc123.tmp"
    live = tmp_path / f".results.json.{os.getppid()}.def456.tmp"
    other = tmp_path / f".other.json.{int(dead.stdout)}.abc123.tmp"
    for f in (orphan, live, other):
        f.write_text("partial")
    atomic_write(target, lambda tmp: tmp.write_text("{}"))
    assert target.read_text() == "{}"
    assert not orphan.exists() and live.exists() and other.exists()
