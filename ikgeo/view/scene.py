"""Scene data of the 3D arm views: link meshes, link placements, flange trace, constraint geometry.

Every placement comes from Pinocchio: the collision geometry of the arm's example-robot-data URDF
(``buildGeomFromUrdf``) is placed with ``updateGeometryPlacements`` and the flange with
``updateFramePlacements``; the view draws no kinematics of its own. :class:`ikgeo.Robot` loads the
same URDF with the same joint order, the same world frame (the URDF's root) and the same locked
joints (the Panda's fingers, removed at 0), and its flange is the model's frame of that name
(``tool0``, ``panda_link8``), so the view's flange and :meth:`ikgeo.Robot.fk` coincide with no
fixed transform between them (``tests/test_view.py`` checks it).

A scene is a JSON-ready dict (metres, row-major rotations):

* ``robot``, ``title``, ``colour``;
* ``frames``: per configuration, the placement of every mesh part as 12 numbers (R row-major, p);
* ``flange``: per configuration, the flange position (3,) and ``flange_R`` its rotation (9,);
* ``labels``: per configuration, a short caption;
* ``trace``: flange positions (T,3) drawn as a polyline (the configurations' own flanges, or positions
  given with them or without them, e.g. the stored flange positions of an interpolation path);
* ``ghosts``: part placements of arms drawn translucent and fixed (the analytic endpoints);
* ``constraint``: the target's geometry (``point``, ``plane`` z and extent, ``line`` ends,
  ``axes`` a target frame, ``direction`` a fixed body-axis direction).

The meshes themselves (:func:`meshes`) are written once per robot and shared by every view.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import numpy as np
import pinocchio as pin

from ikgeo.constraints import Constraint
from ikgeo.robots import Robot, load_robot, urdf_path

__all__ = ["geometry", "meshes", "placements", "scene", "POSITION_DECIMALS", "ROTATION_DECIMALS"]

POSITION_DECIMALS = 7  # flange positions: 0.1 µm, far below what the tests compare (1e-6 m)
ROTATION_DECIMALS = 5  # part placements: 10 µm at a metre, below a pixel of any view
MESH_DECIMALS = 4  # mesh vertices: 0.1 mm


class Geometry:
    """The Pinocchio model, collision geometry and their data for one arm (built once per robot)."""

    def __init__(self, robot: Robot):
        urdf = str(urdf_path(robot.spec.urdf))
        package_dir = str(urdf_path(robot.spec.urdf).parents[4])  # .../share, which holds example-robot-data/
        full = pin.buildModelFromUrdf(urdf)
        geom = pin.buildGeomFromUrdf(full, urdf, pin.GeometryType.COLLISION, package_dirs=[package_dir])
        if robot.spec.locked_joints:
            ids = [full.getJointId(j) for j in robot.spec.locked_joints]
            model, geom = pin.buildReducedModel(full, geom, ids, pin.neutral(full))
        else:
            model = full
        if list(model.names) != list(robot.model.names):
            raise ValueError(f"{robot.name}: the geometry model's joints {list(model.names)} are not ikgeo's")
        self.robot = robot
        self.model, self.geom = model, geom
        self.data, self.geom_data = model.createData(), pin.GeometryData(geom)
        self.flange_id = model.getFrameId(robot.ee_frame)

    def place(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Part placements (P,12), flange position (3,) m and rotation (3,3) at one configuration q (n,) rad."""
        q = np.asarray(q, dtype=float)
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.geom_data)
        parts = np.array([np.concatenate([m.rotation.ravel(), m.translation]) for m in self.geom_data.oMg])
        flange = self.data.oMf[self.flange_id]
        return parts, np.array(flange.translation), np.array(flange.rotation)


@cache
def _geometry(name: str) -> Geometry:
    return Geometry(load_robot(name))


def geometry(robot: str | Robot) -> Geometry:
    """The :class:`Geometry` of ``robot`` (a name or an :class:`ikgeo.Robot`), built once."""
    return _geometry(robot if isinstance(robot, str) else robot.name)


def _box(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8,3) and triangles (12,3) of a box of half-sides ``half`` (3,) centred at the origin."""
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) * half
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]]
    f += [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return v, np.array(f)


@cache
def _meshes(name: str) -> dict:
    g = geometry(name)
    parts = []
    for obj in g.geom.geometryObjects:
        shape = obj.geometry
        if hasattr(shape, "vertices"):  # a mesh (BVH model) of the URDF's collision STL
            v = np.array(shape.vertices()) * np.asarray(obj.meshScale)
            f = np.array([[t[0], t[1], t[2]] for t in (shape.tri_indices(i) for i in range(shape.num_tris))])
        elif hasattr(shape, "halfSide"):  # the Panda's finger pads are boxes
            v, f = _box(np.asarray(shape.halfSide))
        else:
            raise ValueError(f"{name}: collision shape {obj.name} ({type(shape).__name__}) has no mesh for the view")
        parts.append(
            {"name": obj.name, "v": np.round(v, MESH_DECIMALS).ravel().tolist(), "f": f.astype(int).ravel().tolist()}
        )
    return {"robot": name, "parts": parts}


def meshes(robot: str | Robot) -> dict:
    """The collision meshes of ``robot``, one per geometry object in Pinocchio's order: ``parts`` of
    {``name``, ``v`` flat vertices (3V,) m in the part's frame, ``f`` flat triangles (3F,)}."""
    return _meshes(robot if isinstance(robot, str) else robot.name)


def placements(robot: str | Robot, configurations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Part placements (F,P,12), flange positions (F,3) m and rotations (F,3,3) of configurations (F,n) rad."""
    g = geometry(robot)
    q = np.atleast_2d(np.asarray(configurations, dtype=float))
    if q.shape[-1] != g.robot.n or not np.isfinite(q).all():
        raise ValueError(f"configurations must be finite, of shape (F,{g.robot.n}) for {g.robot.name}, got {q.shape}")
    out = [g.place(row) for row in q]
    return np.stack([o[0] for o in out]), np.stack([o[1] for o in out]), np.stack([o[2] for o in out])


def _round(a: np.ndarray | list, decimals: int) -> list:
    return np.round(np.asarray(a, dtype=float), decimals).tolist()


def constraint_geometry(robot: Robot, constraint: Constraint | None, anchor: np.ndarray) -> dict:
    """What the view draws of ``constraint``: the target point, plane patch, line, frame axes or fixed
    direction; ``anchor`` (3,) m places a target orientation whose position the family leaves free."""
    if constraint is None:
        return {}
    fam = constraint.family
    reach = robot.spec.workspace[1]  # the shell's outer radius: the patch and the line span the workspace
    p = constraint.p_star
    out: dict = {"family": fam.name, "label": fam.label}
    axes = fam.position_axes
    if axes == (0, 1, 2):
        out["point"] = _round(p, POSITION_DECIMALS)
    elif axes == (2,):
        out["plane"] = {"z": float(p[2]), "extent": [-reach, reach, -reach, reach]}
    elif axes == (1, 2):
        out["line"] = _round([[-reach, p[1], p[2]], [reach, p[1], p[2]]], POSITION_DECIMALS)
    centre = p if axes == (0, 1, 2) else np.asarray(anchor, dtype=float)
    if fam.orientation_mode == "full":
        out["axes"] = {"origin": _round(centre, POSITION_DECIMALS), "R": _round(constraint.R_star.ravel(), 6)}
    elif fam.orientation_mode == "axis":
        j = fam.free_axis
        out["direction"] = {"axis": j, "vector": _round(constraint.R_star[:, j], 6)}
    return out


def scene(
    robot: str | Robot,
    configurations: np.ndarray | None = None,
    constraint: Constraint | None = None,
    ghosts: np.ndarray | None = None,
    trace: np.ndarray | None = None,
    labels: Sequence[str] | None = None,
    title: str = "",
) -> dict:
    """The scene of an arm moving through ``configurations`` (F,n) rad (see the module docstring).

    ``trace`` (T,3) m: flange positions to draw as the path (default: the configurations' flanges); with no
    configurations, a marker moves along it. ``ghosts`` (G,n) rad: arms drawn translucent and fixed.
    ``labels``: F captions (or T without configurations).
    """
    robot = load_robot(robot) if isinstance(robot, str) else robot
    out: dict = {"robot": robot.name, "title": title, "colour": robot.spec.colour, "label": robot.spec.label}
    if configurations is not None and len(configurations):
        parts, p, R = placements(robot, configurations)
        out["frames"] = _round(parts.reshape(len(parts), -1), ROTATION_DECIMALS)
        out["flange"] = _round(p, POSITION_DECIMALS)
        out["flange_R"] = _round(R.reshape(len(R), 9), 6)
        path = p if trace is None else np.asarray(trace, dtype=float)
    elif trace is not None:
        path = np.asarray(trace, dtype=float)
        out["frames"], out["flange_R"] = [], []
        out["flange"] = _round(path, POSITION_DECIMALS)  # a marker moves along the trace
    else:
        raise ValueError("a scene needs configurations or a trace")
    if path.ndim != 2 or path.shape[1] != 3 or not np.isfinite(path).all():
        raise ValueError(f"trace must be finite flange positions (T,3) m, got shape {path.shape}")
    out["trace"] = _round(path, POSITION_DECIMALS)
    count = len(out["flange"])
    if labels is None:
        labels = [f"{i + 1} / {count}" for i in range(count)]
    if len(labels) != count:
        raise ValueError(f"labels must have one entry per frame ({count}), got {len(labels)}")
    out["labels"] = [str(s) for s in labels]
    out["ghosts"] = []
    if ghosts is not None and len(ghosts):
        gparts, _, _ = placements(robot, ghosts)
        out["ghosts"] = _round(gparts.reshape(len(gparts), -1), ROTATION_DECIMALS)
    out["constraint"] = constraint_geometry(robot, constraint, np.asarray(out["flange"][0]))
    return out
