<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of seesaw_ros processes that discover beyond this host
  (ROS_AUTOMATIC_DISCOVERY_RANGE other than LOCALHOST, as the network option of
  seesaw-rig up sets): the timings of fastdds_profile.xml, and Fast DDS's own
  transports on every interface. The two files' timings are equal (a test checks it).

  Socket buffers of 4 MB (Fast DDS: the system default, 212 KB on Linux): a state block
  is up to 393 KB, and the receiver of a split rig overflowed its 212 KB buffer 28 721
  times in one sweep (UDP RcvbufErrors), each a repair; with 4 MB, a few hundred, and the
  sweep took 1.0-1.4 s instead of 2.2 s. The kernel caps the size at net.core.rmem_max
  and wmem_max (raise them to 4194304 on every host).
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="seesaw_ros_participant" is_default_profile="true">
      <rtps>
        <builtinTransports sockets_size="4194304">DEFAULT</builtinTransports>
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
