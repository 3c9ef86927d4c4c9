"""The training-history study: checkpoints read back from git, measured like the final one, extrapolated."""

import json
import subprocess

import numpy as np
import pytest

from ikgeo.analysis.training_history import (
    committed_checkpoints,
    exact_targets,
    extrapolate,
    run_history_study,
)

# smaller studies than their defaults, so the test runs in seconds
FAST = {
    "intrinsic_dim": {"baseline_samples": 20, "t_sweep": (5, 15), "K_sweep": (10, 30)},
    "interpolation": {"targets": 2, "n_alpha": 3, "t_bar_grid": (5, 10)},
}


def _git(root, *args):
    subprocess.run(
        ["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args], check=True, capture_output=True
    )


@pytest.fixture(scope="module")
def run_with_history(tmp_path_factory):
    """A smoke run of the UR5 trained in two legs (20 then 40 steps), each leg's checkpoint committed to a git
    repository; between them a commit of another run's meta.json (other data key), which must be skipped."""
    from ikgeo.diffusion.train import train
    from ikgeo.paths import model_dir

    root = tmp_path_factory.mktemp("hist")
    mp = pytest.MonkeyPatch()
    mp.setenv("IKGEO_MODELS", str(root / "models"))
    mp.setenv("IKGEO_CACHE", str(root / "cache"))
    mp.setenv("IKGEO_RESULTS", str(root / "results"))
    _git(root, "init", "-q")
    folder = model_dir("ur5", "smoke")
    train("ur5", "smoke", device="cpu", steps=20, progress=False)
    _git(root, "add", "models")
    _git(root, "commit", "-q", "-m", "20 steps")
    first = json.loads((folder / "meta.json").read_text())
    other = {**first, "data_key": "another-dataset", "steps": 30}
    (folder / "meta.json").write_text(json.dumps(other))
    _git(root, "commit", "-q", "-am", "another run")
    (folder / "meta.json").write_text(json.dumps(first))
    train("ur5", "smoke", device="cpu", steps=40, resume=True, progress=False)
    _git(root, "add", "models")
    _git(root, "commit", "-q", "-m", "40 steps")
    yield root, first
    mp.undo()


def test_extrapolate_recovers_a_power_law():
    steps = np.array([1e4, 3e4, 1e5])
    fit = extrapolate(steps, 4.0 * (steps / 1e4) ** -0.5)
    assert fit["slope"] == pytest.approx(-0.5)
    assert fit["steps_to_goal"] == pytest.approx(4e4)  # 4·(s/1e4)^−½ = 2 at s = 4e4
    assert extrapolate(steps, [3.0, 3.0, 3.1])["steps_to_goal"] is None  # not falling: no goal
    # the line runs through the last point: a scattered series reaches 2× from where it ends, not from its fit
    fit = extrapolate(steps, [4.0, 2.5, 2.2])
    assert fit["steps_to_goal"] == pytest.approx(1e5 * (2 / 2.2) ** (1 / fit["slope"]))
    assert extrapolate([1e4, 2e4], [3.0, np.nan]) == {"slope": None, "steps_to_goal": None}
    slow = extrapolate(steps, [3.0, 2.99, 2.98])  # falling, but 2× lies beyond the horizon: no number, no overflow
    assert slow["slope"] < 0 and slow["steps_to_goal"] is None


def test_checkpoints_come_from_the_run_history(run_with_history):
    root, first = run_with_history
    cks = committed_checkpoints("ur5", "smoke")
    assert [c.step for c in cks] == [20, 40]  # the other run's step 30 is not this run's
    assert cks[0].commit is not None and cks[1].commit is None
    assert cks[0].sha256 == first["ema_sha256"]
    assert cks[0].path.is_relative_to(root / "cache" / "history")
    import hashlib

    assert hashlib.sha256(cks[0].path.read_bytes()).hexdigest() == first["ema_sha256"]


def test_history_measures_each_checkpoint_like_the_final_one(run_with_history):
    from ikgeo import get_preset, load_model, load_robot
    from ikgeo.diffusion.evaluate import samples_report
    from ikgeo.paths import read_results

    res = run_history_study("ur5", "smoke", study_parameters=FAST, progress=False)
    assert res["params"]["steps"] == [20, 40] and res["params"]["study_parameters"] == FAST
    assert read_results("smoke", "ur5", "training_history") == json.loads(json.dumps(res))
    for e in res["samples"].values():
        assert len(e["pos_mm"]) == len(e["orn_deg"]) == 2
    final = samples_report(load_model("ur5", "smoke"), load_robot("ur5"), get_preset("smoke"))
    assert res["samples"]["plane"]["pos_mm"][1] == final["families"]["plane"]["pos_mm"]
    assert res["samples"]["plane"]["pos_mm"][0] != res["samples"]["plane"]["pos_mm"][1]  # two different models
    assert len(res["verdicts"]) == 2 and {v["section"] for v in res["verdicts"][0]} == {
        "samples",
        "intrinsic_dim",
        "interpolation",
    }
    ids = res["intrinsic_dim"]["se3"]
    assert ids["analytic_id"] == 0 and len(ids["exact_targets"]) == 2 and 0 <= ids["exact_targets"][1] <= ids["targets"]
    # every error above 2× at the last step is in the extrapolation, with its ratio at each step
    for row in res["extrapolation"]:
        assert row["ratio"][-1] > 2 and len(row["ratio"]) == 2
    with pytest.raises(ValueError, match="study_parameters keys must be among"):
        run_history_study("ur5", "smoke", study_parameters={"id": {}}, progress=False)


def test_final_results_are_reused_only_at_default_parameters(run_with_history):
    """The final checkpoint is read from the sections' results files only when they hold that checkpoint at the
    studies' default parameters."""
    from ikgeo import get_preset
    from ikgeo.analysis.training_history import _reuse
    from ikgeo.paths import read_results, write_results

    preset = get_preset("smoke")
    stub = {
        "samples": {"checkpoint_step": 40, "samples_per_target": 10, "families": {}},
        "intrinsic_dim": {
            "params": {
                "checkpoint_step": 40,
                "seed": 0,
                "t": 15,
                "K": 50,
                "baseline_samples_per_target": 400,
                "spread_draws": 20,
            },
            "t_sweep": {
                "values": [1, 2, 3, 5, 8, 10, 15, 20, 25, 30, 40, 50, 60, 70, 80, 90, 99],
                "families": {"plane": {"score_svd_dagger": [{"median": 5.0}] * 12 + [{"median": 11.0}] * 5}},
            },
            "K_sweep": {"values": [2, 4, 6, 8, 12, 16, 24, 32, 50, 64, 100]},
            "families": {"plane": {"analytic_id": 5}},
        },
        "interpolation": {
            "params": {
                "checkpoint_step": 40,
                "seed": 0,
                "t_bar": "divergence",
                "n_alpha": 21,
                "targets": preset.data.eval_targets,
                "sweep_targets": 10,
                "refine": 0,
                "t_bar_grid": [5, 10, 20, 35, 50, 70, 99],
                "t_bar_levels": {"plane": 60},  # where the stub's Score-SVD† leaves n − k
            }
        },
    }
    saved = {name: read_results("smoke", "ur5", name) for name in stub}
    try:
        for name, res in stub.items():
            write_results("smoke", "ur5", name, res)
        assert _reuse(preset, "ur5", 40, seed=0) is not None
        assert _reuse(preset, "ur5", 20, seed=0) is None  # another checkpoint
        assert _reuse(preset, "ur5", 40, seed=1) is None  # another seed
        interp = stub["interpolation"]
        write_results("smoke", "ur5", "interpolation", {"params": {**interp["params"], "t_bar_levels": {"plane": 70}}})
        assert _reuse(preset, "ur5", 40, seed=0) is None  # its t̄ was read off another ID result
        write_results("smoke", "ur5", "interpolation", interp)
        write_results(
            "smoke",
            "ur5",
            "intrinsic_dim",
            {**stub["intrinsic_dim"], "params": {**stub["intrinsic_dim"]["params"], "t": 25}},
        )
        assert _reuse(preset, "ur5", 40, seed=0) is None  # a page rerun at t = 25 is not the default study
        write_results(
            "smoke",
            "ur5",
            "intrinsic_dim",
            {**stub["intrinsic_dim"], "params": {**stub["intrinsic_dim"]["params"], "spread_draws": 0}},
        )
        assert _reuse(preset, "ur5", 40, seed=0) is None  # … nor one without the redraws
    finally:
        for name, res in saved.items():
            if res is not None:
                write_results("smoke", "ur5", name, res)


def test_reused_final_results_are_kept_for_later_runs(run_with_history, monkeypatch):
    """Results read from the sections' files for the final checkpoint are also kept as that checkpoint's results
    file, so a history taken after the run is extended does not measure this step again."""
    from ikgeo.analysis import kept_results as kr
    from ikgeo.analysis import training_history as th

    final = committed_checkpoints("ur5", "smoke")[-1]
    measured = run_history_study(
        "ur5", "smoke", checkpoints=[final], study_parameters=FAST, progress=False, write=False
    )
    fast_file = kr.stored_results_file("ur5", "smoke", final, 0, FAST)
    assert fast_file.name.startswith("results-")  # a non-default study: in the cache, not among the results
    fast = kr.read_stored(fast_file, kr.study_keys(final, 0, FAST))
    assert set(fast) == set(th.STUDIES)
    monkeypatch.setattr(th, "_reuse", lambda *a, **k: fast)  # as if the pages had written these results
    kept = kr.stored_results_file("ur5", "smoke", final)
    assert kept.parent == run_with_history[0] / "results" / "smoke" / "ur5" / "history" and not kept.exists()
    reused = run_history_study("ur5", "smoke", checkpoints=[final], progress=False, write=False)
    assert kr.read_stored(kept, kr.study_keys(final, 0, {})) == fast
    assert json.loads(kept.read_text())["step"] == 40
    assert reused["samples"] == measured["samples"]


def test_kept_results_spare_a_fresh_clone_the_measuring(run_with_history, tmp_path, monkeypatch):
    """With every checkpoint's results file in place, a clone with an empty cache measures nothing; a file
    measured under another study key (other source, data version or checkpoint) is measured again."""
    from ikgeo.analysis import kept_results as kr
    from ikgeo.diffusion import evaluate

    monkeypatch.setenv("IKGEO_CACHE", str(tmp_path / "fresh-cache"))
    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path / "results"))
    cks = committed_checkpoints("ur5", "smoke")
    run_history_study("ur5", "smoke", checkpoints=cks[-1:], study_parameters=FAST, progress=False, write=False)
    fast = kr.read_stored(kr.stored_results_file("ur5", "smoke", cks[-1], 0, FAST), kr.study_keys(cks[-1], 0, FAST))
    code = kr.read_code(kr.stored_results_file("ur5", "smoke", cks[-1], 0, FAST))
    for ck in cks:  # as a clone holds them: one results file per checkpoint (the fast study's stand in for them)
        kr.write_stored(kr.stored_results_file("ur5", "smoke", ck), kr.study_keys(ck, 0, {}), ck, fast, code)

    def no_measuring(*a, **k):
        raise AssertionError("measured a checkpoint whose results were kept")

    monkeypatch.setattr(evaluate, "samples_report", no_measuring)
    res = run_history_study("ur5", "smoke", progress=False, write=False)
    assert res["params"]["steps"] == [20, 40]
    first = kr.stored_results_file("ur5", "smoke", cks[0])
    kr.write_stored(first, {**kr.study_keys(cks[0], 0, {}), "samples": "another-study-key"}, cks[0], fast, code)
    with pytest.raises(AssertionError, match="measured a checkpoint"):
        run_history_study("ur5", "smoke", progress=False, write=False)


def test_a_changed_study_is_the_only_one_measured_again(run_with_history, tmp_path, monkeypatch):
    """When one study's key differs (its source changed, say), only that study of the checkpoint is measured
    again; the other two are read back, and the file is rewritten with the new key and result."""
    from ikgeo.analysis import id_study, interp_study
    from ikgeo.analysis import kept_results as kr
    from ikgeo.diffusion import evaluate

    monkeypatch.setenv("IKGEO_CACHE", str(tmp_path / "fresh-cache"))
    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path / "results"))
    final = committed_checkpoints("ur5", "smoke")[-1]
    run_history_study("ur5", "smoke", checkpoints=[final], study_parameters=FAST, progress=False, write=False)
    keys = kr.study_keys(final, 0, FAST)
    store = kr.stored_results_file("ur5", "smoke", final, 0, FAST)
    fast = kr.read_stored(store, keys)
    kr.write_stored(
        store,
        {**keys, "intrinsic_dim": "an-older-source"},
        final,
        {**fast, "intrinsic_dim": {"stale": True}},
        kr.read_code(store),
    )
    assert set(kr.read_stored(store, keys)) == {"samples", "interpolation"}

    def no_measuring(*a, **k):
        raise AssertionError("measured a study whose results were kept")

    monkeypatch.setattr(evaluate, "samples_report", no_measuring)
    monkeypatch.setattr(interp_study, "run_interpolation_study", no_measuring)
    measured = []
    real_id = id_study.run_id_study
    monkeypatch.setattr(id_study, "run_id_study", lambda *a, **k: measured.append(1) or real_id(*a, **k))
    run_history_study("ur5", "smoke", checkpoints=[final], study_parameters=FAST, progress=False, write=False)
    assert measured == [1]
    assert kr.read_stored(store, keys) == fast  # the ID study measured again, to the same result
    assert json.loads(store.read_text())["study_keys"] == keys


def test_each_study_key_covers_only_its_own_parameters():
    """Each study's key hashes only its own parameters (and the checkpoint, seed and data version)."""
    from ikgeo.analysis import kept_results as kr
    from ikgeo.analysis import training_history as th

    ck = th.Checkpoint(step=1, commit=None, path=None, sha256="0" * 64, wall_seconds=None)
    a, b = kr.study_keys(ck, 0, {}), kr.study_keys(ck, 0, {"intrinsic_dim": {"t": 25}})
    assert a["intrinsic_dim"] != b["intrinsic_dim"] and a["samples"] == b["samples"]
    assert a["interpolation"] == b["interpolation"]
    assert kr.study_keys(ck, 1, {})["samples"] != a["samples"]


def test_a_study_whose_code_changed_is_measured_again(run_with_history, tmp_path, monkeypatch):
    """A kept result whose recorded code the package no longer holds (a function the study ran was edited) is
    not read back; the others are, and the record names functions the study really ran."""
    from ikgeo.analysis import kept_results as kr
    from ikgeo.analysis import training_history as th
    from ikgeo.code_keys import current_fingerprints, package_index

    monkeypatch.setenv("IKGEO_CACHE", str(tmp_path / "fresh-cache"))
    final = committed_checkpoints("ur5", "smoke")[-1]
    run_history_study("ur5", "smoke", checkpoints=[final], study_parameters=FAST, progress=False, write=False)
    keys = kr.study_keys(final, 0, FAST)
    store = kr.stored_results_file("ur5", "smoke", final, 0, FAST)
    code = kr.read_code(store)
    index = package_index()
    assert index.fingerprint("ikgeo.analysis.id_study", "run_id_study") in code["intrinsic_dim"]
    assert index.fingerprint("ikgeo.analysis.id_study", "run_id_study") not in code["interpolation"]
    assert index.fingerprint("ikgeo.diffusion", "load_model") in code["samples"]
    assert set(kr.read_stored(store, keys)) == set(th.STUDIES)
    edited = current_fingerprints() - {index.fingerprint("ikgeo.analysis.id_study", "run_id_study")}
    assert set(kr.read_stored(store, keys, edited)) == {"samples", "interpolation"}


def test_outside_git_only_the_current_checkpoint(run_with_history, tmp_path, monkeypatch):
    import shutil

    from ikgeo.paths import model_dir

    src = model_dir("ur5", "smoke")
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path / "models"))
    shutil.copytree(src, model_dir("ur5", "smoke"))
    with pytest.warns(UserWarning, match="not in a git clone"):
        cks = committed_checkpoints("ur5", "smoke")
    assert [c.step for c in cks] == [40] and cks[0].commit is None


def test_damaged_cached_checkpoint_is_extracted_again(run_with_history):
    """An extracted checkpoint in the cache is checked against its meta.json's sha256 each time it is found."""
    first = committed_checkpoints("ur5", "smoke")[0]
    assert first.commit is not None
    good = first.path.read_bytes()
    first.path.write_bytes(good[:-10] + bytes(10))
    with pytest.warns(UserWarning, match="cached checkpoint .* does not match"):
        again = committed_checkpoints("ur5", "smoke")[0]
    assert again.path.read_bytes() == good


def test_shallow_clone_is_refused_with_the_command_that_fetches_the_history(run_with_history, tmp_path, monkeypatch):
    """A shallow clone holds only the last commit's checkpoint: the history is refused, not silently one step long."""
    root, _ = run_with_history
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", "--depth", "1", f"file://{root}", str(clone)], check=True)
    monkeypatch.setenv("IKGEO_MODELS", str(clone / "models"))
    with pytest.raises(ValueError, match="shallow clone.*git fetch --unshallow"):
        committed_checkpoints("ur5", "smoke")


def test_missing_run_names_the_command(tmp_path, monkeypatch):
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path / "none"))
    with pytest.raises(FileNotFoundError, match="python -m ikgeo train --robot ur5 --preset smoke"):
        committed_checkpoints("ur5", "smoke")


def test_cli_history_help_and_bad_values(capsys):
    from ikgeo import cli

    with pytest.raises(SystemExit) as exit_:
        cli.main(["history", "--help"])
    assert exit_.value.code == 0 and "training_history.json" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_:
        cli.main(["history", "--robot", "kuka"])
    assert exit_.value.code == 2 and "invalid choice: 'kuka'" in capsys.readouterr().err


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_committed_history_agrees_with_the_kept_results(robot, monkeypatch):
    """The kept results files in results/cpu/<robot>/history/ (from which a fresh clone builds the history instead
    of measuring) are one per checkpoint of the committed training_history.json and width_probe.json, none
    missing and none extra, and the numbers of those two files are the kept files' numbers."""
    from ikgeo.paths import REPO, read_results, results_dir

    monkeypatch.setenv("IKGEO_RESULTS", str(REPO / "results"))  # the committed files, whatever a fixture set
    hist = read_results("cpu", robot, "training_history")
    probe = read_results("cpu", robot, "width_probe")
    pp = probe["params"] if probe else {f"{w}_{k}": [] for w in ("base", "probe") for k in ("steps", "sha256")}
    index = {(s, h): i for i, (s, h) in enumerate(zip(hist["params"]["steps"], hist["params"]["sha256"]))}
    # the width comparison's two runs (one of them may be the history's): (side, index) of each checkpoint
    probe_at = {
        ck: (side, j)
        for side in ("probe", "base")
        for j, ck in enumerate(zip(pp[f"{side}_steps"], pp[f"{side}_sha256"]))
    }
    files = sorted((results_dir("cpu", robot) / "history").glob("*.json"))
    expected = {f"{s:07d}-{h[:12]}.json" for s, h in [*index, *probe_at]}
    assert {f.name for f in files} == expected, "kept results missing (a fresh clone would measure them) or extra"
    for f in files:
        kept = json.loads(f.read_text())
        assert f.name == f"{kept['step']:07d}-{kept['sha256'][:12]}.json"
        ck = (kept["step"], kept["sha256"])
        if ck in probe_at:  # a checkpoint of the width comparison: its Score-SVD† medians and exact counts
            side, j = probe_at[ck]
            for fam, e in probe["intrinsic_dim"].items():
                assert e["score_svd_dagger"][side][j] == kept["intrinsic_dim"]["families"][fam]["score_svd_dagger"]
                assert e["exact_targets"][side][j] == exact_targets(kept["intrinsic_dim"]["families"][fam])
        if ck not in index:
            continue
        i = index[ck]
        for fam, e in hist["samples"].items():
            assert [e["pos_mm"][i], e["orn_deg"][i]] == [
                kept["samples"]["families"][fam][m] for m in ("pos_mm", "orn_deg")
            ]
        for fam, e in hist["intrinsic_dim"].items():
            assert e["score_svd_dagger"][i] == kept["intrinsic_dim"]["families"][fam]["score_svd_dagger"]
            assert e["exact_fraction"][i] == kept["intrinsic_dim"]["families"][fam]["exact_fraction"]
        for fam, e in hist["interpolation"].items():
            assert e["t_bar"][i] == kept["interpolation"]["families"][fam]["t_bar"]
            assert e["tau_med"][i] == kept["interpolation"]["families"][fam]["tau_med"]


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_committed_kept_results_are_current(robot, monkeypatch):
    """Every committed kept result is still valid for the current code: its key is the one the history computes
    and the package still holds every function its study ran. A change to such a function makes the history
    page measure every checkpoint again (hours at cpu): this test names them, so the change is made knowingly
    (re-measure with `python -m ikgeo history`, in the background)."""
    from ikgeo.analysis import kept_results as kr
    from ikgeo.analysis import training_history as th
    from ikgeo.code_keys import current_fingerprints, missing
    from ikgeo.paths import REPO, results_dir

    monkeypatch.setenv("IKGEO_RESULTS", str(REPO / "results"))
    current = current_fingerprints()
    for f in sorted((results_dir("cpu", robot) / "history").glob("*.json")):
        kept = json.loads(f.read_text())
        ck = th.Checkpoint(kept["step"], None, None, kept["sha256"], None)
        assert kept["study_keys"] == kr.study_keys(ck, 0, {}), f"{f.name}: key differs"
        for study in th.STUDIES:
            gone = missing(kept["study_code"][study], current)
            assert not gone, f"{f.name}: {study} ran code that has changed since ({len(gone)} functions)"
