"""The shared progress line (stderr, only on a terminal) and the figure formats."""

from __future__ import annotations

import io

import pytest

from seesaw_ros.cli import build_parser
from seesaw_ros.progress import Progress
from seesaw_ros.report import plotting


class Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_progress_draws_stages_on_a_terminal_only() -> None:
    tty = Terminal()
    with Progress("demo", 2, stream=tty) as p:
        p("first")
        p("second")
    text = tty.getvalue()
    assert text.startswith("\rdemo: [1/2] first (0 s)")
    assert "\rdemo: [2/2] second" in text and text.rstrip(" \n").endswith(" s)")
    assert text.endswith("\n")
    assert text.rsplit("\r", 1)[-1].startswith("demo: [2/2] second, done")
    for stream, quiet in ((io.StringIO(), False), (Terminal(), True)):
        with Progress("demo", 2, stream=stream, quiet=quiet) as p:
            p("first")
        assert stream.getvalue() == ""


def test_progress_skips_redraws_but_never_the_last() -> None:
    tty = Terminal()
    with Progress("many", 1000, stream=tty) as p:
        for i in range(1000):
            p(f"item {i}")
    draws = tty.getvalue().split("\r")[1:]
    assert len(draws) < 100
    assert draws[-2].startswith("many: [1000/1000] item 999")


def test_save_all_writes_each_format_reproducibly(tmp_path) -> None:
    magic = {"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}
    fig, (ax,) = plotting.figure()
    ax.plot([0, 1], [0, 1], label="line")
    ax.legend()
    first = plotting.save_all(fig, tmp_path / "f", ("png", "pdf", "svg"))
    assert [p.suffix for p in first] == [".png", ".pdf", ".svg"]
    again = plotting.save_all(fig, tmp_path / "g.png", ("pdf", "svg"))
    for path in first:
        assert path.read_bytes().startswith(magic[path.suffix[1:]])
    for a, b in zip(first[1:], again):
        assert a.read_bytes() == b.read_bytes()  # no creation date in PDF or SVG
    with pytest.raises(ValueError, match="gif"):
        plotting.save_all(fig, tmp_path / "x", ("gif",))


@pytest.mark.parametrize("command", [["figures", "--out", "d"], ["compare", "BAG"]])
def test_format_and_quiet_options(command: list[str]) -> None:
    args = build_parser().parse_args([*command, "--format", "svg, PDF,svg", "-q"])
    assert args.formats == ("svg", "pdf") and args.quiet
    assert build_parser().parse_args(command).formats == ("png",)


def test_bag_export_and_recover_report_progress_on_stderr_only(tmp_path, monkeypatch,
                                                                capsys) -> None:
    from pathlib import Path

    from seesaw_ros.cli import main

    bag = str(Path(__file__).resolve().parents[3] / "bags" / "no-absorber")
    err = Terminal()
    monkeypatch.setattr("sys.stderr", err)
    assert main(["bag", "export", bag, "--topic", "state", "--out",
                 str(tmp_path / "s.csv")]) == 0
    assert main(["bag", "recover", bag, str(tmp_path / "rec")]) == 0
    out = capsys.readouterr().out
    text = err.getvalue()
    assert "bag export /seesaw_example/state: [" not in text  # no total: no [i/n]
    assert "message 20/20, done" in text and "bag recover: scanning" in text
    assert "\r" not in out and out.count("\n") == 2
    err.seek(0)
    err.truncate(0)
    assert main(["bag", "export", bag, "--topic", "state", "--out",
                 str(tmp_path / "q.csv"), "--quiet"]) == 0
    assert err.getvalue() == ""
