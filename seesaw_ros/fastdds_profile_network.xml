<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of every seesaw_ros process (nodes, clients, tests, benchmarks),
  loaded through FASTDDS_DEFAULT_PROFILES_FILE unless the user has set that variable.

  Participants: announce themselves every 0.5 s (Fast DDS: 3 s), and 20 times at
  0.1 s when they start (Fast DDS: 5). The rig's processes start a second or so apart
  (imports, the compiled kernels); one that missed the others' first announcements
  waited for the next periodic one, and a rig took 3.7 s to come up instead of 1.2 s.
  Announcements go where ROS_AUTOMATIC_DISCOVERY_RANGE sends them (localhost by
  default); nothing here touches transports, peers or multicast.

  Writers: a reliable writer repairs a sample that a reader missed only when the reader
  answers a heartbeat. Fast DDS sends one every 3 s by default; every 50 ms bounds the
  delay. Heartbeats go out only while samples are unacknowledged.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="seesaw_ros_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="seesaw_ros_writer" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>50000000</nanosec></heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
