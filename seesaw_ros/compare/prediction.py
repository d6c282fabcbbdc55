"""How early and how accurately the live analysis predicted the onset (from the bag).

The predictions come from the recorded ``analysis/prediction`` topic (the analysis does
not recompute them: the identification would add seconds to every comparison); the onset
they are held against is the first destabilizing boundary of the linear theory.
"""

from __future__ import annotations

import math
from typing import Any

from seesaw_ros.bag.reader import recorded_json

#: A prediction this close to the onset (relative) counts as having called it.
CALLED_REL = 0.02


def onset_prediction(path: Any, onset: float | None) -> dict[str, Any]:
    """Summary of the bag's recorded predictions against the theory's ``onset``.

    Returns ``{"predictions", "onset", "first_called", "final"}``: ``predictions`` the
    number of predictions with a number; ``first_called`` the first within
    ``CALLED_REL`` of the onset as ``{after_u, predicted_u, error, lead}`` (``lead`` =
    1 - after_u / onset, how far below the onset it was made), None if none did;
    ``final`` the last prediction with a number, likewise, or None.
    """
    preds = [p for p in recorded_json(path, "analysis/prediction")
             if p.get("type") == "prediction" and p.get("predicted_u") is not None]

    def row(p: dict[str, Any]) -> dict[str, Any]:
        err = p["predicted_u"] / onset - 1.0 if onset else math.nan
        lead = 1.0 - p["after_u"] / onset if onset else math.nan
        return {"after_u": p["after_u"], "predicted_u": p["predicted_u"], "low": p["low"],
                "high": p["high"], "method": p["method"], "error": err, "lead": lead}

    called = next((p for p in preds if onset and
                   abs(p["predicted_u"] / onset - 1.0) <= CALLED_REL), None)
    return {"predictions": len(preds), "onset": onset,
            "first_called": row(called) if called else None,
            "final": row(preds[-1]) if preds else None}


def prediction_lines(summary: dict[str, Any]) -> list[str]:
    """Markdown lines of the summary."""
    lines = ["### Onset prediction (analysis/prediction)", ""]
    if not summary["predictions"]:
        return [*lines, "- no prediction with a number was recorded", ""]
    onset = summary["onset"]
    lines.append(f"- {summary['predictions']} predictions with a number; linear onset "
                 + (f"U = {onset:.4f}" if onset else "none in range"))
    for key, label in (("first_called", f"first within {100 * CALLED_REL:g} %"),
                       ("final", "final")):
        r = summary[key]
        if r is None:
            lines.append(f"- {label}: none")
            continue
        lines.append(f"- {label}: after U = {r['after_u']:g}, predicted U = "
                     f"{r['predicted_u']:.4f} ({r['method']}), error {100 * r['error']:+.2f} %, "
                     f"made {100 * r['lead']:.1f} % below the onset")
    return [*lines, ""]
