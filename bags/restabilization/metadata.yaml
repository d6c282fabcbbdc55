rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 57998000000001
  starting_time:
    nanoseconds_since_epoch: 2000000000
  message_count: 211
  topics_with_message_count:
  - topic_metadata:
      name: /seesaw_example/clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
    message_count: 23
  - topic_metadata:
      name: /seesaw_example/state
      type: std_msgs/msg/Float64MultiArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
    message_count: 18
  - topic_metadata:
      name: /seesaw_example/joint_states
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 8
  - topic_metadata:
      name: /seesaw_example/wind/applied
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 17
  - topic_metadata:
      name: /seesaw_example/simulator/status
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 11
  - topic_metadata:
      name: /seesaw_example/wind/schedule
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 100
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 4
  - topic_metadata:
      name: /seesaw_example/wind/status
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 1
  - topic_metadata:
      name: /seesaw_example/wind/progress
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 31
  - topic_metadata:
      name: /seesaw_example/analysis/estimate
      type: std_msgs/msg/Float64MultiArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
    message_count: 17
  - topic_metadata:
      name: /seesaw_example/analysis/plateaus
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 29
  - topic_metadata:
      name: /seesaw_example/analysis/events
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 16
  - topic_metadata:
      name: /seesaw_example/recorder/status
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 5
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 2147483647
          nsec: 4294967295
        lifespan:
          sec: 2147483647
          nsec: 4294967295
        liveliness: automatic
        liveliness_lease_duration:
          sec: 2147483647
          nsec: 4294967295
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
    message_count: 31
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - restabilization_0.mcap
  files:
  - path: restabilization_0.mcap
    starting_time:
      nanoseconds_since_epoch: 2000000000
    duration:
      nanoseconds: 57998000000001
    message_count: 211
  custom_data:
    seesaw/namespace: /seesaw_example
    seesaw/recorder_version: 0.1.0
    seesaw/command: seesaw-rig bag make-examples --out bags (seesaw_ros 0.1.0)
    seesaw/wind_schedule: '{"times": [0.0, 0.0, 2000.0, 2000.0, 4000.0, 4000.0, 6000.0,
      6000.0, 8000.0, 8000.0, 10000.0, 10000.0, 12000.0, 12000.0, 14000.0, 14000.0,
      16000.0, 16000.0, 18000.0, 18000.0, 20000.0, 20000.0, 22000.0, 22000.0, 24000.0,
      24000.0, 26000.0, 26000.0, 28000.0, 28000.0, 30000.0, 30000.0, 32000.0, 32000.0,
      34000.0, 34000.0, 36000.0, 36000.0, 38000.0, 38000.0, 40000.0, 40000.0, 42000.0,
      42000.0, 44000.0, 44000.0, 46000.0, 46000.0, 48000.0, 48000.0, 50000.0, 50000.0,
      52000.0, 52000.0, 54000.0, 54000.0, 56000.0, 56000.0, 58000.0], "values": [0.0,
      3.0, 3.0, 3.5, 3.5, 4.0, 4.0, 4.5, 4.5, 5.0, 5.0, 5.5, 5.5, 6.0, 6.0, 6.5, 6.5,
      7.0, 7.0, 7.5, 7.5, 8.0, 8.0, 8.5, 8.5, 9.0, 9.0, 9.5, 9.5, 10.0, 10.0, 9.5,
      9.5, 9.0, 9.0, 8.5, 8.5, 8.0, 8.0, 7.5, 7.5, 7.0, 7.0, 6.5, 6.5, 6.0, 6.0, 5.5,
      5.5, 5.0, 5.0, 4.5, 4.5, 4.0, 4.0, 3.5, 3.5, 3.0, 3.0], "kicks": [[0.0, 0.001],
      [2000.0, 0.001], [4000.0, 0.001], [6000.0, 0.001], [8000.0, 0.001], [10000.0,
      0.001], [12000.0, 0.001], [14000.0, 0.001], [16000.0, 0.001], [18000.0, 0.001],
      [20000.0, 0.001], [22000.0, 0.001], [24000.0, 0.001], [26000.0, 0.001], [28000.0,
      0.001], [30000.0, 0.001], [32000.0, 0.001], [34000.0, 0.001], [36000.0, 0.001],
      [38000.0, 0.001], [40000.0, 0.001], [42000.0, 0.001], [44000.0, 0.001], [46000.0,
      0.001], [48000.0, 0.001], [50000.0, 0.001], [52000.0, 0.001], [54000.0, 0.001],
      [56000.0, 0.001]], "plateaus": [[0.0, 2000.0, 3.0, "up"], [2000.0, 4000.0, 3.5,
      "up"], [4000.0, 6000.0, 4.0, "up"], [6000.0, 8000.0, 4.5, "up"], [8000.0, 10000.0,
      5.0, "up"], [10000.0, 12000.0, 5.5, "up"], [12000.0, 14000.0, 6.0, "up"], [14000.0,
      16000.0, 6.5, "up"], [16000.0, 18000.0, 7.0, "up"], [18000.0, 20000.0, 7.5,
      "up"], [20000.0, 22000.0, 8.0, "up"], [22000.0, 24000.0, 8.5, "up"], [24000.0,
      26000.0, 9.0, "up"], [26000.0, 28000.0, 9.5, "up"], [28000.0, 30000.0, 10.0,
      "up"], [30000.0, 32000.0, 9.5, "down"], [32000.0, 34000.0, 9.0, "down"], [34000.0,
      36000.0, 8.5, "down"], [36000.0, 38000.0, 8.0, "down"], [38000.0, 40000.0, 7.5,
      "down"], [40000.0, 42000.0, 7.0, "down"], [42000.0, 44000.0, 6.5, "down"], [44000.0,
      46000.0, 6.0, "down"], [46000.0, 48000.0, 5.5, "down"], [48000.0, 50000.0, 5.0,
      "down"], [50000.0, 52000.0, 4.5, "down"], [52000.0, 54000.0, 4.0, "down"], [54000.0,
      56000.0, 3.5, "down"], [56000.0, 58000.0, 3.0, "down"]], "horizon": 58000.0,
      "final": true}'
    seesaw/params: '{"eps": 0.00133, "beta1": 1.285, "beta2": 0.028, "q": 1.022, "eta1":
      0.024, "eta2": 0.0, "eta3": 0.33, "eta4": 0.0, "eta5": 0.0, "eta6": 0.0, "eta7":
      0.07272727272727272, "cn": [-3.0, 5.867], "u_min": 0.05}'
    seesaw/variant: '"full"'
    seesaw/version: '"0.1.0"'
  ros_distro: kilted
