<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of every seesaw_ros process (nodes, clients, tests, benchmarks),
  loaded through FASTDDS_DEFAULT_PROFILES_FILE unless the user has set that variable.
  Written for Fast DDS 3. Fast DDS 2 (Humble to Jazzy) reads FASTRTPS_DEFAULT_PROFILES_FILE
  and drops a file with a Fast DDS 3 name in it (heartbeat_period): there the rig points
  that variable at a copy with Fast DDS 2's names (heartbeatPeriod), which it writes to the
  temp directory (seesaw_ros.network.fast_dds_2_dialect).

  Participants: announce themselves every 0.5 s (Fast DDS: 3 s), and 20 times at
  0.1 s when they start (Fast DDS: 5). The rig's processes start a second or so apart
  (imports, the compiled kernels); one that missed the others' first announcements
  waited for the next periodic one, and a rig took 3.7 s to come up instead of 1.2 s.
  Announcements go where ROS_AUTOMATIC_DISCOVERY_RANGE sends them.

  Transports: this profile is for ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (the rig's
  default). rmw_fastrtps then adds shared memory (the fast path) and a UDPv4 transport of
  its own; with that alone every process bound its discovery and data ports (7400 + 250 x
  domain + ..., and 7000-7003) on 0.0.0.0. The UDPv4 transport below, limited to
  127.0.0.1 and listed first, takes those ports on loopback. rmw's own UDPv4 transport
  still opens the two sockets it sends from (on 0.0.0.0 and on the external address,
  ephemeral ports), which no profile can remove. Other discovery ranges (the network
  option of seesaw-rig up) load fastdds_profile_network.xml, which keeps Fast DDS's
  transports.

  Writers: a reliable writer repairs a sample that a reader missed only when the reader
  answers a heartbeat. Fast DDS sends one every 3 s by default; every 50 ms bounds the
  delay. Heartbeats go out only while samples are unacknowledged.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>seesaw_ros_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="seesaw_ros_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>seesaw_ros_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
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
