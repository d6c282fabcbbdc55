"""Test-run environment: localhost-only DDS and a domain id of this run's own."""

from __future__ import annotations

import os
import random

# Before numpy loads: small matrices, and OpenBLAS threads contend on a loaded machine.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
from seesaw_ros.launcher import use_fastdds_profile

# Hard rule: nothing a test starts may discover beyond localhost, and parallel runs must
# not see each other. Set before any rclpy import so every child process inherits it.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
if "SEESAW_TEST_DOMAIN_ID" not in os.environ:
    # 1..101 stays clear of the default domain 0 and of the ephemeral port range.
    os.environ["SEESAW_TEST_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
os.environ["ROS_DOMAIN_ID"] = os.environ["SEESAW_TEST_DOMAIN_ID"]
# The rig's DDS profile for in-process clients too, as every rig process gets it.
use_fastdds_profile(os.environ)
