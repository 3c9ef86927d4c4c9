"""Forward kinematics and Jacobians against Pinocchio and finite differences."""

import numpy as np
import pinocchio as pin
import pytest

import ikgeo


def test_attributes(robot):
    assert robot.n == {"ur5": 6, "panda": 7}[robot.name]
    assert robot.lower.shape == robot.upper.shape == (robot.n,)
    assert np.all(robot.lower < robot.upper)
    assert robot.ee_frame in {"tool0", "panda_link8"}


def test_fk_matches_pinocchio(robot, rng):
    q = robot.random_configurations(200, rng)
    p, R = robot.fk(q)
    assert p.shape == (200, 3) and R.shape == (200, 3, 3)
    data = robot.model.createData()
    for i in range(len(q)):
        pin.framesForwardKinematics(robot.model, data, q[i])
        oMf = data.oMf[robot.ee_frame_id]
        np.testing.assert_allclose(p[i], oMf.translation, atol=1e-12)
        np.testing.assert_allclose(R[i], oMf.rotation, atol=1e-12)


def test_jacobian_matches_pinocchio_and_finite_differences(robot, rng):
    q = robot.random_configurations(50, rng)
    J = robot.jacobian(q)
    assert J.shape == (50, 6, robot.n)
    data = robot.model.createData()
    for i in range(5):
        Jp = pin.computeFrameJacobian(robot.model, data, q[i], robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J[i], Jp, atol=1e-12)
    eps = 1e-6
    for j in range(robot.n):
        dq = np.zeros(robot.n)
        dq[j] = eps
        (pp, Rp), (pm, Rm) = robot.fk(q + dq), robot.fk(q - dq)
        v = (pp - pm) / (2 * eps)
        dR = (Rp - Rm) / (2 * eps)
        _, R = robot.fk(q)
        W = dR @ np.swapaxes(R, 1, 2)  # [ω]×
        w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
        np.testing.assert_allclose(J[:, :3, j], v, atol=1e-8)
        np.testing.assert_allclose(J[:, 3:, j], w, atol=1e-8)


def test_single_configuration_keeps_shape(robot):
    p, R = robot.fk(np.zeros(robot.n))
    assert p.shape == (3,) and R.shape == (3, 3)
    assert robot.jacobian(np.zeros(robot.n)).shape == (6, robot.n)


def test_wrap_is_canonical_and_in_limits(robot, rng):
    q = robot.random_configurations(500, rng)
    shifted = q + 2 * np.pi * rng.integers(-2, 3, size=q.shape)
    w = robot.wrap(shifted)
    np.testing.assert_allclose(w, robot.wrap(q), atol=1e-12)
    assert robot.within_limits(w).all()
    np.testing.assert_allclose(np.sin(w), np.sin(q), atol=1e-12)
    np.testing.assert_allclose(np.cos(w), np.cos(q), atol=1e-12)


def test_panda_q6_above_pi_is_kept():
    panda = ikgeo.load_robot("panda")
    q = np.array([[0.1, 0.2, 0.3, -1.0, 0.4, 3.5, 0.5]])
    assert panda.wrap(q - 2 * np.pi)[0, 5] == pytest.approx(3.5)


@pytest.mark.parametrize("bad", ["ur10", "UR5", None, 3])
def test_unknown_robot(bad):
    with pytest.raises(ValueError, match="robot must be one of"):
        ikgeo.load_robot(bad)


def test_bad_configurations(robot):
    with pytest.raises(ValueError, match=rf"shape \(B, {robot.n}\)"):
        robot.fk(np.zeros(robot.n + 1))
    with pytest.raises(ValueError, match="NaN or inf"):
        robot.fk(np.full(robot.n, np.nan))


def test_workspace_bounds_are_the_papers(robot):
    from ikgeo.reference import paper_reference

    ref = paper_reference()["workspace_bounds"][robot.name]
    assert robot.spec.workspace == (ref["r_min"], ref["r_max"], ref["z_min"], ref["z_max"])
