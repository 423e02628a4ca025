#!/usr/bin/env python3
"""The ROS 2 bags under tests/data/bags/, written without ROS:

    pip install mcap==1.6.0 mcap-ros2-support rosbags==0.11.9
    python3 tests/data/bags/make_bags.py

- `odom_cmd.mcap`: /odom (nav_msgs/msg/Odometry, 50 Hz) and /cmd_vel
  (geometry_msgs/msg/Twist, 10 Hz) for 4 s, messages serialised by rosbags'
  CDR serialiser, written by the `mcap` package in zstd chunks of 4 KiB; header
  stamps 3 ms behind the log times.
- `odom_cmd_lz4.mcap`: the same messages through mcap-ros2-support's own
  serialiser, lz4 chunks.
- `odom_cmd_be.mcap`: rosbags' serialiser again, big-endian CDR, uncompressed
  chunks.
- `odom_cmd.csv`: the same samples as the monitor should see them (every
  message's values by log time in seconds, held per topic), from rosbags'
  deserialiser reading odom_cmd.mcap back: the independent decode the tests
  compare with.
"""

import math
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

TIME = "================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
SEP = "================================================================================\n"
VECTOR3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
TWIST = "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n" + SEP + VECTOR3
ODOMETRY = (
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"
    + SEP + "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
    + TIME
    + SEP + "MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n"
    + SEP + "MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"
    + SEP + "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
    + SEP + "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
    + SEP + "MSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\nfloat64[36] covariance\n"
    + SEP + "MSG: geometry_msgs/Twist\n" + TWIST
)

T0 = 1_700_000_000_000_000_000  # ns


def samples():
    """(log time ns, topic, fields) in log-time order."""
    out = []
    for k in range(200):  # 50 Hz
        t = T0 + k * 20_000_000
        s = k * 0.02
        out.append((t, "/odom", {"x": 1.0 + 0.5 * s, "y": 2.0 + math.sin(s), "vx": 0.5, "stamp": t - 3_000_000, "frame": "odom" * (k % 3)}))
    for k in range(40):  # 10 Hz, 5 ms after the odometry
        t = T0 + 5_000_000 + k * 100_000_000
        out.append((t, "/cmd_vel", {"v": 0.25 * (k % 5), "w": -0.1 * k}))
    return sorted(out, key=lambda m: m[0])


def rosbags_messages(typestore):
    Time = typestore.types["builtin_interfaces/msg/Time"]
    Header = typestore.types["std_msgs/msg/Header"]
    Odometry = typestore.types["nav_msgs/msg/Odometry"]
    PoseCov = typestore.types["geometry_msgs/msg/PoseWithCovariance"]
    Pose = typestore.types["geometry_msgs/msg/Pose"]
    Point = typestore.types["geometry_msgs/msg/Point"]
    Quat = typestore.types["geometry_msgs/msg/Quaternion"]
    TwistCov = typestore.types["geometry_msgs/msg/TwistWithCovariance"]
    Twist = typestore.types["geometry_msgs/msg/Twist"]
    Vector3 = typestore.types["geometry_msgs/msg/Vector3"]
    for t, topic, f in samples():
        if topic == "/odom":
            stamp = Time(sec=f["stamp"] // 10**9, nanosec=f["stamp"] % 10**9)
            msg = Odometry(
                header=Header(stamp=stamp, frame_id=f["frame"]),
                child_frame_id="base_link",
                pose=PoseCov(pose=Pose(position=Point(x=f["x"], y=f["y"], z=0.0), orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0)), covariance=np.arange(36, dtype=np.float64)),
                twist=TwistCov(twist=Twist(linear=Vector3(x=f["vx"], y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=0.0)), covariance=np.zeros(36)),
            )
            yield t, topic, "nav_msgs/msg/Odometry", msg
        else:
            yield t, topic, "geometry_msgs/msg/Twist", Twist(linear=Vector3(x=f["v"], y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=f["w"]))


def write_rosbags_serialised(path, little_endian=True, compression="zstd"):
    from mcap.writer import CompressionType, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=4096, compression=CompressionType.ZSTD if compression == "zstd" else CompressionType.NONE)
        w.start(profile="ros2", library="stlc tests/data/bags/make_bags.py")
        schemas = {"nav_msgs/msg/Odometry": w.register_schema("nav_msgs/msg/Odometry", "ros2msg", ODOMETRY.encode()),
                   "geometry_msgs/msg/Twist": w.register_schema("geometry_msgs/msg/Twist", "ros2msg", TWIST.encode())}
        channels = {}
        for t, topic, typename, msg in rosbags_messages(ts):
            if topic not in channels:
                channels[topic] = w.register_channel(topic, "cdr", schemas[typename])
            w.add_message(channels[topic], log_time=t, data=ts.serialize_cdr(msg, typename, little_endian=little_endian), publish_time=t)
        w.finish()


def write_mcap_ros2(path):
    from mcap.writer import CompressionType
    from mcap_ros2.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f, chunk_size=4096, compression=CompressionType.LZ4)
        odom = w.register_msgdef("nav_msgs/msg/Odometry", ODOMETRY)
        twist = w.register_msgdef("geometry_msgs/msg/Twist", TWIST)
        for t, topic, fields in samples():
            if topic == "/odom":
                msg = {"header": {"stamp": {"sec": fields["stamp"] // 10**9, "nanosec": fields["stamp"] % 10**9}, "frame_id": fields["frame"]},
                       "child_frame_id": "base_link",
                       "pose": {"pose": {"position": {"x": fields["x"], "y": fields["y"], "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}, "covariance": [float(i) for i in range(36)]},
                       "twist": {"twist": {"linear": {"x": fields["vx"], "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.0}}, "covariance": [0.0] * 36}}
                w.write_message(topic, odom, msg, log_time=t, publish_time=t)
            else:
                w.write_message(topic, twist, {"linear": {"x": fields["v"], "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": fields["w"]}}, log_time=t, publish_time=t)
        w.finish()


def write_expected_csv(bag, path):
    """Every message's values as rosbags decodes them back from `bag`, held per
    topic: one row per message once both topics have one."""
    from mcap.reader import make_reader
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    last = {}
    rows = []
    with open(bag, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            msg = ts.deserialize_cdr(message.data, schema.name)
            if channel.topic == "/odom":
                last["x"], last["y"], last["vx"] = msg.pose.pose.position.x, msg.pose.pose.position.y, msg.twist.twist.linear.x
                last["cov"] = msg.pose.covariance[-1]
                last["stamp"] = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            else:
                last["v"], last["w"] = msg.linear.x, msg.angular.z
            if len(last) == 7:
                t = message.log_time
                # The exact decimal of the nanoseconds (t / 1e9 would round twice).
                rows.append((f"{t // 10**9}.{t % 10**9:09d}", last["x"], last["y"], last["vx"], last["v"], last["w"], last["cov"]))
    with open(path, "w") as f:
        f.write("time,x,y,vx,v,w,cov\n")
        for r in rows:
            f.write(r[0] + "," + ",".join(repr(float(v)) for v in r[1:]) + "\n")


if __name__ == "__main__":
    write_rosbags_serialised(os.path.join(HERE, "odom_cmd.mcap"))
    write_mcap_ros2(os.path.join(HERE, "odom_cmd_lz4.mcap"))
    write_rosbags_serialised(os.path.join(HERE, "odom_cmd_be.mcap"), little_endian=False, compression="none")
    write_expected_csv(os.path.join(HERE, "odom_cmd.mcap"), os.path.join(HERE, "odom_cmd.csv"))
