"""Analytic IK: FK residuals, completeness, and agreement with solvers this project did not write."""

import frankik
import numpy as np
import pytest
import ur_analytic_ik
from conftest import sigma_min, wrap_diff

import ikgeo

N_POSES = 1000


def _poses(robot, rng, count=N_POSES):
    q = robot.random_configurations(count, rng)
    p, R = robot.fk(q)
    return q, p, R


def _homogeneous(p, R):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def test_every_solution_reaches_its_pose(robot, rng):
    _, p, R = _poses(robot, rng)
    Q, idx = robot.ik_batch(p, R)
    assert Q.shape[1] == robot.n and len(Q) >= N_POSES  # the generating branch at least, mostly more
    pq, Rq = robot.fk(Q)
    assert np.abs(pq - p[idx]).max() <= 1e-9
    assert np.linalg.norm(np.swapaxes(Rq, 1, 2) @ R[idx] - np.eye(3), axis=(1, 2)).max() <= 1e-8
    assert robot.within_limits(Q, tol=0).all()
    np.testing.assert_array_equal(robot.wrap(Q), Q)  # already canonical


def test_generating_configuration_is_found(robot, rng):
    q, p, R = _poses(robot, rng, 3 * N_POSES)
    q = q[sigma_min(robot, q) > 0.05][:N_POSES]
    assert len(q) == N_POSES
    p, R = robot.fk(q)
    q7 = q[:, robot.spec.redundant_joint] if robot.spec.redundant_joint is not None else None
    Q, idx = robot.ik_batch(p, R, q7=q7)
    best = np.full(len(q), np.inf)
    np.minimum.at(best, idx, np.abs(wrap_diff(Q, q[idx])).max(axis=1))
    assert best.max() < 1e-6


def test_panda_sweep_covers_q7_grid(rng):
    panda = ikgeo.load_robot("panda")
    grid = panda.solver.q7_grid
    assert len(grid) == 50 and grid[0] == panda.lower[6] and grid[-1] == panda.upper[6]
    _, p, R = _poses(panda, rng, 20)
    Q = panda.ik(p[0], R[0])
    assert set(np.round(Q[:, 6], 12)) <= set(np.round(grid, 12))
    assert len(set(np.round(Q[:, 6], 12))) >= 3  # the self-motion spans several grid values


def test_ur5_matches_ur_analytic_ik(rng):
    ur5 = ikgeo.load_robot("ur5")
    q, p, R = _poses(ur5, rng)
    # ur-analytic-ik's base frame is the DH base; find the constant map from ours, then check it is constant
    base = np.asarray(ur_analytic_ik.ur5.forward_kinematics(*q[0])) @ np.linalg.inv(_homogeneous(p[0], R[0]))
    for i in range(1, 20):
        np.testing.assert_allclose(
            np.asarray(ur_analytic_ik.ur5.forward_kinematics(*q[i])), base @ _homogeneous(p[i], R[i]), atol=1e-9
        )
    Q, idx = ur5.ik_batch(p, R)
    for i in range(N_POSES):
        theirs = np.asarray(ur_analytic_ik.ur5.inverse_kinematics(base @ _homogeneous(p[i], R[i]))).reshape(-1, 6)
        theirs = theirs[np.isfinite(theirs).all(axis=1)]
        ours = Q[idx == i]
        assert len(theirs) == len(ours), f"pose {i}: {len(theirs)} vs {len(ours)} branches"
        d = np.abs(wrap_diff(theirs[:, None, :], ours[None, :, :])).max(axis=2)
        assert d.min(axis=1).max() < 1e-6 and d.min(axis=0).max() < 1e-6


def test_panda_matches_frankik_at_fixed_q7(rng):
    """frankik (He & Liu's closed form) against ours at q7 fixed, away from singularities.

    frankik's ``ik_full`` is known to miss branches with a nearly straight elbow (measured:
    ~13 % of poses lose their generating branch, mostly q4 > −0.46), and its fallback at
    q1 = q2 = 0 sometimes returns configurations that miss the pose by decimetres. So:
    every frankik solution that does reach the pose must be one of ours, the sets must agree on most poses, and each extra
    solution of ours must truly solve the pose (checked with FK).
    """
    panda = ikgeo.load_robot("panda")
    q, _, _ = _poses(panda, rng, 3 * N_POSES)
    q = q[sigma_min(panda, q) > 0.05][:N_POSES]
    p, R = panda.fk(q)
    Q, idx = panda.ik_batch(p, R, q7=q[:, 6])
    agree = wrong = 0
    for i in range(N_POSES):
        theirs = frankik.ik_full(_homogeneous(p[i], R[i]), None, q[i, 6])
        theirs = panda.wrap(theirs[np.isfinite(theirs).all(axis=1)])
        theirs = theirs[panda.within_limits(theirs)]
        if len(theirs):  # its singular-case fallback (q1 = q2 = 0) can return non-solutions: drop them
            pt, Rt = panda.fk(theirs)
            exact = (np.abs(pt - p[i]).max(axis=1) < 1e-9) & (np.abs(Rt - R[i]).max(axis=(1, 2)) < 1e-8)
            wrong += int((~exact).sum())
            theirs = theirs[exact]
        ours = Q[idx == i]
        if len(theirs):
            d = np.abs(wrap_diff(theirs[:, None, :], ours[None, :, :])).max(axis=2)
            assert d.min(axis=1).max() < 1e-6, f"pose {i}: frankik has a solution we lack"
            agree += len(theirs) == len(ours)
    assert agree >= 0.8 * N_POSES
    assert wrong <= 0.02 * N_POSES


def test_panda_matches_eaik_at_fixed_q7(rng):
    """EAIK on the 6R chain left when q7 is locked gives the same sets as our closed form."""
    from ikgeo.ik import eaik_raw, eaik_solver

    panda = ikgeo.load_robot("panda")
    q, p, R = _poses(panda, rng, 300)
    for q7 in (-2.5, 0.3, 2.8):
        Q, idx = panda.ik_batch(p, R, q7=q7)
        Qe, ls, ie = eaik_raw(eaik_solver(panda, (6, q7)), [_homogeneous(p[i], R[i]) for i in range(len(p))], 1)
        Qe, ie = panda.wrap(Qe[~ls]), ie[~ls]
        ok = panda.within_limits(Qe)
        Qe, ie = Qe[ok], ie[ok]
        for i in range(len(p)):
            a, b = Q[idx == i], Qe[ie == i]
            assert len(a) == len(b), f"q7={q7}, pose {i}: {len(a)} vs {len(b)}"
            if len(a):
                d = np.abs(wrap_diff(a[:, None], b[None])).max(axis=2)
                assert d.min(axis=1).max() < 1e-6 and d.min(axis=0).max() < 1e-6


def test_panda_dh_table_matches_urdf():
    from ikgeo import ik_panda

    ik_panda.check_against(ikgeo.load_robot("panda"))  # raises on a mismatch


def test_unreachable_pose_gives_empty(robot):
    Q = robot.ik(np.array([5.0, 0.0, 0.0]), np.eye(3))
    assert Q.shape == (0, robot.n)
    Q, idx = robot.ik_batch(np.array([[5.0, 0, 0], [0, 0, 9.0]]), np.stack([np.eye(3)] * 2))
    assert Q.shape == (0, robot.n) and idx.shape == (0,)


def test_bad_pose_input(robot):
    with pytest.raises(ValueError, match="NaN or inf"):
        robot.ik(np.array([np.nan, 0, 0]), np.eye(3))
    with pytest.raises(ValueError, match="not a rotation matrix"):
        robot.ik(np.array([0.3, 0, 0.3]), 2 * np.eye(3))
    with pytest.raises(ValueError, match=r"R must have shape"):
        robot.ik(np.array([0.3, 0, 0.3]), np.eye(4))
    with pytest.raises(ValueError, match=r"p must have shape"):
        robot.ik(np.zeros(4), np.eye(3))
    with pytest.raises(ValueError, match="same batch size"):
        robot.ik_batch(np.zeros((2, 3)), np.stack([np.eye(3)] * 3))
    with pytest.raises(ValueError, match="NaN or inf"):
        robot.ik(np.array([0.3, 0, 0.3]), np.full((3, 3), np.inf))


def test_q7_only_for_redundant_arm():
    with pytest.raises(ValueError, match="q7 applies to a redundant arm"):
        ikgeo.load_robot("ur5").ik(np.array([0.4, 0.1, 0.3]), np.eye(3), q7=0.0)
