"""Datasets at the smoke preset: correctness of every row, caching, determinism, bad input."""

import dataclasses
import json
import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

import ikgeo
from ikgeo import data
from ikgeo.presets import PRESETS, content_hash, get_preset
from ikgeo.reference import paper_reference


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("IKGEO_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture(scope="module")
def smoke_sets():
    return {
        (r, s): data.build(r, "smoke", s, progress=False, use_cache=False)
        for r in ("ur5", "panda")
        for s in data.SPLITS
    }


@pytest.mark.parametrize("robot_name", ["ur5", "panda"])
@pytest.mark.parametrize("split", data.SPLITS)
def test_every_row_satisfies_its_target(smoke_sets, robot_name, split):
    ds = smoke_sets[robot_name, split]
    robot = ikgeo.load_robot(robot_name)
    assert ds.q.shape[1] == robot.n and len(ds.q) == len(ds.family) == len(ds.target) == len(ds.condition)
    assert robot.within_limits(ds.q).all()
    assert set(np.unique(ds.family)) == set(range(7))  # every family present
    for t in range(len(ds.target_family)):
        Q = ds.solutions_of(t)
        assert len(Q) > 0
        c = ds.constraint(t)
        assert np.abs(c.residual(robot, Q)).max() < 1e-9
        np.testing.assert_allclose(
            ds.condition[ds.target == t], np.broadcast_to(c.encode(robot), (len(Q), 15)), atol=1e-6
        )
        assert (ds.family[ds.target == t] == ds.target_family[t]).all()


def test_near_duplicates_removed_and_caps(smoke_sets):
    preset = get_preset("smoke").data
    for (_robot_name, split), ds in smoke_sets.items():
        for t in range(len(ds.target_family)):
            fam = ikgeo.FAMILY_NAMES[ds.target_family[t]]
            Q = ds.solutions_of(t)
            if fam != "se3" and len(Q) > 1:
                assert len(cKDTree(Q).query_pairs(preset.dedup_tol)) == 0
            cap = preset.sampling(fam).cap
            if split == "train" and cap is not None:
                assert len(Q) <= cap


@pytest.mark.parametrize("robot_name", ["ur5", "panda"])
def test_capped_grid_family_covers_its_whole_grid(smoke_sets, robot_name):
    """Line+Orientation queries a (p_x × rotation) grid; the cap must keep a spread subset of its solutions,
    not the solutions of the first grid rows (which all share one p_x: one end of the line)."""
    ds = smoke_sets[robot_name, "train"]
    robot = ikgeo.load_robot(robot_name)
    n_x = get_preset("smoke").data.line_orientation_grid[0]
    for t in ds.family_targets("line+orientation"):
        p, _ = robot.fk(ds.solutions_of(t))
        assert len(np.unique(np.round(p[:, 0], 6))) >= n_x // 2, f"target {t}: kept solutions bunch at one p_x"


def test_se3_eval_sets_are_complete(smoke_sets):
    for robot_name in ("ur5", "panda"):
        robot, ds = ikgeo.load_robot(robot_name), smoke_sets[robot_name, "eval"]
        for t in ds.family_targets("se3"):
            expect = robot.ik(ds.target_p[t], ds.target_R[t])
            assert len(expect) == len(ds.solutions_of(t))


def test_eval_targets_are_held_out(smoke_sets):
    for robot_name in ("ur5", "panda"):
        tr, ev = smoke_sets[robot_name, "train"], smoke_sets[robot_name, "eval"]
        d = np.abs(tr.target_condition[:, None, :] - ev.target_condition[None, :, :]).max(-1)
        assert d.min() > 1e-6


def test_unconstrained_condition_entries_are_zero(smoke_sets):
    ds = smoke_sets["ur5", "train"]
    for fi, fam in enumerate(ikgeo.FAMILIES.values()):
        cond = ds.condition[ds.family == fi]
        for axis in range(3):
            if not fam.m[axis]:
                assert (cond[:, axis] == 0).all()
        if fam.orientation_mode == "none":
            assert (cond[:, 3:9] == 0).all()


def test_dedup_greedy_matches_naive_loop(rng):
    q = rng.normal(scale=0.04, size=(300, 6))
    group = rng.integers(0, 3, size=300)
    order = np.argsort(group, kind="stable")
    q, group = q[order], group[order]
    keep = data.dedup_greedy(q, group, 0.05)
    naive = np.zeros(len(q), bool)
    for i in range(len(q)):
        kept = np.flatnonzero(naive[:i] & (group[:i] == group[i]))
        naive[i] = np.all(np.linalg.norm(q[kept] - q[i], axis=1) > 0.05)
    np.testing.assert_array_equal(keep, naive)


def test_deterministic_and_cached(cache):
    a = data.build("ur5", "smoke", "train", progress=False)
    key = data.dataset_key("ur5", get_preset("smoke"), "train", get_preset("smoke").seed)
    manifest = json.loads((cache / "datasets" / f"ur5-train-{key}.json").read_text())
    files = sorted(p.name for p in (cache / "datasets").iterdir())
    assert len(files) == 2 and manifest["counts"] == a.counts()
    assert manifest["sha256"]["q"] == data._sha256(a.q)
    b = data.build("ur5", "smoke", "train", progress=False, use_cache=False)
    for k in data.Dataset.ARRAYS:
        assert data._sha256(getattr(a, k)) == data._sha256(getattr(b, k))
    c = data.build("ur5", "smoke", "train", progress=False)  # from cache
    np.testing.assert_array_equal(c.q, a.q)
    assert not any(p.suffix == ".tmp" for p in (cache / "datasets").iterdir())


def test_concurrent_builds_generate_once(cache, monkeypatch):
    """Two builders of one dataset (two test workers, two runs): the second waits for the first's file."""
    import threading
    import time

    calls, generate = [], data._generate

    def slow_generate(*args, **kwargs):
        calls.append(1)
        time.sleep(0.5)  # long enough for the other thread to reach the lock
        return generate(*args, **kwargs)

    monkeypatch.setattr(data, "_generate", slow_generate)
    out = {}
    threads = [
        threading.Thread(target=lambda i=i: out.__setitem__(i, data.build("ur5", "smoke", "eval", progress=False)))
        for i in range(2)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1
    np.testing.assert_array_equal(out[0].q, out[1].q)


def test_changed_input_changes_key():
    smoke = get_preset("smoke")
    base = data.dataset_key("ur5", smoke, "train", 0)
    assert data.dataset_key("ur5", smoke, "train", 1) != base
    assert data.dataset_key("panda", smoke, "train", 0) != base
    assert data.dataset_key("ur5", smoke, "eval", 0) != base
    other = dataclasses.replace(smoke, data=dataclasses.replace(smoke.data, dedup_tol=0.06))
    assert data.dataset_key("ur5", other, "train", 0) != base
    assert content_hash(smoke.data) == content_hash(dataclasses.replace(smoke.data))


def test_paper_preset_is_the_papers_table():
    ref = paper_reference()["target_sampling"]
    paper = PRESETS["paper"].data
    for name in ikgeo.FAMILY_NAMES:
        s = paper.sampling(name)
        assert (s.targets, s.cap) == (ref[name]["targets"], ref[name]["cap"])
    assert paper.line_orientation_grid == (30, 30) and paper.dedup_tol == 0.05
    assert (paper.id_targets, paper.id_samples_per_target, paper.eval_targets) == (15, 5, 30)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"preset": "tiny"}, "preset must be one of"),
        ({"robot": "kuka"}, "robot must be one of"),
        ({"split": "test"}, "split must be one of"),
        ({"seed": 1.5}, "seed must be an integer"),
        ({"seed": "0"}, "seed must be an integer"),
    ],
)
def test_bad_input(cache, kwargs, match):
    args = {"robot": "ur5", "preset": "smoke", "split": "train", "seed": 0} | kwargs
    with pytest.raises(ValueError, match=match):
        data.build(args["robot"], args["preset"], args["split"], args["seed"], progress=False)
    assert not cache.exists() or not any(cache.rglob("*.npz"))


def test_unwritable_cache(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("IKGEO_CACHE", str(blocker / "sub"))
    with pytest.raises(ValueError, match="IKGEO_CACHE"):
        data.build("ur5", "smoke", "train", progress=False)


def test_cli_data_writes_report(cache, tmp_path, monkeypatch, capsys):
    from ikgeo import cli

    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path / "results"))
    assert cli.main(["data", "--robot", "ur5", "--preset", "smoke", "--quiet"]) == 0
    report = json.loads((tmp_path / "results" / "smoke" / "ur5" / "dataset.json").read_text())
    assert set(report["families"]) == set(ikgeo.FAMILY_NAMES)
    assert "paper total" in capsys.readouterr().out


@pytest.mark.parametrize("damage", ["truncate", "flip", "replace"])
def test_a_damaged_cached_dataset_is_detected_and_rebuilt(cache, damage):
    """A cached array file cut short, with one bit flipped (the zip's CRC catches it) or rewritten as a valid file
    with one value changed (only the manifest's sha256 catches it) is not used: the load says so in one warning
    and builds the dataset again, identical to the first build."""
    first = data.build("ur5", "smoke", "eval", progress=False)
    (npz,) = (cache / "datasets").glob("ur5-eval-*.npz")
    raw = bytearray(npz.read_bytes())
    if damage == "truncate":
        raw = raw[: len(raw) // 2]
    elif damage == "flip":  # one bit of the stored q array's data (uncompressed npz: the array bytes sit inside)
        offset = bytes(raw).index(np.ascontiguousarray(first.q).tobytes()[:64]) + 8
        raw[offset] ^= 0x10
    if damage == "replace":
        arrays = {k: getattr(first, k).copy() for k in data.Dataset.ARRAYS}
        arrays["q"][0, 0] += 1e-9
        np.savez(npz, **arrays)
    else:
        npz.write_bytes(bytes(raw))
    with pytest.warns(UserWarning, match="does not match its manifest"):
        again = data.build("ur5", "smoke", "eval", progress=False)
    for k in data.Dataset.ARRAYS:
        np.testing.assert_array_equal(getattr(again, k), getattr(first, k))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the rebuilt file is sound: read back without a warning
        data.build("ur5", "smoke", "eval", progress=False)
