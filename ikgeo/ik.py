"""Analytic inverse kinematics returning every in-limit branch, through EAIK.

EAIK (Ostermeier et al., PyPI ``eaik``) decomposes a 1–6R chain into geometric
subproblems and returns every closed-form branch of a pose. We hand it the chain read
from Pinocchio's model at q = 0 (joint axes ``H``, offsets ``P`` and the flange
rotation), so its forward kinematics is ours to machine precision — no frame offsets to
correct by hand. Solutions it marks least-squares (``is_LS``: the pose is not reached
exactly) are dropped.

* UR5 (6R, three parallel inner axes): one call returns up to 8 branches.
* Panda (7R): the redundancy is parameterised by q7. For each of 50 values spaced
  uniformly over q7's URDF limits [-2.8973, 2.8973] rad (the paper states
  [-2.9671, 2.9671]; the URDF of example-robot-data is narrower and we follow the
  URDF so every value is reachable), q7 is locked and the remaining 6R chain
  (spherical shoulder) is solved for every branch.

Angles are then wrapped with :meth:`ikgeo.robots.Robot.wrap` (each joint into (-π, π],
shifted by 2π only where that brings it inside the limits) and filtered to the joint
limits. Independent cross-checks (tests): ``ur-analytic-ik`` for the UR5 and
``frankik`` (the He & Liu closed form) for the Panda at fixed q7.
"""

from __future__ import annotations

import os

import numpy as np
import eaik.pybindings.EAIK as EAIK

from ikgeo._checks import as_batch, check_rotations

__all__ = ["AnalyticIK", "make_solver", "Q7_SWEEP_COUNT"]

Q7_SWEEP_COUNT = 50  # paper, Appendix "IK solver and solution recovery"


def _default_threads() -> int:
    return max(1, min(4, os.cpu_count() or 1))


class AnalyticIK:
    """Every IK branch of a pose for one :class:`~ikgeo.robots.Robot`, batched over poses."""

    def __init__(self, robot, q7_count: int = Q7_SWEEP_COUNT):
        self.robot = robot
        Rs, ps, R_ee, p_ee = robot._chain(np.zeros((1, robot.n)))
        self._H = np.stack([R[0][:, a] for R, a in zip(Rs, robot._axes)], axis=1)  # (3,n)
        joints = np.stack([p[0] for p in ps], axis=1)  # (3,n)
        self._P = np.diff(np.concatenate([np.zeros((3, 1)), joints, p_ee[0][:, None]], axis=1), axis=1)  # (3,n+1)
        self._R_ee = R_ee[0]
        self.redundant_joint = robot.spec.redundant_joint
        self._fixed: dict[float, object] = {}
        if self.redundant_joint is None:
            self._base = EAIK.Robot(self._H, self._P, self._R_ee, [], True)
            self.q7_grid = None
        else:
            j = self.redundant_joint
            self.q7_grid = np.linspace(robot.lower[j], robot.upper[j], q7_count)
            for v in self.q7_grid:
                self._locked(float(v))

    def _locked(self, value: float):
        """EAIK solver of the chain with the redundant joint locked at ``value`` rad (cached)."""
        solver = self._fixed.get(value)
        if solver is None:
            solver = EAIK.Robot(self._H, self._P, self._R_ee, [(self.redundant_joint, value)], True)
            self._fixed[value] = solver
        return solver

    # ------------------------------------------------------------------ core
    @staticmethod
    def _raw(solver, T: list, threads: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bare EAIK call: all branches (M,n), least-squares flags (M,), pose index (M,)."""
        sols = solver.calculate_IK_batched(T, threads)
        Qs = [s.Q for s in sols]
        counts = np.fromiter((q.shape[0] for q in Qs), dtype=np.int64, count=len(Qs))
        if counts.sum() == 0:
            return np.zeros((0, 0)), np.zeros(0, bool), np.zeros(0, np.int64)
        Q = np.concatenate(Qs, axis=0)
        ls = np.concatenate([s.is_LS for s in sols]).astype(bool)
        idx = np.repeat(np.arange(len(Qs)), counts)
        return Q, ls, idx

    def solve_batch(self, p, R, q7=None, threads: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """All in-limit solutions of B poses.

        p (B,3) m, R (B,3,3) rotation matrices of the end-effector frame in the base frame.
        ``q7`` (Panda only): None sweeps the 50-value grid; a float or a (B,) array locks q7.
        Returns configurations (M,n) rad and the index (M,) of the pose each one solves,
        sorted by pose (solutions of one pose keep the solver's branch order, grid by grid).
        """
        p, _ = as_batch(p, 3, "p")
        R, _ = check_rotations(R, "R")
        if R.shape[0] != p.shape[0]:
            raise ValueError(f"p and R must have the same batch size, got {p.shape[0]} and {R.shape[0]}")
        threads = threads or _default_threads()
        n = self.robot.n
        B = p.shape[0]
        T = np.zeros((B, 4, 4))
        T[:, :3, :3] = R
        T[:, :3, 3] = p
        T[:, 3, 3] = 1.0
        if self.redundant_joint is None:
            if q7 is not None:
                raise ValueError(f"q7 applies to a redundant arm; {self.robot.name} has none")
            groups = [(self._base, np.arange(B))]
        else:
            if q7 is None:
                groups = [(self._locked(float(v)), np.arange(B)) for v in self.q7_grid]
            else:
                q7 = np.broadcast_to(np.asarray(q7, dtype=float), (B,))
                if not np.all(np.isfinite(q7)):
                    raise ValueError("q7 contains NaN or inf")
                values, inverse = np.unique(q7, return_inverse=True)
                groups = [(self._locked(float(v)), np.flatnonzero(inverse == i)) for i, v in enumerate(values)]
        Qs, idxs = [], []
        for solver, rows in groups:
            Q, ls, idx = self._raw(solver, list(T[rows]) if len(rows) < B else list(T), threads)
            if Q.size:
                Qs.append(Q[~ls])
                idxs.append(rows[idx[~ls]])
        if not Qs:
            return np.zeros((0, n)), np.zeros(0, np.int64)
        Q = self.robot.wrap(np.concatenate(Qs))
        idx = np.concatenate(idxs)
        ok = self.robot.within_limits(Q) & np.all(np.isfinite(Q), axis=1)
        Q, idx = Q[ok], idx[ok]
        order = np.argsort(idx, kind="stable")
        return Q[order], idx[order]

    def solve(self, p, R, q7=None, threads: int | None = None) -> np.ndarray:
        """All in-limit solutions (m,n) rad of one pose p (3,) m, R (3,3); (0,n) if none."""
        p = np.asarray(p, dtype=float)
        R = np.asarray(R, dtype=float)
        if p.shape != (3,):
            raise ValueError(f"p must have shape (3,), got {p.shape}; use ik_batch for several poses")
        if R.shape != (3, 3):
            raise ValueError(f"R must have shape (3, 3), got {R.shape}; use ik_batch for several poses")
        Q, _ = self.solve_batch(p[None], R[None], q7=q7, threads=threads)
        return Q


def make_solver(robot) -> AnalyticIK:
    """The analytic IK solver for ``robot``."""
    return AnalyticIK(robot)
