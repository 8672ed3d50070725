"""Outputs: atomic writes, the parts a killed writer leaves removed by the next write, checks before work."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from profiles_db.io import OutputPathError, atomic_output, check_output, prepare_output_folder

_WRITER = """
import sys, time
from profiles_db.io import atomic_output
with atomic_output(sys.argv[1]) as part:
    part.write_text("half")
    print(part, flush=True)
    time.sleep(60)
"""


def test_a_killed_writer_s_part_is_removed_by_the_next_write_there(tmp_path):
    target = tmp_path / "table.nc"
    writer = subprocess.Popen([sys.executable, "-c", _WRITER, str(target)], stdout=subprocess.PIPE, text=True)
    part = tmp_path / writer.stdout.readline().strip().rpartition("/")[2]
    assert part.exists() and part.name.startswith(".table.nc.")
    os.kill(writer.pid, signal.SIGKILL)
    writer.wait()
    assert part.exists() and not target.exists()  # what SIGKILL leaves: the part, no table
    with atomic_output(tmp_path / "other.nc") as temporary:
        temporary.write_text("done")
    assert not part.exists() and (tmp_path / "other.nc").read_text() == "done"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.nc"]


def test_only_stale_parts_are_removed(tmp_path):
    with atomic_output(tmp_path / "live.nc") as live:  # this process's own part, being written
        elsewhere = tmp_path / ".x.nc.some_other_host-1.abcd.part"  # another host's: its process may run
        elsewhere.write_text("")
        old = tmp_path / ".y.nc.some_other_host-2.efgh.part"
        old.write_text("")
        two_days = time.time() - 2 * 86400
        os.utime(old, (two_days, two_days))  # older than any write takes
        check_output(tmp_path / "z.nc")
        assert live.exists() and elsewhere.exists() and not old.exists()


def test_outputs_are_checked_with_the_fix_named(tmp_path, monkeypatch):
    with pytest.raises(OutputPathError, match=r"--output .*/missing/t.nc: the folder .*/missing does not exist"):
        check_output(tmp_path / "missing" / "t.nc")
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputPathError, match=r"--output .*/file is a file; give a folder for the outputs"):
        prepare_output_folder(tmp_path / "file")
    assert prepare_output_folder(tmp_path / "new" / "deeper").is_dir()

    def refused(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr("profiles_db.io._atomic.tempfile.mkstemp", refused)  # as a read-only folder (even as root)
    with pytest.raises(OutputPathError, match=r"cannot write in .* \(Permission denied\); choose a folder you can"):
        check_output(tmp_path / "t.nc", "--plot")
