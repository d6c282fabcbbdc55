"""Argument groups shared by several sub-commands."""

from __future__ import annotations

import argparse

from seesaw_ros.model.equations import VARIANTS
from seesaw_ros.model.parameters import PRESETS, ModelParameters, resolve


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """``--preset``, ``--params``, ``--set`` and ``--variant``."""
    g = parser.add_argument_group("model")
    g.add_argument("--preset", default="paper", choices=sorted(PRESETS),
                   help="parameter preset (default: paper)")
    g.add_argument("--params", metavar="FILE", help="YAML or JSON parameter file")
    g.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter, e.g. --set Q=1.022 --set beta2=0.028")
    g.add_argument("--variant", default="full", choices=VARIANTS,
                   help="model variant (default: full)")


def model_parameters(args: argparse.Namespace) -> ModelParameters:
    """The parameters the model arguments select."""
    return resolve(preset_name=args.preset, params_file=args.params, overrides=args.overrides)
