"""Constraint families: residual Jacobians, ranks, intrinsic dimensions and the condition vector."""

import numpy as np
import pytest

import ikgeo
from ikgeo.constraints import pose_errors
from ikgeo.reference import paper_reference


def _on_manifold(robot, family, rng, count=40):
    """A constraint built from the FK of q[0], and configurations q (count,n)."""
    q = robot.random_configurations(count, rng)
    p, R = robot.fk(q[0])
    return ikgeo.Constraint(family, p, R), q


def test_families_match_selection_table():
    assert list(ikgeo.FAMILIES) == [
        "plane",
        "line",
        "position",
        "orientation",
        "plane+orientation",
        "line+orientation",
        "se3",
    ]
    ref = paper_reference()["constraint_definitions"]
    for name, fam in ikgeo.FAMILIES.items():
        assert "".join(map(str, fam.m[:3])) + "|" + "".join(map(str, fam.m[3:])) == ref[name]["m"]
        assert fam.k == ref[name]["k"]


@pytest.mark.parametrize("family", list(ikgeo.FAMILIES))
def test_jacobian_matches_finite_differences(robot, family, rng):
    c, q = _on_manifold(robot, family, rng)
    D = c.jacobian(robot, q)
    assert D.shape == (len(q), c.k, robot.n)
    assert c.residual(robot, q).shape == (len(q), c.k)
    eps = 1e-6
    cols = []
    for j in range(robot.n):
        dq = np.zeros(robot.n)
        dq[j] = eps
        cols.append((c.residual(robot, q + dq) - c.residual(robot, q - dq)) / (2 * eps))
    Dfd = np.stack(cols, axis=-1)
    # away from the log map's cut locus (angle near π), where the residual itself jumps
    _, orn = c.errors(robot, q)
    ok = ~(orn > 170)
    err = np.abs(D - Dfd)[ok].max()
    assert err <= 1e-5 * np.abs(Dfd[ok]).max()


@pytest.mark.parametrize("family", list(ikgeo.FAMILIES))
def test_zero_residual_and_error_on_manifold(robot, family, rng):
    c, q = _on_manifold(robot, family, rng)
    assert np.abs(c.residual(robot, q[0])).max() < 1e-12
    pos, orn = c.errors(robot, q[:1])
    fam = ikgeo.FAMILIES[family]
    assert np.isnan(pos[0]) == (not fam.position_axes)
    assert np.isnan(orn[0]) == (fam.orientation_mode == "none")
    assert np.nan_to_num(pos[0]) < 1e-9 and np.nan_to_num(orn[0]) < 1e-6


def test_intrinsic_dimensions_reproduce_paper_table(robot, rng):
    """n − rank Dh_c at on-manifold configurations equals Table tab:constraints."""
    reported = paper_reference()["intrinsic_dimension"][robot.name]
    q = robot.random_configurations(30, rng)
    p, R = robot.fk(q)
    for name in ikgeo.FAMILIES:
        ranks = [
            np.linalg.matrix_rank(ikgeo.Constraint(name, p[i], R[i]).jacobian(robot, q[i]), tol=1e-6)
            for i in range(len(q))
        ]
        computed = robot.n - int(np.median(ranks))
        assert computed == reported[name], name
        assert computed == ikgeo.FAMILIES[name].intrinsic_dimension(robot.n)


def test_errors_units(rng):
    ur5 = ikgeo.load_robot("ur5")
    q = ur5.random_configurations(1, rng)
    p, R = ur5.fk(q[0])
    c = ikgeo.Constraint("se3", p + np.array([0.003, -0.004, 0.0]), R)
    pos, orn = c.errors(ur5, q)
    assert pos[0] == pytest.approx(5.0, abs=1e-9)  # mm
    from scipy.spatial.transform import Rotation

    c = ikgeo.Constraint("orientation", p, R @ Rotation.from_rotvec([0, 0, np.radians(7)]).as_matrix())
    assert c.errors(ur5, q)[1][0] == pytest.approx(7.0, abs=1e-9)  # degrees
    # line+orientation ignores rotation about e_z but sees a tilt of the z axis
    c = ikgeo.Constraint("line+orientation", p, R @ Rotation.from_rotvec([0, 0, 1.0]).as_matrix())
    assert c.errors(ur5, q)[1][0] == pytest.approx(0.0, abs=1e-6)
    c = ikgeo.Constraint("line+orientation", p, R @ Rotation.from_rotvec([np.radians(3), 0, 0]).as_matrix())
    assert c.errors(ur5, q)[1][0] == pytest.approx(3.0, abs=1e-9)


def test_tangent_projector(robot, rng):
    c, q = _on_manifold(robot, "position", rng, count=5)
    P = c.tangent_projector(robot, q)
    np.testing.assert_allclose(P @ P, P, atol=1e-10)
    np.testing.assert_allclose(np.trace(P, axis1=1, axis2=2), robot.n - 3, atol=1e-9)
    np.testing.assert_allclose(c.jacobian(robot, q) @ P, 0, atol=1e-10)


def test_condition_vector(robot, rng):
    q = robot.random_configurations(1, rng)
    p, R = robot.fk(q[0])
    for name, fam in ikgeo.FAMILIES.items():
        v = ikgeo.Constraint(name, p, R).encode(robot)
        assert v.shape == (15,)
        np.testing.assert_array_equal(v[9:], fam.m)
        for axis in range(3):
            assert (v[axis] == 0) == (fam.m[axis] == 0) or p[axis] == 0
        assert np.any(v[3:9] != 0) == (fam.orientation_mode != "none")
    v = ikgeo.Constraint("se3", p, R).encode(robot)
    np.testing.assert_allclose(v[3:6], R[:, 0])
    np.testing.assert_allclose(v[6:9], R[:, 1])
    r_min, r_max, z_min, z_max = robot.spec.workspace
    assert v[0] == pytest.approx(p[0] / r_max)
    assert v[2] == pytest.approx((p[2] - 0.5 * (z_min + z_max)) / (0.5 * (z_max - z_min)))


@pytest.mark.parametrize("bad", ["pose", "SE3", 7, -1, None])
def test_unknown_family(bad):
    with pytest.raises(ValueError, match="family must be one of"):
        ikgeo.Constraint(bad, np.zeros(3), np.eye(3))


def test_bad_target():
    with pytest.raises(ValueError, match="NaN or inf"):
        ikgeo.Constraint("plane", np.array([0, 0, np.nan]), np.eye(3))
    with pytest.raises(ValueError, match="not a rotation matrix"):
        ikgeo.Constraint("plane", np.zeros(3), np.diag([1.0, 1.0, -1.0]))


class _PoseRobot:
    """A stand-in robot whose FK returns one fixed pose, to probe residual rows directly."""

    n = 1

    def __init__(self, p, R):
        self.p, self.R = p, R

    def fk(self, q):
        return np.repeat(self.p[None], len(q), 0), np.repeat(self.R[None], len(q), 0)


@pytest.mark.parametrize("family", list(ikgeo.FAMILIES))
def test_residual_labels_name_the_rows(family):
    """Moving the pose along what a label names moves that residual row, and only that one."""
    from scipy.spatial.transform import Rotation

    fam = ikgeo.FAMILIES[family]
    R_star = Rotation.from_euler("xyz", [0.3, -0.5, 1.1]).as_matrix()
    p_star = np.array([0.2, -0.1, 0.4])
    con = ikgeo.Constraint(family, p_star, R_star)
    labels = fam.residual_labels
    assert len(labels) == fam.k
    d = 1e-4
    for i, label in enumerate(labels):
        p, R = p_star.copy(), R_star.copy()
        if label.startswith("p_"):
            p["xyz".index(label[2])] += d
        elif label.startswith("rot "):
            R = R_star @ Rotation.from_rotvec(d * np.eye(3)["xyz".index(label[4])]).as_matrix()
        else:  # tilt e_j→a*: rotate about the third body axis so that e_j leans toward e_a
            j, a = "xyz".index(label[7]), "xyz".index(label[9])
            axis = np.cross(np.eye(3)[j], np.eye(3)[a])
            R = R_star @ Rotation.from_rotvec(d * axis).as_matrix()
        h = con.residual(_PoseRobot(p, R), np.zeros(1))
        expected = np.zeros(fam.k)
        expected[i] = d
        np.testing.assert_allclose(h, expected, atol=1e-8, err_msg=label)


@pytest.mark.parametrize("family", ["plane", "line+orientation", "se3"])
def test_row_errors_in_mm_and_degrees(robot, family, rng):
    """target_row_errors: zero on the manifold; off it, its rows agree with Constraint.errors
    (position rows are the mm error, orientation rows combine to the angle error)."""
    from ikgeo.diffusion.evaluate import target_row_errors

    q0 = robot.random_configurations(1, rng)
    con = ikgeo.Constraint(family, *[a[0] for a in robot.fk(q0)])

    class _Eval:  # one target: the constraint above
        def constraint(self, t):
            return con

    exact = target_row_errors(robot, _Eval(), np.array([0]), q0[None])
    np.testing.assert_allclose(exact, 0.0, atol=1e-6)
    q = q0 + rng.normal(scale=0.01, size=(5, robot.n))
    rows = target_row_errors(robot, _Eval(), np.array([0]), q[None])
    assert rows.shape == (5, con.k)
    pos, orn = con.errors(robot, q)
    labels = ikgeo.FAMILIES[family].residual_labels
    p = [i for i, lab in enumerate(labels) if lab.startswith("p_")]
    o = [i for i, lab in enumerate(labels) if not lab.startswith("p_")]
    np.testing.assert_allclose(np.linalg.norm(rows[:, p], axis=1), pos, rtol=1e-9)
    if o:
        np.testing.assert_allclose(np.linalg.norm(rows[:, o], axis=1), orn, rtol=2e-3)


@pytest.mark.parametrize("family", list(ikgeo.FAMILIES))
def test_pose_errors_with_one_target_per_pose_match_each_constraint(robot, family, rng):
    """pose_errors against stacked per-row targets (the dataset check) equals Constraint.errors target by target."""
    q = robot.random_configurations(12, rng)
    targets = robot.random_configurations(3, rng)
    tp, tR = robot.fk(targets)
    owner = np.arange(12) % 3
    p, R = robot.fk(q)
    pos, orn = pose_errors(family, p, R, tp[owner], tR[owner])
    for t in range(3):
        ref_pos, ref_orn = ikgeo.Constraint(family, tp[t], tR[t]).errors(robot, q[owner == t])
        np.testing.assert_allclose(pos[owner == t], ref_pos, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(orn[owner == t], ref_orn, rtol=1e-12, atol=1e-9)
    assert np.isfinite(pos).all() == bool(ikgeo.FAMILIES[family].position_axes)
