"""The build's date (native_fmus.reproducible.source_date_epoch): SOURCE_DATE_EPOCH, else the
commit time of HEAD, else 1980-01-01 outside a git checkout; a bad SOURCE_DATE_EPOCH is a usage
error of ``orthoglide build``."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from native_fmus.reproducible import (FALLBACK_EPOCH, BuildDateError, generation_date_and_time, source_date_epoch,
                                      write_zip)
from orthoglide.cli import main

ROOT = Path(__file__).resolve().parents[3]


def test_source_date_epoch_wins_and_is_written_in_utc(monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    monkeypatch.setenv("TZ", "<+14>-14")
    assert source_date_epoch() == 1700000000
    assert generation_date_and_time(1700000000) == "2023-11-14T22:13:20Z"


def test_without_it_the_date_is_the_commit_of_head_and_outside_a_checkout_1980(monkeypatch, tmp_path):
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    head = subprocess.run(["git", "-C", str(ROOT), "log", "-1", "--format=%ct", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()
    assert source_date_epoch(ROOT) == int(head)
    assert source_date_epoch(tmp_path) == FALLBACK_EPOCH
    assert generation_date_and_time(FALLBACK_EPOCH) == "1980-01-01T00:00:00Z"


def test_zip_entries_carry_the_date_in_a_fixed_order_and_mode(tmp_path):
    import zipfile

    write_zip(tmp_path / "a.zip", {"resources/b.txt": b"b", "binaries/linux64/x.so": b"x", "a.xml": b"a"}, 1700000000)
    with zipfile.ZipFile(tmp_path / "a.zip") as archive:
        infos = archive.infolist()
    assert [i.filename for i in infos] == ["a.xml", "binaries/linux64/x.so", "resources/b.txt"]
    assert {i.date_time for i in infos} == {(2023, 11, 14, 22, 13, 20)}
    assert [i.external_attr >> 16 for i in infos] == [0o100644, 0o100755, 0o100644]


@pytest.mark.parametrize("value", ["yesterday", "-5", "12.5", "100"])
def test_a_bad_source_date_epoch_is_refused_with_its_value(monkeypatch, value):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", value)
    with pytest.raises(BuildDateError, match=f"SOURCE_DATE_EPOCH='{value}'.*1980"):
        source_date_epoch()


def test_orthoglide_build_exits_2_on_a_bad_source_date_epoch(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "soon")
    assert main(["build", "--out", str(tmp_path / "fmus")]) == 2
    assert "SOURCE_DATE_EPOCH='soon'" in capsys.readouterr().err
    assert not (tmp_path / "fmus").exists()
