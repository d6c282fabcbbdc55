rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 63998000000001
  starting_time:
    nanoseconds_since_epoch: 2000000000
  message_count: 177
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
    message_count: 25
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
    message_count: 20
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
    message_count: 10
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
    message_count: 19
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
    message_count: 10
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
    message_count: 5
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
    message_count: 18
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
    message_count: 19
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
    message_count: 16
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
    message_count: 3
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
    message_count: 26
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - no-absorber_0.mcap
  files:
  - path: no-absorber_0.mcap
    starting_time:
      nanoseconds_since_epoch: 2000000000
    duration:
      nanoseconds: 63998000000001
    message_count: 177
  custom_data:
    seesaw/namespace: /seesaw_example
    seesaw/recorder_version: 0.1.0
    seesaw/command: seesaw-rig bag make-examples --out bags (seesaw_ros 0.1.0)
    seesaw/wind_schedule: '{"times": [0.0, 0.0, 4000.0, 4000.0, 8000.0, 8000.0, 12000.0,
      12000.0, 16000.0, 16000.0, 20000.0, 20000.0, 24000.0, 24000.0, 28000.0, 28000.0,
      32000.0, 32000.0, 36000.0, 36000.0, 40000.0, 40000.0, 44000.0, 44000.0, 48000.0,
      48000.0, 52000.0, 52000.0, 56000.0, 56000.0, 60000.0, 60000.0, 64000.0], "values":
      [0.0, 0.5, 0.5, 0.6, 0.6, 0.7, 0.7, 0.8, 0.8, 0.9, 0.9, 1.0, 1.0, 1.1, 1.1,
      1.2, 1.2, 1.3, 1.3, 1.4, 1.4, 1.5, 1.5, 1.6, 1.6, 1.7, 1.7, 1.8, 1.8, 1.9, 1.9,
      2.0, 2.0], "kicks": [[0.0, 0.001], [4000.0, 0.001], [8000.0, 0.001], [12000.0,
      0.001], [16000.0, 0.001], [20000.0, 0.001], [24000.0, 0.001], [28000.0, 0.001],
      [32000.0, 0.001], [36000.0, 0.001], [40000.0, 0.001], [44000.0, 0.001], [48000.0,
      0.001], [52000.0, 0.001], [56000.0, 0.001], [60000.0, 0.001]], "plateaus": [[0.0,
      4000.0, 0.5, "up"], [4000.0, 8000.0, 0.6, "up"], [8000.0, 12000.0, 0.7, "up"],
      [12000.0, 16000.0, 0.8, "up"], [16000.0, 20000.0, 0.9, "up"], [20000.0, 24000.0,
      1.0, "up"], [24000.0, 28000.0, 1.1, "up"], [28000.0, 32000.0, 1.2, "up"], [32000.0,
      36000.0, 1.3, "up"], [36000.0, 40000.0, 1.4, "up"], [40000.0, 44000.0, 1.5,
      "up"], [44000.0, 48000.0, 1.6, "up"], [48000.0, 52000.0, 1.7, "up"], [52000.0,
      56000.0, 1.8, "up"], [56000.0, 60000.0, 1.9, "up"], [60000.0, 64000.0, 2.0,
      "up"]], "horizon": 64000.0, "final": true}'
    seesaw/params: '{"eps": 0.00133, "beta1": 1.285, "beta2": 0.028, "q": 1.0, "eta1":
      0.024, "eta2": 0.0, "eta3": 0.33, "eta4": 0.0, "eta5": 0.0, "eta6": 0.0, "eta7":
      0.07272727272727272, "cn": [-3.0, 5.867], "u_min": 0.05}'
    seesaw/variant: '"no_absorber"'
    seesaw/version: '"0.1.0"'
  ros_distro: kilted
