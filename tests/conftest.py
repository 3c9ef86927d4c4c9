import numpy as np
import pytest

import ikgeo

# pages whose nbval checks may run on any worker (each builds what it needs; the dataset cache's lock keeps two
# workers from building the same split twice)
SPREAD = ("test_book_notebooks.py",)


def pytest_collection_modifyitems(items):
    """Under ``pytest -n N --dist loadgroup`` keep each test module on one worker, so a module-scoped fixture
    (a trained smoke model, a built book) is made once; the long nbval pages are spread one by one."""
    for item in items:
        if item.path.name not in SPREAD:
            item.add_marker(pytest.mark.xdist_group(item.path.stem))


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
