"""Locations and atomic writes (ikgeo.paths): a failed write leaves the previous file and no temporary behind."""

import errno
import json
import os

import pytest

from ikgeo.paths import atomic_write, write_json


def test_a_failed_write_keeps_the_previous_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "results.json"
    write_json(target, {"version": 1})

    def disk_full(tmp):
        tmp.write_text('{"version": 2, "trunc')  # half written, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError, match="No space left on device"):
        atomic_write(target, disk_full)
    assert json.loads(target.read_text()) == {"version": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]


def test_temporaries_are_unique_and_the_file_is_readable_by_others(tmp_path):
    seen = []
    for _ in range(2):
        atomic_write(tmp_path / "a.txt", lambda tmp: seen.append(tmp.name) or tmp.write_text("x"))
    assert seen[0] != seen[1] and str(os.getpid()) in seen[0]
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o666 & ~mask
