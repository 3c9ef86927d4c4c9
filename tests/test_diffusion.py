"""Diffusion: schedule, network size, exact-ε DDIM inversion, encoding, training and resume."""

import dataclasses

import numpy as np
import pytest
import torch

import ikgeo
from ikgeo.diffusion import Normalizer, Schedule, decode_from, invert, load_model, sample
from ikgeo.diffusion.evaluate import sample_targets
from ikgeo.diffusion.train import StratifiedSampler, train


class GaussianEps(torch.nn.Module):
    """Exact ε for data x0 ~ N(μ, diag σ²) under the VP forward process."""

    def __init__(self, mu, sigma, schedule):
        super().__init__()
        self.mu, self.var, self.schedule, self.dim = mu, sigma**2, schedule, len(mu)

    def forward(self, x, t, c):
        ab = self.schedule.alpha_bar_at(t, x.dtype)
        return (1 - ab).sqrt() * (x - ab.sqrt() * self.mu) / (ab * self.var + 1 - ab)


def test_schedule_shape_and_monotone():
    s = Schedule()
    assert s.betas.shape == s.alpha_bar.shape == (100,) and s.betas.dtype == np.float64
    assert np.all(np.diff(s.betas) > 0) and np.all(np.diff(s.alpha_bar) < 0)
    assert 1e-4 < s.betas[0] < 1e-4 + 0.003 * (2e-2 - 1e-4) and 2e-2 - 0.003 * (2e-2 - 1e-4) < s.betas[-1] < 2e-2
    assert 0 < s.alpha_bar[-1] < s.alpha_bar[0] < 1
    assert s.alpha_bar[-1] == pytest.approx(0.363, abs=0.01)  # x_T keeps signal amplitude √0.363 ≈ 0.6


def test_paper_denoiser_has_25_6M_parameters():
    for robot in ("ur5", "panda"):
        n = sum(p.numel() for p in ikgeo.build_denoiser(robot, "paper").parameters())
        assert abs(n - 25.6e6) <= 0.01 * 25.6e6


def test_denoiser_shapes():
    net = ikgeo.build_denoiser("panda", "smoke")
    out = net(torch.zeros(5, 14), torch.arange(5), torch.zeros(5, 15))
    assert out.shape == (5, 14) and out.dtype == torch.float32


def test_exact_eps_inversion_round_trip():
    s = Schedule()
    g = torch.Generator().manual_seed(0)
    mu = torch.randn(6, generator=g, dtype=torch.float64)
    sigma = torch.rand(6, generator=g, dtype=torch.float64) * 1.3 + 0.2
    model = GaussianEps(mu, sigma, s)
    x0 = mu + sigma * torch.randn(64, 6, generator=g, dtype=torch.float64)
    c = torch.zeros(64, 15, dtype=torch.float64)
    for t_bar in (99, 50, 10):
        errors = []
        for refine in (0, 1, 2):
            latent = invert(model, s, x0, c, t_bar, refine=refine)
            assert latent.shape == x0.shape and latent.dtype == x0.dtype
            errors.append((decode_from(model, s, latent, c, t_bar) - x0).abs().max().item())
        assert errors[2] < 1e-3 and errors[2] < errors[1] < errors[0], (t_bar, errors)
        assert errors[0] < 0.05  # the paper's eq. ddim_inv alone: a small drift
    # DDIM from the true marginal of x_{T-1} lands on the data distribution; from N(0, I) it does
    # not: ᾱ_{T-1} ≈ 0.363, so x_{T-1} still carries √0.363 ≈ 0.6 of the signal (the prior mismatch)
    c = torch.zeros(4000, 15, dtype=torch.float64)
    ab = float(s.alpha_bar[-1])
    x_T = ab**0.5 * mu + (ab * sigma**2 + 1 - ab).sqrt() * torch.randn(4000, 6, generator=g, dtype=torch.float64)
    xs = decode_from(model, s, x_T, c, s.T - 1)
    assert torch.allclose(xs.mean(0), mu, atol=0.1) and torch.allclose(xs.std(0), sigma, atol=0.1)
    xs = sample(model, s, c, generator=g)
    assert (xs.mean(0) - mu).abs().max() > 0.3


def test_invert_rejects_bad_t_bar():
    s = Schedule()
    with pytest.raises(ValueError, match="t_bar must be in 0…99"):
        invert(GaussianEps(torch.zeros(2), torch.ones(2), s), s, torch.zeros(1, 2), torch.zeros(1, 15), 100)


def test_encode_decode_round_trip(robot, rng):
    q = robot.random_configurations(100, rng)
    norm = Normalizer.fit(q)
    x = norm.encode(q)
    assert x.shape == (100, 2 * robot.n) and x.dtype == torch.float32
    np.testing.assert_allclose(x.mean(0).numpy(), 0, atol=1e-5)
    back = norm.decode(x.double()).numpy()
    np.testing.assert_allclose(np.sin(back), np.sin(q), atol=1e-6)
    np.testing.assert_allclose(np.cos(back), np.cos(q), atol=1e-6)


def test_stratified_sampler_balances_families():
    family = np.repeat(np.arange(7), [1000, 10, 500, 3, 50, 70, 700])
    s = StratifiedSampler(family, 700, torch.Generator().manual_seed(0))
    counts = np.bincount(family[s().numpy()], minlength=7)
    assert np.all(counts == 100)
    s = StratifiedSampler(family, 64, torch.Generator().manual_seed(0))
    total = sum(np.bincount(family[s().numpy()], minlength=7) for _ in range(7))
    assert np.all(total == 64)


@pytest.fixture
def models(tmp_path, monkeypatch):
    monkeypatch.setenv("IKGEO_MODELS", str(tmp_path / "models"))
    monkeypatch.setenv("IKGEO_CACHE", str(tmp_path / "cache"))
    return tmp_path / "models"


def test_resume_without_state_warns_before_replacing_weights(models, tmp_path):
    run = train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "run", steps=2)
    (run / "resume.pt").unlink()  # what a committed, finished run looks like
    with pytest.warns(UserWarning, match="resume.pt does not exist"):
        train("ur5", "smoke", device="cpu", progress=False, out_dir=run, steps=2, resume=True)


def test_resume_gives_same_weights(models, tmp_path):
    full = train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "full")
    part = train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "part", steps=20)
    assert torch.load(part / "resume.pt", weights_only=False)["step"] == 20
    # the resumed run continues to the preset's 40 steps
    part = train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "part", resume=True)
    a = torch.load(full / "ema.pt", weights_only=False)["state_dict"]
    b = torch.load(part / "ema.pt", weights_only=False)["state_dict"]
    for k in a:
        assert torch.equal(a[k], b[k]), k
    lines = (part / "loss.csv").read_text().splitlines()
    assert lines[0] == "step,loss,lr" and [int(r.split(",")[0]) for r in lines[1:]] == [10, 20, 30, 40]


def test_resume_continues_a_shorter_version_of_the_schedule(models, tmp_path):
    """A run extended by a warm restart continues the state its shorter schedule wrote and ends with the
    weights of an uninterrupted run of the extended schedule; a state of any other preset is refused."""
    import dataclasses
    import shutil

    smoke = ikgeo.get_preset("smoke")
    cosine = dataclasses.replace(smoke.train, lr_schedule="cosine", lr_warmup=5, lr_final_frac=0.05)
    short = dataclasses.replace(smoke, train=dataclasses.replace(cosine, steps=20))
    long = dataclasses.replace(smoke, train=dataclasses.replace(cosine, steps=40, restarts=((20, 5e-4),)))
    full = train("ur5", long, device="cpu", progress=False, out_dir=tmp_path / "full")
    part = train("ur5", short, device="cpu", progress=False, out_dir=tmp_path / "part")
    shutil.copytree(part, tmp_path / "other")
    part = train("ur5", long, device="cpu", progress=False, out_dir=part, resume=True)
    assert torch.load(part / "resume.pt", weights_only=False)["step"] == 40
    a = torch.load(full / "ema.pt", weights_only=False)["state_dict"]
    b = torch.load(part / "ema.pt", weights_only=False)["state_dict"]
    for k in a:
        assert torch.equal(a[k], b[k]), k
    batch = dataclasses.replace(long, train=dataclasses.replace(long.train, batch=32))  # not a shorter version
    with pytest.raises(ValueError, match="different run"):
        train("ur5", batch, device="cpu", progress=False, out_dir=tmp_path / "other", resume=True)


def test_relabelled_run_resumes_the_state_it_was_trained_as(models, tmp_path):
    """A run trained under another identity (the width probe) and relabelled by its meta.json's ``trained_as``
    continues that state, keeps the record, and ends with the weights of an uninterrupted run; a state under
    an identity the meta.json does not record is still refused."""
    import json
    import shutil

    full = train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "full")
    part = train(
        "ur5",
        "smoke",
        device="cpu",
        progress=False,
        out_dir=tmp_path / "part",
        steps=20,
        identity_extra={"width_probe": "as trained"},
    )
    shutil.copytree(part, tmp_path / "other")
    with pytest.raises(ValueError, match="different run"):
        train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "other", resume=True)
    meta = json.loads((part / "meta.json").read_text())
    old = {k: meta[k] for k in ("robot", "preset", "preset_hash", "data_key", "width_probe")}
    del meta["width_probe"]  # relabelled: the identity of the smoke preset's own run
    meta["trained_as"] = {"identity": old, "note": "relabelled"}
    (part / "meta.json").write_text(json.dumps(meta))
    (tmp_path / "other" / "meta.json").write_text(json.dumps({**meta, "preset_hash": "0" * 16}))
    with pytest.raises(ValueError, match="different run"):  # relabelled to another preset: still refused
        train("ur5", "smoke", device="cpu", progress=False, out_dir=tmp_path / "other", resume=True)
    train("ur5", "smoke", device="cpu", progress=False, out_dir=part, steps=30, resume=True)
    train("ur5", "smoke", device="cpu", progress=False, out_dir=part, resume=True)  # a second leg
    a = torch.load(full / "ema.pt", weights_only=False)["state_dict"]
    b = torch.load(part / "ema.pt", weights_only=False)["state_dict"]
    for k in a:
        assert torch.equal(a[k], b[k]), k
    meta = json.loads((part / "meta.json").read_text())
    assert meta["steps"] == 40 and meta["trained_as"]["identity"] == old and "width_probe" not in meta


def test_per_robot_runs_of_a_preset():
    """The cpu preset's Franka run sets its own network and cuts the schedule; the UR5's is the preset's own."""
    from ikgeo.paths import run_dir
    from ikgeo.presets import content_hash

    cpu = ikgeo.get_preset("cpu")
    ur5, panda = cpu.for_robot("ur5"), cpu.for_robot("panda")
    assert (ur5.model, ur5.train, ur5.robot_runs) == (cpu.model, cpu.train, ())
    assert content_hash(ur5) == content_hash(dataclasses.replace(cpu, robot_runs=()))  # omitted while empty
    assert panda.model.width == 384 and panda.train == cpu.train.cut_at(panda.train.steps)
    assert run_dir("ur5", cpu).name == "ur5-cpu" and run_dir("panda", cpu).name == "panda-cpu-w384"
    assert (
        ikgeo.build_denoiser("panda", "cpu").config.width == 384
        and ikgeo.build_denoiser("ur5", "cpu").config.width == 256
    )


def test_trained_model_loads_and_uses_condition(models):
    train("ur5", "smoke", device="cpu", progress=False)
    tm = load_model("ur5", "smoke")
    assert tm.step == 40
    ur5 = ikgeo.load_robot("ur5")
    q = ur5.random_configurations(2, np.random.default_rng(0))
    (p, R) = ur5.fk(q)
    c1 = ikgeo.Constraint("se3", p[0], R[0]).encode(ur5)
    c2 = ikgeo.Constraint("se3", p[0], R[1]).encode(ur5)
    x = torch.zeros(1, 12)
    t = torch.tensor([10])
    e1 = tm.denoiser(x, t, torch.as_tensor(c1[None], dtype=torch.float32))
    e2 = tm.denoiser(x, t, torch.as_tensor(c2[None], dtype=torch.float32))
    assert (e1 - e2).abs().max() > 1e-6  # R* reaches the prediction
    qs = sample_targets(tm.denoiser, tm.normalizer, tm.schedule, np.stack([c1, c2]), 1, 0)
    assert qs.shape == (2, 1, 6) and np.all(np.abs(qs) <= np.pi)


def test_missing_checkpoint_names_the_command(models):
    with pytest.raises(FileNotFoundError, match="python -m ikgeo train --robot panda --preset smoke"):
        load_model("panda", "smoke")


def test_bad_training_arguments(models):
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        train("ur5", "smoke", steps=0, progress=False)
    with pytest.raises(ValueError, match="preset must be one of"):
        train("ur5", "huge", progress=False)
    with pytest.raises(ValueError, match="device"):
        train("ur5", "smoke", device="cuda:7" if not torch.cuda.is_available() else "tpu", progress=False)


def test_cli_train_and_samples_at_smoke(models, tmp_path, monkeypatch):
    import json

    from ikgeo import cli

    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path / "results"))
    assert cli.main(["train", "--robot", "panda", "--preset", "smoke", "--quiet"]) == 0
    assert cli.main(["samples", "--robot", "panda", "--preset", "smoke", "--samples", "2", "--quiet"]) == 0
    report = json.loads((tmp_path / "results" / "smoke" / "panda" / "samples.json").read_text())
    fams = report["families"]
    assert fams["plane"]["orn_deg"] is None and fams["orientation"]["pos_mm"] is None
    assert fams["se3"]["pos_mm"] > 0 and fams["se3"]["paper_pos_mm"] == 12.0


def test_run_retrain_refreshes_samples_table(models, tmp_path, monkeypatch):
    """`run --retrain` measures the new checkpoint's samples.json before the pages run: the summary and the
    training history read it, and no page writes it."""
    import json

    from ikgeo import book, cli

    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path / "results"))
    executed = []
    monkeypatch.setattr(book, "execute", lambda *a, **k: executed.append(a) or [])
    assert cli.main(["run", "--retrain", "--robot", "ur5", "--preset", "smoke", "--no-build"]) == 0
    report = json.loads((tmp_path / "results" / "smoke" / "ur5" / "samples.json").read_text())
    assert report["checkpoint_step"] == 40 and report["robot"] == "ur5" and executed


def test_warm_restart_schedule_keeps_the_first_cycle():
    """A restart appended to a cosine schedule leaves every earlier step's lr (and the preset hash
    of schedules without restarts) unchanged, and starts a new warm-up + decay at its step."""
    import dataclasses

    from ikgeo.config import TrainConfig, _hash_payload, content_hash

    base = TrainConfig(steps=600, lr=1e-3, lr_schedule="cosine", lr_warmup=10, lr_final_frac=0.05)
    ext = dataclasses.replace(base, steps=1000, restarts=((600, 3e-4),))
    assert [base.lr_at(s) for s in range(600)] == [ext.lr_at(s) for s in range(600)]
    assert ext.lr_at(609) == pytest.approx(3e-4) and ext.lr_at(999) == pytest.approx(0.05 * 3e-4, rel=1e-3)
    assert max(ext.lr_at(s) for s in range(600, 1000)) == pytest.approx(3e-4)
    assert content_hash(base) != content_hash(ext)
    assert "restarts" not in _hash_payload(base) and "restarts" in _hash_payload(ext)  # old hashes unchanged
    for bad in (((0, 1e-3),), ((700, 1e-3), (650, 1e-3)), ((1000, 1e-3),)):
        with pytest.raises(ValueError, match="restarts"):
            dataclasses.replace(ext, restarts=bad)
    with pytest.raises(ValueError, match="restarts"):
        TrainConfig(restarts=((10, 1e-3),))  # constant schedule


def test_low_t_emphasis_is_validated_and_cut_with_its_cycle():
    """``low_t`` leaves the hash of configs without it unchanged, is refused out of range, and a schedule cut
    at or before its start step drops it (so a state saved there continues under the extended preset)."""
    import dataclasses

    from ikgeo.config import TrainConfig, _hash_payload

    base = TrainConfig(steps=600, lr=1e-3, lr_schedule="cosine", lr_warmup=10, lr_final_frac=0.05)
    ext = dataclasses.replace(base, steps=1000, restarts=((600, 3e-4),), low_t=(600, 30, 0.5))
    assert "low_t" not in _hash_payload(base) and "low_t" in _hash_payload(ext)
    assert ext.cut_at(600) == base and ext.cut_at(1000) == ext
    for bad in ((1000, 30, 0.5), (0, 0, 0.5), (0, 30, 0.0), (0, 30, 1.5)):
        with pytest.raises(ValueError, match="low_t"):
            dataclasses.replace(ext, low_t=bad)


def test_low_t_beyond_the_schedule_is_refused_before_any_work(tmp_path):
    """A ``t_max`` above the schedule's T would index past ᾱ; train() names the parameter and T instead,
    and leaves no run directory behind."""
    import dataclasses

    from ikgeo.diffusion.train import train
    from ikgeo.presets import SMOKE_TRAIN, get_preset

    T = get_preset("smoke").diffusion.T
    cfg = dataclasses.replace(SMOKE_TRAIN, low_t=(0, T + 1, 0.5))
    with pytest.raises(ValueError, match=rf"low_t.*T = {T}"):
        train("ur5", "smoke", train_config=cfg, out_dir=tmp_path / "run", progress=False)
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_committed_cpu_checkpoint_matches_the_cpu_preset(robot):
    """The committed checkpoint the book reads was trained by the cpu preset as the code states it
    (same preset hash, full step count, same training set) and its weights are the ones its run recorded."""
    import hashlib
    import json

    from ikgeo import data as data_mod
    from ikgeo.paths import run_dir
    from ikgeo.presets import content_hash

    preset = ikgeo.get_preset("cpu").for_robot(robot)  # the Franka's run has its own network and schedule cut
    folder = run_dir(robot, ikgeo.get_preset("cpu"))
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["preset_hash"] == content_hash(preset), "models/README.md, 'Continuing a run', says how to extend"
    assert meta["steps"] == preset.train.steps
    assert meta["data_key"] == data_mod.dataset_key(robot, preset, "train", preset.seed)
    assert hashlib.sha256((folder / "ema.pt").read_bytes()).hexdigest() == meta["ema_sha256"]
    assert meta["model_config"] == dataclasses.asdict(preset.model)
    assert meta["train_config"] == json.loads(json.dumps(dataclasses.asdict(preset.train)))
