"""The 3D views of the arm (ikgeo.view): scene data against ikgeo's kinematics and the committed results (the
path views draw the stored decoded joint angles, checked against the stored flanges), sizes, the CLI page, the
{arm-view} directive in a small Sphinx build, and that build's page in headless Chromium from file:// with
networking disabled (draws, the slider changes the picture, no console error, nothing requested but files)."""

import copy
import io
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import ikgeo
from ikgeo import data
from ikgeo.paths import REPO, results_dir
from ikgeo.view import meshes, path, sources
from ikgeo.view.browser import CHROMIUM
from ikgeo.view.scene import ROTATION_DECIMALS, geometry, placements
from ikgeo.view.sources import endpoint_pairs, order_solutions, path_angles, scenes
from ikgeo.view.viewer import plotly_path, view_div

MB = 1_000_000


def _pose(flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(flat[:9]).reshape(3, 3), np.asarray(flat[9:12])


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_scene_flange_is_robot_fk(name):
    robot = ikgeo.load_robot(name)
    q = robot.random_configurations(3, np.random.default_rng(1))
    s = path(robot, q).scenes[0]
    p, R = robot.fk(q)
    assert np.abs(np.array(s["flange"]) - p).max() < 1e-6
    assert np.abs(np.array(s["flange_R"]).reshape(-1, 3, 3) - R).max() < 1e-5
    assert np.abs(np.array(s["trace"]) - p).max() < 1e-6


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_part_placements_follow_the_joints(name):
    """Every mesh part sits at its parent joint's pose (ikgeo's own NumPy chain, not Pinocchio) times the URDF's
    fixed placement; the flange's frame, reached from the last joint's part, is robot.fk (no extra transform)."""
    robot = ikgeo.load_robot(name)
    g = geometry(name)
    q = robot.random_configurations(2, np.random.default_rng(2))
    parts, _, _ = placements(robot, q)
    Rs, ps, R_ee, p_ee = robot._chain(q)
    for b in range(len(q)):
        for k, obj in enumerate(g.geom.geometryObjects):
            j = obj.parentJoint
            Ri, pi = (np.eye(3), np.zeros(3)) if j == 0 else (Rs[j - 1][b], ps[j - 1][b])
            Rg, pg = _pose(parts[b, k])
            assert np.abs(Rg - Ri @ obj.placement.rotation).max() < 1e-9
            assert np.abs(pg - (Ri @ obj.placement.translation + pi)).max() < 1e-9
    last = next(k for k, o in enumerate(g.geom.geometryObjects) if o.parentJoint == robot.n)
    obj = g.geom.geometryObjects[last]
    frame = g.model.frames[g.flange_id].placement
    for b in range(len(q)):
        Rg, pg = _pose(parts[b, last])
        Rj = Rg @ obj.placement.rotation.T  # back to the joint, then out to the flange frame
        pj = pg - Rj @ obj.placement.translation
        assert np.abs(Rj @ frame.rotation - R_ee[b]).max() < 1e-9
        assert np.abs(Rj @ frame.translation + pj - p_ee[b]).max() < 1e-9


def test_meshes_are_small_and_well_formed():
    for name in ("ur5", "panda"):
        m = meshes(name)
        assert len(m["parts"]) == len(geometry(name).geom.geometryObjects)
        for part in m["parts"]:
            nv = len(part["v"]) // 3
            assert len(part["v"]) % 3 == 0 and len(part["f"]) % 3 == 0 and max(part["f"]) < nv
        assert len(json.dumps(m, separators=(",", ":"))) < 0.3 * MB


def test_constraint_geometry():
    robot = ikgeo.load_robot("ur5")
    q = robot.random_configurations(1, np.random.default_rng(3))
    p, R = robot.fk(q[0])
    plane = path(robot, q, ikgeo.Constraint("plane", p, R)).scenes[0]["constraint"]
    assert plane["plane"]["z"] == pytest.approx(p[2]) and "point" not in plane and "axes" not in plane
    line = path(robot, q, ikgeo.Constraint("line+orientation", p, R)).scenes[0]["constraint"]
    assert np.allclose(np.array(line["line"])[:, 1:], p[1:]) and np.allclose(line["direction"]["vector"], R[:, 2])
    se3 = path(robot, q, ikgeo.Constraint("se3", p, R)).scenes[0]["constraint"]
    assert np.allclose(se3["point"], p) and np.allclose(np.reshape(se3["axes"]["R"], (3, 3)), R, atol=1e-6)


def test_notebook_display_inlines_everything():
    view = path("ur5", np.zeros((2, 6)))
    text = view._repr_html_()
    assert "window.IKGEO_MESHES" in text and 'class="ikgeo-view"' in text and "plotly.js" in text
    assert not re.search(r"<script[^>]*\ssrc=", text)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="configurations must be finite"):
        path("ur5", np.full((2, 6), np.nan))
    with pytest.raises(ValueError, match="shape"):
        path("ur5", np.zeros((2, 7)))
    with pytest.raises(TypeError, match="constraint"):
        path("ur5", np.zeros((2, 6)), constraint="plane")
    with pytest.raises(ValueError, match="kind must be one of"):
        scenes("movie", "ur5")


def test_select_pairs_is_the_studys():
    """The view re-selects the study's endpoint pairs with the study's own torch-free rule (ikgeo.endpoints)."""
    from ikgeo.analysis import interpolation
    from ikgeo.view import sources

    assert sources.select_pairs is interpolation.select_pairs
    assert sources.wrapped_distance is interpolation.wrapped_distance


def test_order_solutions_is_a_tour_of_spread_points():
    q = np.linspace(0, 1, 50)[:, None] * np.ones((1, 6))
    order = order_solutions(q, 5)
    assert len(set(order.tolist())) == 5 and order[0] == 0 and np.all(np.diff(q[order, 0]) > 0)


def test_import_ikgeo_view_is_torch_free():
    """Importing the view, and writing the UR5's path scenes (no decoding at build time), loads no torch."""
    code = (
        "import sys, ikgeo, ikgeo.view, ikgeo.view.sources, ikgeo.view.sphinx\n"
        "assert 'torch' not in sys.modules\n"
        "ikgeo.view.sources.scenes('path', 'ur5', ['plane'])\n"
        "assert 'torch' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO)


def _results(robot: str = "ur5") -> dict:
    return json.loads((results_dir("cpu", robot) / "interpolation.json").read_text())


@pytest.fixture(scope="module")
def book_scenes():
    """The UR5's two book views from the committed results and the cached eval split."""
    data.build("ur5", "cpu", "eval", progress=False)
    return {kind: scenes(kind, "ur5") for kind in ("path", "solutions")}


def test_book_scenes_match_the_results(book_scenes):
    robot = ikgeo.load_robot("ur5")
    res = _results()
    for s, family in zip(book_scenes["path"], ikgeo.FAMILY_NAMES):
        trace = np.array(res["families"][family]["example"]["ee_positions"][-1])
        assert np.abs(np.array(s["trace"]) - trace).max() < 1e-6
        assert len(s["ghosts"]) == 2
        # the two analytic endpoints' flanges: the decoded path starts and ends within a centimetre of them
        ends = robot.fk(endpoint_pairs("ur5", "cpu")[family][-1])[0]
        assert np.linalg.norm(ends - trace[[0, -1]], axis=1).max() < 0.01
        # the arm moves along the stored decoded joint angles of that path: its drawn parts are theirs
        q = np.array(res["families"][family]["example"]["q"][-1])
        assert len(s["frames"]) == len(q) == len(s["trace"]), family
        parts, _, _ = placements(robot, q)
        drawn = np.round(parts.reshape(len(q), -1), ROTATION_DECIMALS)
        assert np.array_equal(np.array(s["frames"]), drawn), family
        assert np.abs(np.array(s["flange"]) - trace).max() < 1e-6, family
    sols = book_scenes["solutions"][-1]
    ev = data.build("ur5", "cpu", "eval", progress=False)
    assert len(sols["frames"]) == len(ev.solutions_of(ev.family_targets("se3")[0]))  # every discrete branch
    p_star = sols["constraint"]["point"]
    assert np.abs(np.array(sols["flange"]) - p_star).max() < 1e-3


def test_view_sizes(book_scenes):
    """≤ 1 MB of scene data per book view (the meshes are shared per robot, plotly.js once per book), and the
    four views with both robots' meshes well under the 10 MB the views may add to the book."""
    sizes = {("ur5", kind): len(view_div("ur5", view)) for kind, view in book_scenes.items()}
    data.build("panda", "cpu", "eval", progress=False)
    sizes.update({("panda", kind): len(view_div("panda", scenes(kind, "panda"))) for kind in ("path", "solutions")})
    assert max(sizes.values()) < 1 * MB, sizes
    total = sum(sizes.values()) + sum(len(json.dumps(meshes(r), separators=(",", ":"))) for r in ("ur5", "panda"))
    assert total < 2 * MB, sizes


def test_cli_writes_a_standalone_page(tmp_path, capsys):
    from ikgeo.cli import main

    out = tmp_path / "view.html"
    assert main(["view", "--robot", "ur5", "--kind", "solutions", "--family", "se3", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    text = out.read_text()
    assert "window.IKGEO_MESHES" in text and 'class="ikgeo-view"' in text and "plotly.js" in text
    assert not re.search(r"<script[^>]*\ssrc=", text)  # everything inlined: nothing to fetch


def _sphinx_source(src, options: str):
    """Write a one-page Sphinx site into ``src`` whose page holds one directive with ``options``."""
    if not plotly_path().is_file():
        pytest.skip("node_modules has no plotly.js (run `npm ci`)")
    (src / "conf.py").write_text("extensions = ['myst_parser', 'ikgeo.view.sphinx']\n")
    (src / "index.md").write_text(f"# Views\n\n```{{arm-view}}\n:robot: ur5\n{options}\n```\n")
    return src


@pytest.fixture(scope="module")
def sphinx_site(tmp_path_factory):
    """A one-page Sphinx site using the directive (the extension copies plotly.js into _static itself)."""
    from sphinx.application import Sphinx

    src = _sphinx_source(tmp_path_factory.mktemp("site"), ":kind: solutions\n:families: se3, plane\n:height: 380")
    out = src / "_build"
    warnings = io.StringIO()
    app = Sphinx(str(src), str(src), str(out), str(out / ".doctrees"), "html", status=None, warning=warnings)
    app.build()
    return out, warnings.getvalue()


def test_directive_builds_without_warnings(sphinx_site):
    out, warnings = sphinx_site
    assert warnings == "", warnings
    page = (out / "index.html").read_text()
    for script in ("_static/plotly-gl3d.min.js", "_static/ikgeo-view/ur5-meshes.js", "_static/ikgeo-view/viewer.js"):
        assert f'src="{script}' in page and (out / script).is_file(), script
    assert page.count('class="ikgeo-view"') == 1
    assert "panda-meshes.js" not in page
    assert not (out / "_static" / "package.json").exists()  # plotly.js's one file, not its package folder


@pytest.mark.skipif(CHROMIUM is None, reason="Debian chromium is not installed (make test installs it)")
def test_view_draws_offline_in_chromium(sphinx_site):
    from PIL import Image

    from ikgeo.view.browser import Browser

    out, _ = sphinx_site
    with Browser(width=720, height=640) as b:
        b.open((out / "index.html").as_uri())
        assert b.wait_for_views() == 1
        shot = np.asarray(Image.open(io.BytesIO(b.screenshot())).convert("RGB"), dtype=float) / 255
        first = shot.mean(axis=2) * 255
        r, g, bl = shot[..., 0], shot[..., 1], shot[..., 2]
        arm_pixels = int(((r > g + 0.15) & (r > bl + 0.1)).sum())  # the UR5's colour (#6E1622) and its shades
        b.set_frame(3)
        other = np.asarray(Image.open(io.BytesIO(b.screenshot())).convert("RGB"), dtype=float).mean(axis=2)
        frame = b.evaluate("document.querySelector('div.ikgeo-view').getAttribute('data-ikgeo-frame')")
        errors, urls = b.errors(), b.requested_urls()
    # a drawn arm, not a blank canvas: the axes, grid and flange marker alone give a standard deviation near 15
    assert first.std() > 25 and arm_pixels > 3000, (first.std(), arm_pixels)
    assert frame == "3" and np.abs(first - other).mean() > 1.0  # another branch, another picture
    assert errors == [], errors
    assert urls and all(u.startswith("file://") for u in urls), [u for u in urls if not u.startswith("file://")]


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_stored_angles_are_the_results(name):
    """path_angles is every family's example.q as stored (P,A,n), and its flanges are example.ee_positions."""
    robot = ikgeo.load_robot(name)
    res = _results(name)
    for family in ikgeo.FAMILY_NAMES:
        example = res["families"][family]["example"]
        q = path_angles(name, family)
        assert np.array_equal(q, np.array(example["q"])), family
        assert q.shape == (len(res["params"]["percentiles"]), res["params"]["n_alpha"], robot.n), family
        p, _ = robot.fk(q.reshape(-1, robot.n))
        assert np.abs(p.reshape(q.shape[:2] + (3,)) - np.array(example["ee_positions"])).max() <= 1e-6, family


def test_an_edited_angle_stops_the_view(monkeypatch):
    """One joint angle of one stored path changed by 1 mrad: the check fails with an error naming the file and
    the family, both in path_angles and in the book's path view (no fallback marker is drawn)."""
    res = copy.deepcopy(_results())
    res["families"]["plane"]["example"]["q"][2][3][1] += 1e-3
    with pytest.raises(ValueError, match=r"cpu/ur5/interpolation\.json, family plane: the flanges of example\.q"):
        path_angles("ur5", "plane", res=res)
    path_angles("ur5", "line", res=res)  # the other families are untouched
    monkeypatch.setattr(sources, "interpolation_results", lambda robot, preset: res)
    with pytest.raises(ValueError, match=r"interpolation\.json, family plane: .* µm from example\.ee_positions"):
        scenes("path", "ur5")
    # the same holds for a moved stored position rather than a moved angle
    res = copy.deepcopy(_results())
    res["families"]["se3"]["example"]["ee_positions"][0][0][2] += 2e-6
    with pytest.raises(ValueError, match=r"family se3: the flanges"):
        path_angles("ur5", "se3", res=res)


def test_results_without_stored_angles_ask_to_re_execute(monkeypatch, tmp_path):
    """A results file of the older schema (no example.q): one error naming the file and family and saying to
    re-execute the interpolation page; a book build (Sphinx, in its own process, on such a file) reports it as
    the directive's error and writes no view."""
    res = copy.deepcopy(_results())
    for entry in res["families"].values():
        del entry["example"]["q"]
    monkeypatch.setattr(sources, "interpolation_results", lambda robot, preset: res)
    message = r"cpu/ur5/interpolation\.json, family plane: .*example\.q.*re-execute the interpolation page"
    with pytest.raises(ValueError, match=message):
        scenes("path", "ur5", ["plane"])
    old = tmp_path / "results" / "cpu" / "ur5"
    old.mkdir(parents=True)
    (old / "interpolation.json").write_text(json.dumps(res))
    (tmp_path / "site").mkdir()
    src = _sphinx_source(tmp_path / "site", ":kind: path\n:families: plane")
    env = {**os.environ, "IKGEO_RESULTS": str(tmp_path / "results")}
    build = [sys.executable, "-m", "sphinx", "-q", "-b", "html", str(src), str(src / "_build")]
    done = subprocess.run(build, env=env, cwd=REPO, capture_output=True, text=True)
    assert re.search(r"ERROR: arm-view: \S*" + message, done.stderr), done.stderr
    assert 'class="ikgeo-view"' not in (src / "_build" / "index.html").read_text()
