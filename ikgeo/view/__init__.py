"""Interactive 3D views of the arm: configurations, the constraint's geometry and the flange's path.

* :func:`path` — a view of any configurations (a decoded path, a solution set) of ``robot`` under a
  constraint, displayed in Jupyter (``_repr_html_``, plotly.js inlined) or saved as a standalone page;
* :func:`book_view` — the book's views of one robot, written from the committed results files
  (``kind='path'``: the decoded interpolation paths, their joint angles as the results file stores them;
  ``kind='solutions'``: analytic solution sets);
* ``python -m ikgeo view`` writes a standalone page (:mod:`ikgeo.view.command`), and the Sphinx
  extension :mod:`ikgeo.view.sphinx` provides the book's ``{arm-view}`` directive.

The arm is drawn with its collision meshes from example-robot-data placed by Pinocchio
(:mod:`ikgeo.view.scene`); plotly.js's gl3d bundle (``package.json``) draws it. The package neither imports
torch nor reads a checkpoint.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ikgeo.constraints import Constraint, Family
from ikgeo.robots import Robot, load_robot
from ikgeo.view.scene import meshes
from ikgeo.view.scene import scene as _scene
from ikgeo.view.sources import scenes
from ikgeo.view.viewer import fragment_html, standalone_html

__all__ = ["View", "path", "book_view", "meshes"]


class View:
    """One view: ``robot`` (name) and its ``scenes`` (dicts of :func:`ikgeo.view.scene.scene`); shown in
    Jupyter with plotly.js inlined, or written to a standalone page by :meth:`save`."""

    def __init__(self, robot: str, scenes: list[dict], title: str = ""):
        if not scenes:
            raise ValueError("a view needs at least one scene")
        self.robot, self.scenes = robot, list(scenes)
        self.title = title or self.scenes[0]["title"] or f"{robot} view"

    def __repr__(self) -> str:
        return f"View({self.robot!r}, {len(self.scenes)} scene(s))"

    def _repr_html_(self) -> str:
        return fragment_html(self.robot, self.scenes, meshes(self.robot))

    def html(self) -> str:
        """The standalone page (plotly.js, meshes and scenes inlined: opens from file:// with no network)."""
        return standalone_html(self.robot, self.scenes, meshes(self.robot), self.title)

    def save(self, path: str | Path) -> Path:
        """Write :meth:`html` to ``path``; returns it."""
        path = Path(path)
        path.write_text(self.html(), encoding="utf-8")
        return path


def path(
    robot: str | Robot,
    configurations: np.ndarray,
    constraint: Constraint | None = None,
    ghosts: np.ndarray | None = None,
    title: str = "",
) -> View:
    """A view of ``robot`` (name or :class:`ikgeo.Robot`) moving through ``configurations`` (F,n) rad, with the
    geometry of ``constraint`` (a :class:`ikgeo.Constraint`, optional) and ``ghosts`` (G,n) rad drawn
    translucent (e.g. a path's two endpoints); a slider and play/pause step through the frames."""
    robot = load_robot(robot) if isinstance(robot, str) else robot
    q = np.atleast_2d(np.asarray(configurations, dtype=float))
    if constraint is not None and not isinstance(constraint, Constraint):
        raise TypeError(f"constraint must be an ikgeo.Constraint or None, got {type(constraint).__name__}")
    return View(robot.name, [_scene(robot, q, constraint, ghosts=ghosts, title=title)], title)


def book_view(kind: str, robot: str, families: Iterable[Family | str | int] | None = None, preset: str = "cpu") -> View:
    """The book's view of ``kind`` ('path' or 'solutions') for ``robot``, one scene per family (default all)."""
    return View(robot, scenes(kind, robot, families, preset))
