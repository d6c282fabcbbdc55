"""Argument groups and argument types shared by several sub-commands.

Every option is checked here, before anything runs or any node starts: an argparse
``type`` that raises :class:`argparse.ArgumentTypeError` becomes one line
``seesaw-rig CMD: error: argument --X: ...`` with exit code 2.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from typing import Any
from collections.abc import Callable
from pathlib import Path

from seesaw_ros.model.options import VARIANTS
from seesaw_ros.model.parameters import PRESETS, ModelParameters, parse_override, resolve

#: Largest number accepted by a numeric option without a tighter bound of its own.
MAX_NUMBER = 1e15
#: Upper bound on a wall-clock timeout, seconds (one week).
MAX_TIMEOUT = 7 * 24 * 3600.0


def number(*, low: float | None = None, high: float | None = MAX_NUMBER, low_open: bool = False,
           integer: bool = False, fix: str = "") -> Callable[[str], float]:
    """An argparse type: a finite number (an ``int`` if ``integer``) in [low, high].

    ``low_open`` excludes ``low`` itself (``> low`` instead of ``>= low``).
    """
    kind = "an integer" if integer else "a number"
    bounds = []
    if low is not None:
        bounds.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        bounds.append(f"<= {high:g}")
    wanted = f"{kind} {' and '.join(bounds)}".strip()

    def parse(text: str) -> float:
        try:
            value: float = int(text, 10) if integer else float(text)
        except ValueError:
            value = math.nan
        ok = math.isfinite(value) and (low is None or value > low or (
            value == low and not low_open)) and (high is None or value <= high)
        if not ok:
            msg = f"{text!r} is not {wanted}{'; ' + fix if fix else ''}"
            raise argparse.ArgumentTypeError(msg)
        return value

    parse.__name__ = "integer" if integer else "number"
    return parse


finite_float = number(low=-MAX_NUMBER)
positive_float = number(low=0.0, low_open=True)
non_negative_float = number(low=0.0)
timeout_seconds = number(low=0.0, low_open=True, high=MAX_TIMEOUT,
                         fix="give the wall seconds to wait, e.g. 600")

_NS_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def ros_namespace(text: str) -> str:
    """An argparse type: a ROS namespace (``/`` or ``/a/b`` or ``rig1``), normalised."""
    tokens = text.strip("/").split("/")
    if text.strip("/") and not all(_NS_TOKEN.match(t) for t in tokens):
        msg = (f"{text!r} is not a ROS namespace; use letters, digits and '_' in names "
               "separated by '/', each starting with a letter or '_', e.g. rig1 or /lab/rig1")
        raise argparse.ArgumentTypeError(msg)
    return "/" + text.strip("/")


def non_empty(text: str) -> str:
    """An argparse type: a non-empty, non-blank string."""
    if not text.strip():
        msg = f"{text!r} is empty; give a value"
        raise argparse.ArgumentTypeError(msg)
    return text


def writable_location(path: str | Path, *, what: str, create: bool = False,
                      probe: bool = False, directory: bool = False) -> Path:
    """Check that ``path`` (a file, or a ``directory``, to be written) can be created.

    The nearest existing ancestor must be a directory; with ``create`` the parent
    directories (and a ``directory`` itself) are made now; with ``probe`` the file is
    opened for appending (and removed again if that created it), which finds /proc,
    read-only and full file systems. Raises a :class:`~seesaw_ros.errors.SeesawError`
    naming ``what`` and the path.
    """
    from seesaw_ros.errors import SeesawError

    p = Path(path)
    if not str(path).strip():
        msg = f"{what} is empty; give a path"
        raise SeesawError(msg)
    ancestor = p if directory else p.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        msg = f"{what} {str(p)!r}: {str(ancestor)!r} is a file, not a directory; give another path"
        raise SeesawError(msg)
    folder = p if directory else p.parent
    try:
        if create:
            folder.mkdir(parents=True, exist_ok=True)
        if folder.exists() and not os.access(folder, os.W_OK | os.X_OK):
            raise PermissionError(13, "Permission denied")
        if probe:
            existed = p.exists()
            with open(p, "ab"):
                pass
            if not existed:
                p.unlink()
    except OSError as exc:
        msg = f"{what} {str(p)!r} cannot be created: {exc.strerror}; give a writable path"
        raise SeesawError(msg) from None
    return p


def check_bag_output(path: str, *, what: str, overwrite: bool) -> None:
    """A bag directory about to be recorded: non-empty, creatable, not an existing bag
    unless ``overwrite``. The recorder checks again; this makes the error one line before
    any node starts."""
    from seesaw_ros.errors import BagError

    p = writable_location(path, what=what, create=True)
    if (p.exists() or p.is_symlink()) and not overwrite:
        msg = f"{what} {path!r} exists already; pass --overwrite or give a new directory"
        raise BagError(msg)
    if p.exists() and not p.is_dir():
        msg = f"{what} {path!r} is a file, not a bag directory; give a new directory"
        raise BagError(msg)


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """``--preset``, ``--params``, ``--set`` and ``--variant``."""
    g = parser.add_argument_group("model")
    g.add_argument("--preset", default="paper", choices=sorted(PRESETS),
                   help="parameter preset (default: paper)")
    g.add_argument("--params", metavar="FILE", help="YAML or JSON parameter file")
    add_set_argument(g, "override one parameter, e.g. --set Q=1.022 --set beta2=0.028")
    g.add_argument("--variant", default="full", choices=VARIANTS,
                   help="model variant (default: full)")


def add_set_argument(group: argparse._ActionsContainer, text: str) -> None:
    """``--set KEY=VALUE`` (or ``KEY:=VALUE``), repeatable, into ``args.overrides``."""
    group.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="KEY=VALUE", type=_override_text, help=text)


def _override_text(text: str) -> str:
    try:
        parse_override(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def model_parameters(args: argparse.Namespace) -> ModelParameters:
    """The parameters the model arguments select."""
    return resolve(preset_name=args.preset, params_file=args.params, overrides=args.overrides)


class RenamedOption(argparse.Action):
    """A removed spelling of an option: using it is a usage error naming the new one."""

    def __init__(self, option_strings: list[str], dest: str, *, new: str,
                 **kwargs: object) -> None:
        self.new = new
        super().__init__(option_strings, dest, **kwargs)  # type: ignore[arg-type]

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        """Refuse the option, pointing to its new name."""
        parser.error(f"argument {option_string}: this option was renamed {self.new} "
                     f"(e.g. {self.new} {values or '9'})")


def figure_formats(text: str) -> tuple[str, ...]:
    """An argparse type: a comma list of figure formats, e.g. ``png,pdf,svg``."""
    from seesaw_ros.report import FIGURE_FORMATS

    formats = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in formats if f not in FIGURE_FORMATS]
    if not formats or bad:
        got = f"unknown format(s) {', '.join(map(repr, bad))}" if bad else f"{text!r}"
        msg = f"{got}: give a comma list of {', '.join(FIGURE_FORMATS)}, e.g. png,pdf"
        raise argparse.ArgumentTypeError(msg)
    return formats


def add_format_argument(parser: argparse.ArgumentParser) -> None:
    """``--format png,pdf,svg`` into ``args.formats`` (default: png)."""
    parser.add_argument("--format", dest="formats", type=figure_formats, default=("png",),
                        metavar="LIST", help="figure formats, a comma list of png, pdf and "
                                             "svg (default: png)")


def add_quiet_argument(parser: argparse.ArgumentParser) -> None:
    """``-q/--quiet``: no progress line on stderr (none is drawn unless it is a TTY)."""
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress on stderr (shown only on a terminal)")


def turbulence_option(text: str) -> dict:
    """An argparse type: a turbulence as JSON or ``key=value,...`` (``buffeting.intensity=``).

    Checked as in a wind command, so a bad value is refused before anything is sent.
    """
    import json

    from seesaw_ros.errors import WindSpecError
    from seesaw_ros.wind.turbulence import turbulence_from_dict

    data: object
    if text.lstrip().startswith("{"):
        try:
            data = json.loads(text)
        except ValueError as exc:
            msg = f"{text!r} is not a JSON object: {exc}"
            raise argparse.ArgumentTypeError(msg) from None
    else:
        data = {}
        for part in filter(None, (p.strip() for p in text.split(","))):
            key, eq, value = part.partition("=")
            if not eq:
                msg = (f"{part!r} is not key=value; give e.g. "
                       "intensity=0.05,time_scale=10,seed=1")
                raise argparse.ArgumentTypeError(msg)
            target: dict[str, Any] = data
            *outer, leaf = key.strip().split(".")
            for name in outer:
                target = target.setdefault(name, {})
            target[leaf] = _scalar(value.strip())
    try:
        return turbulence_from_dict(data, where="turbulence").to_dict()
    except WindSpecError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _scalar(text: str) -> object:
    """``text`` as an int, a float or a string, in that order of preference."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
