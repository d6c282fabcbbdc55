<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of seesaw_ros processes that discover beyond this host
  (ROS_AUTOMATIC_DISCOVERY_RANGE other than LOCALHOST, as the network option of
  seesaw-rig up sets): the timings of fastdds_profile.xml, and Fast DDS's own
  transports on every interface. The two files' timings are equal (a test checks it).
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
