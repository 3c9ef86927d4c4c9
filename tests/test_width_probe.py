"""The width probe: a wider network on the first cycle of the preset's schedule, measured like the run's history."""

import json

import pytest

from ikgeo.analysis.training_history import Checkpoint, run_history_study
from ikgeo.analysis.width_probe import (
    probe_dir,
    probe_train_config,
    run_width_probe,
    train_probe,
)
from ikgeo.presets import WIDTH_PROBES, get_preset

FAST = {"intrinsic_dim": {"baseline_samples": 20, "t_sweep": (5, 15), "K_sweep": (10, 30)},
        "interpolation": {"targets": 2, "n_alpha": 3, "t_bar_grid": (5, 10)}}


def test_probe_schedule_is_the_first_cycle_of_the_cpu_schedule():
    cfg, base = probe_train_config("cpu"), get_preset("cpu").train
    assert cfg.steps == WIDTH_PROBES["cpu"].steps == base.restarts[0][0]
    assert cfg.restarts == ()
    assert all(cfg.lr_at(s) == base.lr_at(s) for s in range(0, cfg.steps, 7))
    assert cfg.lr_at(cfg.steps - 1) < 0.06 * cfg.lr  # it does decay to the end of the cycle
    assert WIDTH_PROBES["cpu"].model.width > get_preset("cpu").model.width
    with pytest.raises(ValueError, match="preset must be one with a width probe"):
        probe_train_config("paper")


def test_probe_is_measured_like_the_history_and_set_beside_it(tmp_path, monkeypatch):
    from ikgeo.diffusion.train import train

    for var, sub in (("IKGEO_MODELS", "models"), ("IKGEO_CACHE", "cache"), ("IKGEO_RESULTS", "results")):
        monkeypatch.setenv(var, str(tmp_path / sub))
    train("ur5", "smoke", device="cpu", progress=False)
    with pytest.warns(UserWarning):  # not a git clone: the history holds the current checkpoint only
        run_history_study("ur5", "smoke", study_parameters=FAST, progress=False)
    with pytest.raises(FileNotFoundError, match="python -m ikgeo width-probe --robot ur5 --preset smoke"):
        run_width_probe("ur5", "smoke", progress=False)
    run = train_probe("ur5", "smoke", device="cpu", progress=False)
    assert run == probe_dir("ur5", "smoke") == tmp_path / "models" / "ur5-smoke-w48"
    meta = json.loads((run / "meta.json").read_text())
    assert meta["model_config"]["width"] == 48 and meta["steps"] == WIDTH_PROBES["smoke"].steps

    res = run_width_probe("ur5", "smoke", progress=False)
    assert json.loads((tmp_path / "results" / "smoke" / "ur5" / "width_probe.json").read_text()) == res
    p = res["params"]
    assert p["probe_parameters"] > p["base_parameters"] and p["study_parameters"] == json.loads(json.dumps(FAST))
    assert p["probe_compute"] == p["probe_parameters"] * p["probe_steps"]
    direct = run_history_study("ur5", "smoke", checkpoints=[Checkpoint(meta["steps"], None, run / "ema.pt",
                                                                       meta["ema_sha256"], None)],
                               study_parameters=FAST, reuse_results=False, write=False, progress=False)
    for row in res["ratios"]:
        match = [r for r in direct["ratios"] if (r["section"], r["family"], r["metric"]) ==
                 (row["section"], row["family"], row["metric"])]
        assert row["probe"] == match[0]["ratio"][0] and len(row["base"]) == len(p["base_steps"]) == 1
    for fam, e in res["intrinsic_dim"].items():
        assert e["exact_targets"]["probe"] == direct["intrinsic_dim"][fam]["exact_targets"][0]
    assert res["verdicts"]["probe"] == direct["verdicts"][0]

    import matplotlib

    matplotlib.use("Agg")
    from ikgeo import plots

    fig = plots.width_probe(res)
    assert len(fig.axes) >= 3 and "48-wide probe" in fig._suptitle.get_text()


def test_width_probe_cli_help_and_bad_robot(capsys):
    from ikgeo.cli import main

    with pytest.raises(SystemExit):
        main(["width-probe", "--help"])
    assert "width_probe.json" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["width-probe", "--robot", "kuka"])
    assert "invalid choice: 'kuka'" in capsys.readouterr().err
