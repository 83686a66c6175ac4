"""Atomic writes: an error is about the file asked for, never the temporary one beside it, which is gone."""

from __future__ import annotations

import errno
import os

import pytest

from dustcampaign.io import atomic
from dustcampaign.io.atomic import write_json_atomic, write_text_atomic


def test_writing_over_a_directory_names_it(tmp_path):
    (tmp_path / "out").mkdir()
    with pytest.raises(IsADirectoryError) as caught:
        write_text_atomic(tmp_path / "out", "text")
    assert caught.value.filename == str(tmp_path / "out")
    assert os.listdir(tmp_path) == ["out"], "no temporary file left"


def test_a_folder_that_cannot_hold_the_file_names_the_file(tmp_path):
    (tmp_path / "ro").mkdir()
    os.chmod(tmp_path / "ro", 0o500)
    try:
        if os.access(tmp_path / "ro", os.W_OK):  # root writes anywhere: /proc holds no new files
            target = "/proc/x.gif"
        else:
            target = str(tmp_path / "ro" / "x.gif")
        with pytest.raises(OSError) as caught:
            write_text_atomic(target, "gif")
        assert caught.value.filename == target
    finally:
        os.chmod(tmp_path / "ro", 0o700)


def test_a_full_disk_names_the_file(tmp_path, monkeypatch):
    def full(self, data, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(atomic.Path, "write_text", full)
    with pytest.raises(OSError) as caught:
        write_json_atomic(tmp_path / "campaign.json", {"a": 1})
    assert (caught.value.errno, caught.value.filename) == (errno.ENOSPC, str(tmp_path / "campaign.json"))
    assert str(caught.value) == f"[Errno 28] No space left on device: '{tmp_path / 'campaign.json'}'"
