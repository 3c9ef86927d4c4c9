"""Code fingerprints (ikgeo.code_keys): what changes them and what does not, on a temporary copy of the package,
and the trace that records what a computation ran."""

import shutil

import pytest

from ikgeo import constraints
from ikgeo.code_keys import CodeTrace, PackageIndex, fingerprint_of, missing
from ikgeo.paths import REPO

TARGET = ("ikgeo.endpoints", "select_pairs")  # a function the interpolation study calls


@pytest.fixture
def package(tmp_path):
    """A copy of the package to edit: (its folder, a function to read one file and write it back edited)."""
    root = tmp_path / "ikgeo"
    shutil.copytree(REPO / "ikgeo", root, ignore=shutil.ignore_patterns("__pycache__"))

    def edit(relative: str, old: str, new: str) -> None:
        file = root / relative
        text = file.read_text()
        assert old in text, f"{old!r} not in {relative}"
        file.write_text(text.replace(old, new, 1))

    return root, edit


def _fingerprint(root, module=TARGET[0], qualname=TARGET[1]) -> str:
    return PackageIndex(root).fingerprint(module, qualname)


def test_comments_docstrings_and_line_breaks_keep_the_fingerprint(package):
    root, edit = package
    before = _fingerprint(root)
    edit("endpoints.py", "def select_pairs(", "# a new comment above\ndef select_pairs(")
    text = (root / "endpoints.py").read_text()
    start = text.index("def select_pairs(")
    doc = text.index('"""', start)
    edit("endpoints.py", text[doc : doc + 3], '"""Reworded. ')
    assert _fingerprint(root) == before


def test_a_change_to_the_code_changes_the_fingerprint(package):
    root, edit = package
    before = _fingerprint(root)
    text = (root / "endpoints.py").read_text()
    body = text[text.index("def select_pairs(") :]
    line = next(ln for ln in body.splitlines()[1:] if ln.strip().startswith("return"))
    edit("endpoints.py", line, line + " if True else None")
    assert _fingerprint(root) != before


def test_a_constant_the_function_reads_is_part_of_it(package):
    root, _ = package
    index = PackageIndex(root)
    mod = index.modules["ikgeo.analysis.id_study"]
    assert "VALID_POS_MM" in mod.consts
    before = index.fingerprint("ikgeo.analysis.id_study", "valid_samples")
    file = root / "analysis/id_study.py"
    file.write_text(file.read_text().replace("VALID_POS_MM = 20.0", "VALID_POS_MM = 21.0"))
    assert PackageIndex(root).fingerprint("ikgeo.analysis.id_study", "valid_samples") != before


def test_moving_a_function_to_another_module_keeps_its_fingerprint(package):
    """The fingerprint names no module: the same function in another file, with its names bound the same way,
    is the same code."""
    root, edit = package
    before = PackageIndex(root).fingerprint("ikgeo.constraints", "get_family")
    text = (root / "constraints.py").read_text()
    start = text.index("def get_family(")
    end = text.index("\ndef ", start + 1) if "\ndef " in text[start + 1 :] else len(text)
    source = text[start:end]
    (root / "constraints.py").write_text(text[:start] + text[end:])
    (root / "family_lookup.py").write_text(
        "import numpy as np\n\n"
        "from ikgeo.constraints import _FAMILY_LIST, FAMILIES, FAMILY_NAMES, Family"
        "\n\n\n" + source
    )
    assert PackageIndex(root).fingerprint("ikgeo.family_lookup", "get_family") == before


def test_rebinding_a_name_to_other_code_changes_the_fingerprint(package):
    root, edit = package
    before = _fingerprint(root, "ikgeo.analysis.interp_study", "run_interpolation_study")
    edit(
        "analysis/interp_study.py",
        "from ikgeo.analysis.interpolation import ",
        "from ikgeo.analysis.interpolation import diagnostics as _unused\nfrom ikgeo.analysis.interpolation import ",
    )
    assert _fingerprint(root, "ikgeo.analysis.interp_study", "run_interpolation_study") == before  # unused: same
    edit("analysis/interp_study.py", "from ikgeo.analysis.interpolation import diagnostics as _unused\n", "")
    edit("analysis/interp_study.py", "import numpy as np", "import numpy as np\nfrom numpy import median as np_median")
    assert _fingerprint(root, "ikgeo.analysis.interp_study", "run_interpolation_study") == before
    edit("analysis/interp_study.py", "\nimport numpy as np\n", "\nimport numpy.ma as np\n")  # np is now another module
    assert _fingerprint(root, "ikgeo.analysis.interp_study", "run_interpolation_study") != before


def test_the_trace_records_what_ran_and_only_that():
    with CodeTrace() as trace:
        constraints.get_family("plane")
    names = {qual for _, qual, _ in trace.executed}
    assert "get_family" in names and "pose_errors" not in names
    fps = trace.fingerprints()
    index = PackageIndex()
    assert index.fingerprint("ikgeo.constraints", "get_family") in fps
    assert missing(fps, index.all_fingerprints()) == []
    assert fingerprint_of([("ikgeo.constraints", "no_such_function", 1)], index) == []


def test_a_dataclass_method_records_its_class_header(package):
    """A generated __init__ stands for its class's header (fields and defaults): changing a default changes it."""
    root, edit = package
    index = PackageIndex(root)
    rec = index.records("ikgeo.config", "ModelConfig.__init__", 1)
    assert rec == [index.fingerprint("ikgeo.config", "ModelConfig", header=True)]
    edit("config.py", "    width: int = 512\n", "    width: int = 513\n")
    assert PackageIndex(root).records("ikgeo.config", "ModelConfig.__init__", 1) != rec


def test_a_type_hint_keeps_the_fingerprint(package):
    """Annotations added to every kind of argument and to the return, or replaced by others, keep the fingerprint;
    a changed default (code) does not."""
    root, edit = package
    (root / "hinted.py").write_text(
        "from __future__ import annotations\n\n\n"
        "def scaled(values, factor=2.0, *rest, offset=0, **extra):\n"
        "    return [factor * v + offset for v in (*values, *rest)]\n"
    )
    before = _fingerprint(root, "ikgeo.hinted", "scaled")
    edit(
        "hinted.py",
        "def scaled(values, factor=2.0, *rest, offset=0, **extra):",
        "def scaled(values: list[float], factor: float = 2.0, *rest: float, offset: int = 0, **extra: object)"
        " -> list[float]:",
    )
    assert _fingerprint(root, "ikgeo.hinted", "scaled") == before
    edit("hinted.py", "values: list[float]", "values: 'np.ndarray'")
    edit("hinted.py", "-> list[float]:", "-> list:")
    assert _fingerprint(root, "ikgeo.hinted", "scaled") == before
    edit("hinted.py", "factor: float = 2.0", "factor: float = 3.0")
    assert _fingerprint(root, "ikgeo.hinted", "scaled") != before
