"""compare on a bag whose recorder never closed it: the recorded parameters still serve."""

from __future__ import annotations

import shutil
import struct
from pathlib import Path

from seesaw_ros.bag import open_bag, recover_bag
from seesaw_ros.bag.mcap_stream import OP_METADATA
from seesaw_ros.cli import main
from seesaw_ros.compare.load import PARAMS_KEY, load_run

REPO = Path(__file__).resolve().parents[3]
EXAMPLE = REPO / "bags" / "no-absorber"


def _killed_copy(tmp_path: Path) -> Path:
    """The example bag as a recorder killed before close leaves it: no metadata.yaml, and
    the file cut before its closing rosbag2 Metadata record."""
    bag = tmp_path / "killed"
    shutil.copytree(EXAMPLE, bag)
    (bag / "metadata.yaml").unlink()
    file = next(bag.glob("*.mcap"))
    data = file.read_bytes()
    pos, last_metadata = 8, None
    while pos + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if opcode == OP_METADATA:
            last_metadata = pos
        if opcode == 0x02:
            break
        pos += 9 + length
    assert last_metadata is not None and last_metadata > 100
    file.write_bytes(data[:last_metadata])
    return bag


def test_recovered_bag_without_params_metadata_compares_like_the_original(tmp_path: Path,
                                                                          capsys) -> None:
    """The example bag predates durable parameters, so its recovery has no seesaw/params:
    load_run takes them from the last recorded simulator/status, and gives the original's
    parameters, variant, schedule, events and plateaus."""
    recovered = tmp_path / "recovered"
    recover_bag(_killed_copy(tmp_path), recovered)
    with open_bag(recovered) as bag:
        assert PARAMS_KEY not in bag.custom_metadata
    original, again = load_run(EXAMPLE), load_run(recovered)
    assert again.params == original.params
    assert (again.variant, again.version) == (original.variant, original.version)
    assert again.schedule == original.schedule
    assert again.events == original.events and again.plateaus == original.plateaus
    assert again.boundaries == original.boundaries
    assert main(["compare", str(recovered), "--out", str(tmp_path / "cmp")]) == 0
    assert "Traceback" not in capsys.readouterr().err
