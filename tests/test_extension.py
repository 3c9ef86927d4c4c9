"""A third arm added through the public registry (``ikgeo.register_robot`` / ``IKGEO_PLUGINS``) runs through
kinematics, IK, data, training, the command line and a results page, with no change to the package."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pinocchio as pin
import pytest

import ikgeo
from ikgeo.robots import ROBOTS, RobotSpec, _load, register_robot

SPEC = {
    "name": "ur10",
    "urdf": "ur_description/urdf/ur10_robot.urdf",
    "ee_frame": "tool0",
    "locked_joints": (),
    "workspace": (0.30, 1.10, -0.20, 1.20),
    "colour": "#7A5C12",
    "label": "UR10",
}
PLUGIN = f"""
from ikgeo import RobotSpec, register_robot

register_robot(RobotSpec(**{SPEC!r}), replace=True)
"""


def _unregister(name):
    ROBOTS.pop(name, None)
    _load.cache_clear()


@pytest.fixture
def ur10():
    yield register_robot(RobotSpec(**SPEC), replace=True)
    _unregister("ur10")


@pytest.fixture
def plugin_env(tmp_path, monkeypatch):
    """A plugin module on PYTHONPATH named in IKGEO_PLUGINS, and models/cache/results under tmp_path."""
    (tmp_path / "ikgeo_test_ur10.py").write_text(textwrap.dedent(PLUGIN))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    monkeypatch.setenv("IKGEO_PLUGINS", "ikgeo_test_ur10")
    for var, sub in (("IKGEO_MODELS", "models"), ("IKGEO_CACHE", "cache"), ("IKGEO_RESULTS", "results")):
        monkeypatch.setenv(var, str(tmp_path / sub))
    return tmp_path


def test_registered_arm_matches_pinocchio_and_solves_ik(ur10):
    rng = np.random.default_rng(3)
    q = ur10.random_configurations(20, rng)
    p, R = ur10.fk(q)
    data = ur10.model.createData()
    for i in range(3):
        pin.framesForwardKinematics(ur10.model, data, q[i])
        oMf = data.oMf[ur10.ee_frame_id]
        assert np.allclose(oMf.translation, p[i], atol=1e-12) and np.allclose(oMf.rotation, R[i], atol=1e-12)
    h = 1e-6  # Jacobian against central differences of the position rows
    dq = np.eye(ur10.n) * h
    fd = np.stack([(ur10.fk(q[:1] + dq[j])[0] - ur10.fk(q[:1] - dq[j])[0])[0] / (2 * h) for j in range(ur10.n)], axis=1)
    assert np.allclose(ur10.jacobian(q[:1])[0, :3], fd, atol=1e-6)
    Q, owner = ur10.ik_batch(p, R)
    pp, RR = ur10.fk(Q)
    assert np.abs(pp - p[owner]).max() < 1e-9 and np.abs(RR - R[owner]).max() < 1e-9
    for i in range(len(q)):  # the configuration each pose came from is among its branches
        diff = np.angle(np.exp(1j * (Q[owner == i] - q[i])))
        assert np.abs(diff).max(axis=1).min() < 1e-6


def test_registration_refuses_bad_specs_and_leaves_nothing_behind(ur10):
    with pytest.raises(ValueError, match="already registered"):
        register_robot(RobotSpec(**SPEC))
    with pytest.raises(ValueError, match="other than 'all'"):
        register_robot(RobotSpec(**{**SPEC, "name": "all"}))
    with pytest.raises(ValueError, match="not in"):
        register_robot(RobotSpec(**{**SPEC, "name": "ur10_bad", "ee_frame": "no_such_frame"}))
    panda = ROBOTS["panda"]
    with pytest.raises(NotImplementedError, match="no analytic IK for redundant arm"):
        register_robot(RobotSpec(**{**panda.__dict__, "name": "panda_copy"}))
    assert "ur10_bad" not in ROBOTS and "panda_copy" not in ROBOTS
    with pytest.raises(ValueError, match="robot must be one of"):
        ikgeo.load_robot("panda_copy")


def test_registered_arm_trains_and_renders_a_results_page(ur10, plugin_env):
    from ikgeo import book
    from ikgeo.diffusion.train import train

    train("ur10", "smoke", device="cpu", progress=False)
    paths = book.execute(
        ["intrinsic_dimension"],
        ["ur10"],
        "smoke",
        out_dir=plugin_env / "book",
        progress=False,
        parameters={"baseline_samples": 20, "t": 10, "K": 30},
    )
    assert paths[0].name == "intrinsic_dimension_ur10.ipynb"
    res = json.loads((plugin_env / "results" / "smoke" / "ur10" / "intrinsic_dim.json").read_text())
    ids = {f: e["analytic_id"] for f, e in res["families"].items()}
    assert ids == {
        "plane": 5,
        "line": 4,
        "position": 3,
        "orientation": 3,
        "plane+orientation": 2,
        "line+orientation": 2,
        "se3": 0,
    }  # a 6-joint arm: n − k, as for the UR5
    page = paths[0].read_text()
    assert "UR10" in page and "Traceback" not in page


def test_command_line_accepts_a_plugin_arm(plugin_env):
    cmd = [sys.executable, "-m", "ikgeo", "families", "--robot", "ur10"]
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=plugin_env, check=False)
    assert out.returncode == 0, out.stderr
    assert "ID UR10" in out.stdout
    env = {k: v for k, v in os.environ.items() if k != "IKGEO_PLUGINS"}
    bare = subprocess.run(cmd, capture_output=True, text=True, cwd=plugin_env, env=env, check=False)
    assert bare.returncode == 2 and "invalid choice: 'ur10'" in bare.stderr
