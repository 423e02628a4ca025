rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 901000000
  files:
  - duration:
      nanoseconds: 901000000
    message_count: 20
    path: joints_foxy.db3
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
  message_count: 20
  relative_file_paths:
  - joints_foxy.db3
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  storage_identifier: sqlite3
  topics_with_message_count:
  - message_count: 10
    topic_metadata:
      name: /joint_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
  - message_count: 10
    topic_metadata:
      name: /marker
      offered_qos_profiles: []
      serialization_format: cdr
      type: visualization_msgs/msg/Marker
  version: 4
