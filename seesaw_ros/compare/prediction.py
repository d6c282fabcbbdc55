"""How early and how accurately the live analysis predicted the onset (from the bag).

The predictions come from the recorded ``analysis/prediction`` topic (the analysis does
not recompute them: the identification would add seconds to every comparison). Each is
held against the onset it is about: the first destabilizing boundary of the linear theory
above the wind it was made after. (A sweep through a stability window predicts the
window's end onset from the plateaus above the window, which is right; measured against
the first onset it read as 110 % off.)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from seesaw_ros.bag.reader import recorded_json

#: A prediction this close to its onset (relative) counts as having called it.
CALLED_REL = 0.02


def summarize_predictions(payloads: Iterable[dict[str, Any]], onsets: Sequence[float]
                          ) -> dict[str, Any]:
    """Summary of prediction payloads against the theory's destabilizing ``onsets``.

    Returns ``{"predictions", "onsets", "called", "final"}``: ``predictions`` the number
    of predictions with a number; ``called`` per onset (ascending) the first prediction
    within ``CALLED_REL`` of it, or None; ``final`` the last prediction with a number, or
    None. A prediction is ``{after_u, predicted_u, low, high, method, onset, error,
    lead}``: ``onset`` the first of ``onsets`` above ``after_u`` (None above all of them,
    and ``error``, ``lead`` None: the summary goes into strict JSON), ``error``
    predicted_u / onset - 1, ``lead`` = 1 - after_u / onset (how far below the onset it
    was made).
    """
    ordered = sorted(float(u) for u in onsets)

    def row(p: dict[str, Any]) -> dict[str, Any]:
        onset = next((u for u in ordered if u > p["after_u"]), None)
        return {"after_u": p["after_u"], "predicted_u": p["predicted_u"], "low": p["low"],
                "high": p["high"], "method": p["method"], "onset": onset,
                "error": p["predicted_u"] / onset - 1.0 if onset else None,
                "lead": 1.0 - p["after_u"] / onset if onset else None}

    rows = [row(p) for p in payloads
            if p.get("type") == "prediction" and p.get("predicted_u") is not None]
    called = [next((r for r in rows if r["onset"] == u and r["error"] is not None
                    and abs(r["error"]) <= CALLED_REL), None) for u in ordered]
    return {"predictions": len(rows), "onsets": ordered, "called": called,
            "final": rows[-1] if rows else None}


def onset_prediction(path: Any, onsets: Sequence[float]) -> dict[str, Any]:
    """:func:`summarize_predictions` of the bag's recorded ``analysis/prediction``."""
    return summarize_predictions(recorded_json(path, "analysis/prediction"), onsets)


def _line(label: str, r: dict[str, Any]) -> str:
    text = (f"- {label}: after U = {r['after_u']:g}, predicted U = {r['predicted_u']:.4f} "
            f"({r['method']})")
    if r["onset"] is None:
        return text + ", no linear onset above that wind"
    return (text + f" for the onset at {r['onset']:.4f}: error {100 * r['error']:+.2f} %, "
            f"made {100 * r['lead']:.1f} % below it")


def prediction_lines(summary: dict[str, Any]) -> list[str]:
    """Markdown lines of the summary."""
    lines = ["### Onset prediction (analysis/prediction)", ""]
    if not summary["predictions"]:
        return [*lines, "- no prediction with a number was recorded", ""]
    onsets = summary["onsets"]
    lines.append(f"- {summary['predictions']} predictions with a number; linear onsets "
                 + (", ".join(f"U = {u:.4f}" for u in onsets) if onsets else "none in range"))
    within = f"first within {100 * CALLED_REL:g} %"
    for u, r in zip(onsets, summary["called"], strict=True):
        lines.append(_line(f"onset {u:.4f}, {within}", r) if r else
                     f"- onset {u:.4f}: no prediction within {100 * CALLED_REL:g} % of it")
    lines.append(_line("final", summary["final"]))
    return [*lines, ""]
