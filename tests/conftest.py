import numpy as np
import pytest

import ikgeo

# the test module whose tests (the committed pages' nbval checks, minutes each) are spread over the workers one
# by one; every other module runs on one worker, so its module-scoped fixtures (a trained smoke model, a built
# book) are made once. Each page check builds the datasets it needs; the cache's lock keeps two workers from
# building the same split twice.
SPREAD = "tests/test_book_notebooks.py"


@pytest.hookimpl(optionalhook=True)  # pytest runs without xdist too (-p no:xdist)
def pytest_xdist_make_scheduler(config, log):
    """``pytest -n N --dist loadfile``: one module per work unit, except :data:`SPREAD`, one test per unit.

    (xdist's ``loadgroup`` would do this with marks, but pytest 9 ignores the test ids it rewrites.)
    """
    if config.getvalue("dist") != "loadfile":
        return None
    from xdist.scheduler import LoadScopeScheduling

    class SpreadPages(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            path = nodeid.split("::", 1)[0]
            return nodeid if path == SPREAD else path

    return SpreadPages(config, log)


@pytest.fixture(params=["ur5", "panda"])
def robot(request):
    return ikgeo.load_robot(request.param)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def wrap_diff(a, b):
    """Angle differences a − b wrapped into (−π, π]."""
    return np.pi - np.mod(np.pi - (a - b), 2 * np.pi)


def sigma_min(robot, q):
    """Smallest singular value (B,) of the Jacobian of the joints IK solves for (Panda: q1..q6)."""
    J = robot.jacobian(q)
    if robot.spec.redundant_joint is not None:
        J = np.delete(J, robot.spec.redundant_joint, axis=2)
    return np.linalg.svd(J, compute_uv=False)[:, -1]


def smoke_environment(root, robots):
    """Point models, cache and results at ``root`` and train smoke models of ``robots``; returns the MonkeyPatch."""
    from ikgeo.diffusion.train import train

    mp = pytest.MonkeyPatch()
    mp.setenv("IKGEO_MODELS", str(root / "models"))
    mp.setenv("IKGEO_CACHE", str(root / "cache"))
    mp.setenv("IKGEO_RESULTS", str(root / "results"))
    for robot in robots:
        train(robot, "smoke", device="cpu", progress=False)
    return mp
