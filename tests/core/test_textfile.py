"""read_text_file: regular files only, bounded, UTF-8, one-line errors of the caller's type."""

from __future__ import annotations

import os
import threading

import pytest

from seesaw_ros.errors import ParameterFileError
from seesaw_ros.textfile import read_text_file


def _read(path, **kw):
    return read_text_file(path, what="parameter file", error=ParameterFileError, **kw)


def test_reads_a_regular_utf8_file(tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text("q: 1.022  # ü\n", encoding="utf-8")
    assert _read(p) == "q: 1.022  # ü\n"


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    result: list[BaseException] = []

    def read_fifo() -> None:
        with pytest.raises(ParameterFileError) as caught:
            _read(fifo)
        result.append(caught.value)

    t = threading.Thread(target=read_fifo)
    t.start()
    t.join(20.0)
    blocked = t.is_alive()
    if blocked:  # unblock the reader so the test process can exit
        with open(fifo, "wb"):
            pass
        t.join()
    assert not blocked, "read_text_file blocked on a FIFO"
    assert "not a regular file" in str(result[0])


@pytest.mark.parametrize("path", ["/dev/zero", "/dev/null", "/proc"])
def test_devices_and_directories_are_refused(path):
    with pytest.raises(ParameterFileError, match="not a regular file"):
        _read(path)


def test_a_file_over_the_limit_is_refused(tmp_path):
    p = tmp_path / "big.csv"
    p.write_bytes(b"0,1\n" * 100)
    with pytest.raises(ParameterFileError, match="limit is 10 bytes"):
        _read(p, limit=10)


def test_binary_is_refused_with_the_byte_offset(tmp_path):
    p = tmp_path / "bin.yaml"
    p.write_bytes(b"q: 1\n\xff\xfe")
    with pytest.raises(ParameterFileError, match=r"not UTF-8 text \(byte 5\)"):
        _read(p)


def test_a_missing_file_names_the_path(tmp_path):
    with pytest.raises(ParameterFileError, match=r"'.*nope.yaml' cannot be read: No such file"):
        _read(tmp_path / "nope.yaml")
