"""The Foxglove layout of the live view, built with ``foxglove.layouts``.

``seesaw_ros/foxglove_layout.json`` is this layout for a rig in the root namespace (a test
keeps it equal); ``python -m seesaw_ros.live_layout [NAMESPACE]`` prints it for another.
Panels, top to bottom: ψ and w against sim time; the wind U; the amplitude envelope and
the growth rate; the onset state as coloured bands; the latest analysis event.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import foxglove.layouts as fl

from seesaw_ros.live import channel_topic

#: The shipped layout (root namespace).
LAYOUT_FILE = Path(__file__).with_name("foxglove_layout.json")


def _plot(title: str, *series: tuple[str, str], y_label: str) -> fl.PlotPanel:
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=path, label=label, timestamp_method="receiveTime")
               for path, label in series],
        x_axis_val="timestamp", x_axis_label="tau", y_axis_label=y_label, show_legend=True,
        is_synced=True))


def layout(namespace: str = "/") -> fl.Layout:
    """The live view's panels for the rig in ``namespace``."""
    def at(name: str) -> str:
        return channel_topic(namespace, name)

    panels = [
        (3.0, _plot("psi and w", (f"{at('live/state')}.psi", "psi"),
                    (f"{at('live/state')}.w", "w"), y_label="psi, w")),
        (1.0, _plot("wind", (f"{at('live/wind')}.u", "U"), y_label="U")),
        (2.0, _plot("amplitude envelope", (f"{at('live/estimate')}.amplitude", "amplitude"),
                    y_label="amplitude")),
        (1.5, _plot("growth rate", (f"{at('live/estimate')}.growth_rate", "growth rate"),
                    y_label="1/tau")),
        (1.0, fl.StateTransitionsPanel(title="onset state", config=fl.StateTransitionsConfig(
            paths=[fl.StateTransitionsSeries(value=f"{at('live/estimate')}.state",
                                             label="state", timestamp_method="receiveTime")],
            is_synced=True))),
        (1.0, fl.RawMessagesPanel(title="last event", config=fl.RawMessagesConfig(
            topic_path=at("live/events")))),
    ]
    return fl.Layout(content=fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=p, content=c) for p, c in panels]))


def layout_json(namespace: str = "/") -> str:
    """The layout as the JSON the Foxglove app imports (``Import layout from file``)."""
    return json.dumps(json.loads(layout(namespace).to_json()), indent=1) + "\n"


if __name__ == "__main__":
    sys.stdout.write(layout_json(sys.argv[1] if len(sys.argv) > 1 else "/"))
