"""The compare report's account of the recorded onset predictions."""

from __future__ import annotations

import json

import pytest

from seesaw_ros.compare.prediction import prediction_lines, summarize_predictions

ONSETS = [8.5066, 4.0480]  # the paper's Q = 1.022 onsets, in any order


def _pred(after_u: float, predicted_u: float | None, method: str = "state_matrix") -> dict:
    return {"type": "prediction", "after_u": after_u, "predicted_u": predicted_u,
            "low": predicted_u, "high": predicted_u, "method": method}


def test_each_prediction_is_held_against_the_next_onset_above_its_wind() -> None:
    """A sweep through the stability window 5.95-8.51 predicts the second onset from the
    plateaus above the window: that is right, not 110 % off the first onset."""
    payloads = [_pred(3.0, None), _pred(3.25, 4.2), _pred(3.75, 4.0481),
                {"type": "identification", "u": 3.75}, _pred(4.0, 4.0482),
                _pred(7.0, 8.9), _pred(8.25, 8.5065), _pred(9.0, 12.0)]
    s = summarize_predictions(payloads, ONSETS)
    assert s["predictions"] == 6 and s["onsets"] == [4.048, 8.5066]
    first, second = s["called"]
    assert (first["after_u"], first["onset"]) == (3.75, 4.048)
    assert first["error"] == pytest.approx(4.0481 / 4.048 - 1)
    assert first["lead"] == pytest.approx(1 - 3.75 / 4.048)
    assert (second["after_u"], second["onset"]) == (8.25, 8.5066)
    final = s["final"]
    assert (final["after_u"], final["onset"], final["error"], final["lead"]) == \
        (9.0, None, None, None)
    json.dumps(s, allow_nan=False)  # compare.json is strict JSON
    text = "\n".join(prediction_lines(s))
    assert "onset 4.0480, first within 2 %: after U = 3.75" in text
    assert "onset 8.5066, first within 2 %: after U = 8.25" in text
    assert "final: after U = 9, predicted U = 12.0000 (state_matrix), no linear onset" in text


def test_an_onset_never_called_and_no_prediction_are_said() -> None:
    s = summarize_predictions([_pred(3.0, 4.5)], [4.048])
    assert s["called"] == [None]
    text = "\n".join(prediction_lines(s))
    assert "onset 4.0480: no prediction within 2 % of it" in text
    assert "error +11.17 %" in text
    none = prediction_lines(summarize_predictions([_pred(3.0, None)], [4.048]))
    assert "- no prediction with a number was recorded" in none
