"""The committed book pages were executed against the committed checkpoints and results files.

Each page's provenance line records the sha256 of the checkpoint it read and of the results files it wrote or
read (``report.provenance``). Comparing them with the files on disk needs no execution, so every page is
checked here in a second, including the pages whose nbval re-execution is too slow for CI (the interpolation
pages): a page left over from an earlier state of its results file fails, with the command that mends it.
"""

import hashlib
import json
import re

import pytest

from ikgeo.paths import REPO, run_dir
from ikgeo.presets import get_preset
from ikgeo.robots import ROBOTS

BOOK = REPO / "book" / "results"
PAGES = sorted(p.name for p in BOOK.glob("*.ipynb"))
CHECKPOINT = re.compile(r"checkpoint `([\w-]+)` \(sha256 `([0-9a-f]{12})…`, step (\d+)\)")
RESULTS = re.compile(r"`([\w-]+/[\w./-]+\.json)` \(sha256 `([0-9a-f]{12})…`\)")


def _outputs(nb_path) -> str:
    nb = json.loads(nb_path.read_text())
    texts = []
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):  # display data (Markdown, plain text) and printed streams
            data = out.get("data", {})
            texts += [v for v in (data.get("text/markdown"), data.get("text/plain"), out.get("text")) if v]
    return "\n".join("".join(v) if isinstance(v, list) else v for v in texts)


def _sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def test_every_section_has_pages():
    sections = {p.stem for p in (REPO / "notebooks").glob("*.md")}
    assert {p.rsplit("_", 1)[0] if p != "summary.ipynb" else "summary" for p in PAGES} == sections


@pytest.mark.parametrize("page", PAGES)
def test_page_matches_committed_files(page):
    text = _outputs(BOOK / page)
    stamps = RESULTS.findall(text)
    assert stamps, f"{page} records no results file: re-execute it (python -m ikgeo run --only SECTION --no-build)"
    section = page.removesuffix(".ipynb").rsplit("_", 1)[0]
    fix = f"re-execute it: python -m ikgeo run --only {section} --no-build"
    for name, sha in stamps:
        path = REPO / "results" / name
        assert path.exists(), f"{page} was executed against {name}, which is not committed; {fix}"
        assert _sha(path) == sha, (
            f"{page} was executed against another {name} (sha256 {sha}…, now {_sha(path)}…); {fix}"
        )
    robot = page.removesuffix(".ipynb").rsplit("_", 1)[-1]
    for run, sha, step in CHECKPOINT.findall(text):
        if robot in ROBOTS:  # a robot's page reads that robot's current run, not a run it replaced
            assert run == run_dir(robot, get_preset("cpu")).name, (
                f"{page} was executed with {run}, not the {robot}'s run; {fix}"
            )
        meta = json.loads((REPO / "models" / run / "meta.json").read_text())
        assert (meta["ema_sha256"][:12], meta["steps"]) == (sha, int(step)), (
            f"{page} was executed with another {run} checkpoint (step {step}); {fix}"
        )


def test_stamp_detects_a_changed_file(tmp_path, monkeypatch):
    """The stamp is the file's hash: one changed byte changes it."""
    from ikgeo import report

    monkeypatch.setenv("IKGEO_RESULTS", str(tmp_path))
    (tmp_path / "cpu" / "ur5").mkdir(parents=True)
    f = tmp_path / "cpu" / "ur5" / "interpolation.json"
    f.write_text('{"a": 1.0}\n')
    first = RESULTS.findall(report.results_provenance("cpu", ["ur5/interpolation.json", "ur5/missing.json"]))
    f.write_text('{"a": 1.1}\n')
    second = RESULTS.findall(report.results_provenance("cpu", ["ur5/interpolation.json"]))
    assert [n for n, _ in first] == ["cpu/ur5/interpolation.json"]  # a missing file is left out
    assert first[0][1] != second[0][1]
