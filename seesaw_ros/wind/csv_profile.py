"""The csv wind profile: tabulated (t, U) rows from a table or a file.

Files are read with the ``csv`` module (quoted fields work), one row t,U per line, an
optional header naming the columns (``t`` or ``tau``, and ``U``) in either order; blank
lines and lines starting with ``#`` are skipped. Errors name the file and the line.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import KW_ONLY, dataclass
from pathlib import Path
from typing import Any, ClassVar

from seesaw_ros.errors import WindSpecError
from seesaw_ros.textfile import read_text_file
from seesaw_ros.wind.assemble import (
    assemble,
    check_common,
    extras,
    fmt,
    turbulence_dict,
    turbulence_spec,
)
from seesaw_ros.wind.fields import (
    KICK,
    MAX_CSV_BYTES,
    MAX_DURATION,
    MAX_LEVELS,
    MIN_INTERVAL,
    RAMP_IN,
    TURBULENCE,
    WIND_SCHEMA,
    FieldError,
    Key,
    check_number,
    check_sequence,
    check_total,
    check_wind,
    set_field,
    show,
)
from seesaw_ros.wind.registry import Context, ProfileBase
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.turbulence import Turbulence

_CSV_T = ("t", "tau")
_CSV_U = ("u",)


@dataclass(frozen=True)
class CsvProfile(ProfileBase):
    """Tabulated wind: rows (t, U), t relative to the body start, linear in between.

    Times start at 0, never decrease, and are either equal (a step; at most two rows
    per time) or at least MIN_INTERVAL apart. Runs of rows with equal U and rising t
    are plateaus. ``u1`` of the last row holds after the end.

    Attributes:
        rows: (t, U) pairs, at least two, the last time > 0.
        kick: psi' impulse at the start of each plateau (or of the body if none); 0 = none.
        ramp_in: lead-in ramp time from the current wind to the first row; 0 = step.
        source: where the rows came from (informational).
    """

    rows: tuple[tuple[float, float], ...]
    _: KW_ONLY
    kick: float = 0.0
    ramp_in: float = 0.0
    source: str = ""
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "csv"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("path", {"type": "string", "minLength": 1},
            "csv file of rows t,U (header optional); on the wind node inside its csv_dir"),
        Key("rows", {"type": "array", "minItems": 2, "maxItems": MAX_LEVELS,
                     "items": {"type": "array", "minItems": 2, "maxItems": 2,
                               "prefixItems": [{"type": "number", "minimum": 0.0},
                                               WIND_SCHEMA]}},
            "the table itself: [t, U] rows, t from 0, relative to the body start"),
        Key("source", {"type": "string"}, "informational, with rows: where they came from",
            default=""),
        KICK, RAMP_IN, TURBULENCE)
    one_of: ClassVar[tuple[tuple[str, ...], ...]] = (("path",), ("rows",))

    def __post_init__(self) -> None:
        rows = check_sequence(self.kind, "rows", self.rows)
        if len(rows) < 2:
            raise FieldError(self.kind, "rows", f"must hold at least two rows, got {len(rows)}")
        if len(rows) > MAX_LEVELS:
            msg = f"has {len(rows)} rows, more than MAX_LEVELS = {MAX_LEVELS}"
            raise FieldError(self.kind, "rows", msg)
        clean: list[tuple[float, float]] = []
        for i, row in enumerate(rows):
            key = f"rows[{i}]"
            if (isinstance(row, (str, bytes, Mapping)) or not isinstance(row, Sequence)
                    or len(row) != 2):
                raise FieldError(self.kind, key, f"must be a [t, U] pair, got {show(row)}",
                                  row=i)
            try:
                t = check_number(self.kind, f"{key}.t", row[0])
                u = check_wind(self.kind, f"{key}.U", row[1])
            except FieldError as exc:
                raise FieldError(self.kind, exc.key, exc.problem, row=i) from None
            self._check_time(i, t, clean)
            clean.append((t, u))
        if clean[-1][0] == 0.0:
            last = len(clean) - 1
            msg = "= 0.0 ends the profile where it starts; the last time must be > 0"
            raise FieldError(self.kind, f"rows[{last}].t", msg, row=last)
        set_field(self, "rows", tuple(clean))
        check_common(self, "kick", "turbulence", "ramp_in")
        if not isinstance(self.source, str):
            raise FieldError(self.kind, "source", f"must be a string, got {show(self.source)}")
        check_total(self.kind, self.duration)

    def _check_time(self, i: int, t: float, prev: list[tuple[float, float]]) -> None:
        key = f"rows[{i}].t"
        if i == 0 and t != 0.0:
            msg = f"must be 0 (times are relative to the start), got {t!r}"
            raise FieldError(self.kind, key, msg, row=i)
        if t > MAX_DURATION:
            msg = f"must be <= MAX_DURATION = {MAX_DURATION:g} tau, got {t!r}"
            raise FieldError(self.kind, key, msg, row=i)
        if not prev:
            return
        gap = t - prev[-1][0]
        if gap < 0.0:
            msg = f"= {t!r} is before the previous time {prev[-1][0]!r} (times must not decrease)"
            raise FieldError(self.kind, key, msg, row=i)
        if 0.0 < gap < MIN_INTERVAL:
            msg = (f"= {t!r} is {gap:.3g} tau after the previous time; it must be equal "
                   f"(a step) or at least MIN_INTERVAL = {MIN_INTERVAL:g} tau later")
            raise FieldError(self.kind, key, msg, row=i)
        if gap == 0.0 and len(prev) >= 2 and prev[-2][0] == t:
            msg = f"= {t!r} is the third row at that time (a step takes two rows)"
            raise FieldError(self.kind, key, msg, row=i)

    @classmethod
    def from_text(cls, text: str, *, source: str = "", kick: float = 0.0, ramp_in: float = 0.0,
                  turbulence: Turbulence | None = None) -> CsvProfile:
        """Parse CSV text: columns t,U (header optional, either order with a header).

        Blank lines and lines starting with '#' are skipped.
        """
        where = source or "csv"
        order = (0, 1)
        rows: list[tuple[float, float]] = []
        lines: list[int] = []
        first = True
        for lineno, line in enumerate(text.splitlines(), start=1):
            stripped = line.strip()
            if not stripped or stripped.startswith("#"):
                continue
            try:
                fields = [f.strip() for f in next(csv.reader([stripped], strict=True))]
            except csv.Error as exc:
                msg = f"{where} line {lineno}: not a csv line ({exc})"
                raise WindSpecError(msg) from None
            if len(fields) != 2:
                msg = f"{where} line {lineno}: expected 2 columns t,U, got {len(fields)}"
                raise WindSpecError(msg)
            try:
                values = (float(fields[0]), float(fields[1]))
            except ValueError:
                if not first:
                    msg = f"{where} line {lineno}: not a pair of numbers t,U"
                    raise WindSpecError(msg) from None
                order = cls._header(where, lineno, fields)
                first = False
                continue
            first = False
            rows.append((values[order[0]], values[order[1]]))
            lines.append(lineno)
            if len(rows) > MAX_LEVELS:
                msg = f"{where} line {lineno}: more than MAX_LEVELS = {MAX_LEVELS} rows"
                raise WindSpecError(msg)
        if not rows:
            msg = f"{where}: no data rows"
            raise WindSpecError(msg)
        try:
            return cls(tuple(rows), kick=kick, ramp_in=ramp_in, source=source,
                       turbulence=turbulence)
        except FieldError as exc:
            if exc.row is None or exc.key is None:
                raise
            msg = f"{where} line {lines[exc.row]}: {exc.key.split('.')[-1]} {exc.problem}"
            raise WindSpecError(msg) from None

    @staticmethod
    def _header(where: str, lineno: int, fields: list[str]) -> tuple[int, int]:
        names = [f.lower() for f in fields]
        if names[0] in _CSV_T and names[1] in _CSV_U:
            return (0, 1)
        if names[0] in _CSV_U and names[1] in _CSV_T:
            return (1, 0)
        msg = f"{where} line {lineno}: header must name columns t and U"
        raise WindSpecError(msg)

    @classmethod
    def from_path(cls, path: str | Path, *, kick: float = 0.0, ramp_in: float = 0.0,
                  turbulence: Turbulence | None = None) -> CsvProfile:
        """Read a CSV file (see :meth:`from_text`); ``source`` records the path."""
        p = Path(path)
        text = read_text_file(p, what="csv file", error=WindSpecError, limit=MAX_CSV_BYTES)
        return cls.from_text(text, source=str(p), kick=kick, ramp_in=ramp_in,
                             turbulence=turbulence)

    @classmethod
    def from_dict(cls, args: Mapping[str, Any], ctx: Context) -> CsvProfile:
        """From ``rows``, or from the file ``path`` (confined to ``ctx.csv_dir`` if set)."""
        opts = {k: args[k] for k in ("kick", "ramp_in", "turbulence") if k in args}
        if ("path" in args) == ("rows" in args):
            msg = f"{ctx.where} of type 'csv' needs exactly one of path or rows"
            raise WindSpecError(msg)
        if "rows" in args:
            rows = check_sequence(cls.kind, "rows", args["rows"])
            return cls(tuple(rows), source=args.get("source", ""), **opts)
        if "source" in args:
            msg = f"{ctx.path('source')} is set from path; give it only with rows"
            raise WindSpecError(msg)
        path = args["path"]
        if not isinstance(path, str) or not path:
            msg = f"{ctx.path('path')} must be a non-empty string, got {show(path)}"
            raise WindSpecError(msg)
        if ctx.csv_dir is not None:
            p = confined_path(path, ctx.csv_dir, key=ctx.path("path"))
        else:
            p = Path(path)
            if ctx.base_dir is not None and not p.is_absolute():
                p = Path(ctx.base_dir) / p
        if "turbulence" in opts:
            opts["turbulence"] = turbulence_spec(cls.kind, opts["turbulence"])
        return cls.from_path(p, **opts)

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        return self.ramp_in + self.rows[-1][0]

    def _plateaus(self) -> list[tuple[float, float, float]]:
        out: list[tuple[float, float, float]] = []
        i, n = 0, len(self.rows)
        while i < n - 1:
            j = i
            while j + 1 < n and self.rows[j + 1][1] == self.rows[i][1]:
                j += 1
            if self.rows[j][0] > self.rows[i][0]:
                out.append((self.rows[i][0], self.rows[j][0], self.rows[i][1]))
            i = max(j, i + 1)
        return out

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return assemble(t0, u_now, ramp_in=self.ramp_in, points=list(self.rows),
                         plateaus=self._plateaus(), kick=self.kick,
                        turbulence=self.turbulence)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the rows themselves, so a record does not depend on the file)."""
        d: dict[str, Any] = {"type": self.kind, "rows": [list(r) for r in self.rows],
                             "kick": self.kick, "ramp_in": self.ramp_in,
                             **turbulence_dict(self.turbulence)}
        if self.source:
            d["source"] = self.source
        return d

    def summary(self) -> str:
        """One-line human description."""
        us = [u for _, u in self.rows]
        src = f" from {self.source!r}" if self.source else ""
        return (f"csv {len(self.rows)} rows{src}, U={fmt(min(us))} .. {fmt(max(us))}, "
                f"{fmt(self.rows[-1][0])} tau"
                f"{extras(self.kick, self.ramp_in, turbulence=self.turbulence)}")


def confined_path(path: str, directory: str | Path, *, key: str = "path") -> Path:
    """``path`` (relative to ``directory`` unless absolute) resolved, if it lies in it.

    Symlinks and ``..`` are resolved first, so neither leads out of ``directory``.

    Raises:
        WindSpecError: the resolved path is outside ``directory``.
    """
    root = Path(directory).resolve()
    p = Path(path)
    resolved = (p if p.is_absolute() else root / p).resolve()
    if not resolved.is_relative_to(root):
        msg = (f"{key} {path!r} is outside the csv directory {str(root)!r}; put the file "
               "there (wind node parameter csv_dir)")
        raise WindSpecError(msg)
    return resolved
