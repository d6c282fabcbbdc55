r"""The profile plug-in registry: the base class, the protocol and the type table.

A profile type is a frozen dataclass derived from :class:`ProfileBase`, decorated with
:func:`register`; it declares ``kind`` (its ``type`` name) and its
:class:`~seesaw_ros.wind.fields.Key`\ s, from which
:func:`~seesaw_ros.wind.profiles.profile_from_dict` checks unknown and missing keys and
:mod:`seesaw_ros.wind.schema` writes the JSON Schema, and may override
:meth:`ProfileBase.from_dict`. Adding a profile touches one place: its own module.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol, TypeVar

from seesaw_ros.wind.fields import Key
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.turbulence import Turbulence


@dataclass(frozen=True)
class Context:
    """Where a profile dict sits and how its csv paths resolve (see :func:`profile_from_dict`)."""

    where: str = "profile"
    base_dir: str | Path | None = None
    csv_dir: str | Path | None = None

    def path(self, key: str) -> str:
        """The path of ``key`` in the enclosing document."""
        return f"{self.where}.{key}" if self.where else key


_P = TypeVar("_P", bound="ProfileBase")


class ProfileBase:
    """What every profile class provides; subclasses are frozen dataclasses.

    ``kind`` is its ``type`` name, ``keys`` its keys (besides ``type``), ``one_of`` groups
    of keys of which exactly one group is given (checked by the class, documented in the
    schema).
    """

    kind: ClassVar[str]
    keys: ClassVar[tuple[Key, ...]]
    one_of: ClassVar[tuple[tuple[str, ...], ...]] = ()

    @classmethod
    def from_dict(cls: type[_P], args: Mapping[str, Any], ctx: Context
                  ) -> _P:
        """The profile of ``args`` (the dict without ``type``, keys already checked)."""
        del ctx
        kwargs = dict(args)
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            if (f.init and f.name not in kwargs and f.default is dataclasses.MISSING
                    and f.default_factory is dataclasses.MISSING):
                kwargs[f.name] = None
        return cls(**kwargs)


class Profile(Protocol):
    """What code using a profile may rely on (every registered class provides it)."""

    kind: ClassVar[str]
    kick: float
    turbulence: Turbulence | None

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau (inf: held for ever)."""

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""

    def summary(self) -> str:
        """One-line human description."""


#: Profile classes by their ``type`` name, in registration order.
PROFILE_TYPES: dict[str, type[ProfileBase]] = {}


def register(cls: type[_P]) -> type[_P]:
    """Class decorator: make ``cls`` a profile type (``cls.kind`` must be new)."""
    if cls.kind in PROFILE_TYPES:
        msg = f"profile type {cls.kind!r} is already registered by {PROFILE_TYPES[cls.kind]!r}"
        raise ValueError(msg)
    PROFILE_TYPES[cls.kind] = cls
    return cls


def allowed_keys(cls: type[ProfileBase]) -> tuple[str, ...]:
    """``type``, then the required keys, then the optional ones, as declared."""
    return ("type", *(k.name for k in cls.keys if k.required),
            *(k.name for k in cls.keys if not k.required))
