<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of every seesaw_ros process (nodes, clients, tests, benchmarks),
  loaded through FASTDDS_DEFAULT_PROFILES_FILE unless the user has set that variable.

  A reliable writer repairs a sample that a reader missed (a large state block that did
  not fit the shared-memory segment while that reader was busy) only when the reader
  answers a heartbeat. Fast DDS sends one every 3 s by default, so a single missed block
  held the analysis or the recorder up to 3 s behind the simulator. Every 50 ms bounds
  that delay; heartbeats go out only while samples are unacknowledged.

  Nothing here touches transports or discovery: localhost-only discovery stays as
  ROS_AUTOMATIC_DISCOVERY_RANGE sets it.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="seesaw_ros_writer" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>50000000</nanosec></heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
