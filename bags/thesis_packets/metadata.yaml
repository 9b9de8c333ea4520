rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 3600000000000
  starting_time:
    nanoseconds_since_epoch: 1772438400117187500
  message_count: 15026
  topics_with_message_count:
  - topic_metadata:
      name: /asterix/packets
      type: survfuse_msgs/msg/AsterixPacket
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 50000
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_c5a409dd321178ebc1d3003f289fdd836b37cefd42c2c17972622a8726f4e1bc
    message_count: 15026
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - thesis_packets_0.mcap
  files:
  - path: thesis_packets_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1772438400117187500
    duration:
      nanoseconds: 3600000000000
    message_count: 15026
  custom_data:
    survfuse.date: 2026-03-02
    survfuse.reference_lat_deg: '44.500000000'
    survfuse.reference_lon_deg: '5.000000000'
  ros_distro: survfuse
