#!/usr/bin/env python3
"""The ROS 2 bags under tests/data/bags/, written without ROS:

    pip install mcap==1.6.0 mcap-ros2-support==0.6.0 mcap-protobuf-support==0.6.0 rosbags==0.11.9 pyyaml
    python3 tests/data/bags/make_bags.py            # write them all
    python3 tests/data/bags/make_bags.py --check    # the committed CSVs, decoded again

- `odom_cmd.mcap`: /odom (nav_msgs/msg/Odometry, 50 Hz) and /cmd_vel
  (geometry_msgs/msg/Twist, 10 Hz) for 4 s, messages serialised by rosbags'
  CDR serialiser, written by the `mcap` package in zstd chunks of 4 KiB; header
  stamps 3 ms behind the log times.
- `odom_cmd_lz4.mcap`: the same messages through mcap-ros2-support's own
  serialiser, lz4 chunks.
- `odom_cmd_be.mcap`: rosbags' serialiser again, big-endian CDR, uncompressed
  chunks.
- `odom_cmd_gap.mcap`: odom_cmd.mcap without the commands between t0 + 1.005 s
  and t0 + 2.505 s (a 15-step gap in one topic).
- `odom_cmd_db3/`: a rosbag2 directory (metadata.yaml, SQLite storage,
  schema version 4 with message definitions) of the same messages plus /scan
  (sensor_msgs/msg/LaserScan, 2000 ranges: rows longer than a page, read
  through SQLite's overflow pages), written by rosbags' Writer.
- `odom_cmd_split/`: a rosbag2 directory of two MCAP files (the first and
  second half of the messages), written by rosbags' Writer with zstd chunks
  and joined under one metadata.yaml as rosbag2 splits a recording.
- `old_schema3.db3`: the .db3 with its message definitions dropped and its
  schema version set to 3, as bags before ROS 2 Iron are.
- `foxglove.mcap`: /odom as protobuf messages (a FileDescriptorSet schema,
  mcap-protobuf-support) and /cmd_vel as JSON (a jsonschema), same values.
- `odom_cmd.csv`: the samples the monitor should see on its 0.1 s grid from
  the first message, each topic held from its own messages, from rosbags'
  deserialiser reading odom_cmd.mcap back: the independent decode the tests
  compare with. `odom_cmd_linear.csv`: the same, each topic interpolated
  linearly between its own messages. `scan.csv`: x, y and v =
  /scan.ranges[-1], read back from odom_cmd_db3/.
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


def write_rosbags_serialised(path, little_endian=True, compression="zstd", keep=lambda t, topic: True, order=None):
    from mcap.writer import CompressionType, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=4096, compression=CompressionType.ZSTD if compression == "zstd" else CompressionType.NONE)
        w.start(profile="ros2", library="stlc tests/data/bags/make_bags.py")
        schemas = {"nav_msgs/msg/Odometry": w.register_schema("nav_msgs/msg/Odometry", "ros2msg", ODOMETRY.encode()),
                   "geometry_msgs/msg/Twist": w.register_schema("geometry_msgs/msg/Twist", "ros2msg", TWIST.encode())}
        channels = {}
        messages = list(rosbags_messages(ts))
        if order:
            messages.sort(key=order)
        for t, topic, typename, msg in messages:
            if not keep(t, topic):
                continue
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


DT = 0.1  # drive.stl's step


def seconds(ns):
    """The exact decimal of the nanoseconds, parsed (ns / 1e9 would round twice)."""
    return float(f"{ns // 10**9}.{ns % 10**9:09d}")


def on_grid(streams, dt, linear=False):
    """Each topic on the grid t_k = t0 + k*dt from the first message of any
    topic, as docs/cli.md states it: a topic's message at t is its value from
    the first step with k*dt >= (t - t0) - eps on (zero-order hold), or the
    line from it to the topic's next message (linear); steps from the first at
    which every topic has a message to the last every topic reaches.
    `streams`: topic -> [(t seconds, values)] in time order."""
    t0 = min(m[0][0] for m in streams.values())
    eps = dt * 1e-6 + 4.0 * 2.220446049250313e-16 * abs(t0)
    first = max(max(0, int(math.ceil((m[0][0] - t0 - eps) / dt))) for m in streams.values())
    last = min(int(math.floor((m[-1][0] - t0 + eps) / dt)) for m in streams.values())
    rows = []
    for k in range(first, last + 1):
        values = []
        for m in streams.values():
            # The last message that is not after step k.
            j = [i for i, (t, _) in enumerate(m) if not (k * dt < t - t0 - eps)][-1]
            (tj, p) = m[j]
            if linear and j + 1 < len(m):
                (tn, q) = m[j + 1]
                w = ((k * dt + t0) - tj) / (tn - tj)
                values.extend(a + w * (b - a) for a, b in zip(p, q))
            else:
                values.extend(p)
        rows.append((t0 + k * dt, values))
    return rows


def write_expected_csv(bag, path, columns, pick, linear=False):
    """The grid samples of `bag` as rosbags decodes it back: `pick(topic,
    msg)` gives a topic's values (None for topics not mapped)."""
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    streams = {}
    with AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        for conn, t, raw in reader.messages():
            values = pick(conn.topic, reader.deserialize(raw, conn.msgtype))
            if values is not None:
                streams.setdefault(conn.topic, []).append((seconds(t), values))
    for m in streams.values():
        m.sort(key=lambda e: e[0])
    with open(path, "w") as f:
        f.write("time," + ",".join(columns) + "\n")
        for t, values in on_grid(streams, DT, linear):
            f.write(repr(t) + "," + ",".join(repr(float(v)) for v in values) + "\n")


def odom_cmd(topic, msg):
    if topic == "/odom":
        return [msg.pose.pose.position.x, msg.pose.pose.position.y, msg.twist.twist.linear.x, msg.pose.covariance[-1], msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9]
    if topic == "/cmd_vel":
        return [msg.linear.x, msg.angular.z]
    return None


def odom_scan(topic, msg):
    if topic == "/odom":
        return [msg.pose.pose.position.x, msg.pose.pose.position.y]
    if topic == "/scan":
        return [msg.ranges[-1]]
    return None


def scan_messages(typestore):
    """/scan at 5 Hz: 2000 ranges (8 KB a message), the last one 0.5 + 0.01·k."""
    Time = typestore.types["builtin_interfaces/msg/Time"]
    Header = typestore.types["std_msgs/msg/Header"]
    Scan = typestore.types["sensor_msgs/msg/LaserScan"]
    for k in range(20):
        t = T0 + 7_000_000 + k * 200_000_000
        ranges = np.linspace(1.0, 2.0, 2000, dtype=np.float32)
        ranges[-1] = 0.5 + 0.01 * k
        yield t, "/scan", "sensor_msgs/msg/LaserScan", Scan(header=Header(stamp=Time(sec=t // 10**9, nanosec=t % 10**9), frame_id="laser"), angle_min=-1.5, angle_max=1.5, angle_increment=0.0015, time_increment=0.0, scan_time=0.2, range_min=0.1, range_max=30.0, ranges=ranges, intensities=np.zeros(0, dtype=np.float32))


def write_rosbag2(path, messages, storage, compress=False, typestore=None):
    """A rosbag2 directory by rosbags' Writer (`storage`: 'sqlite3' or 'mcap'),
    messages in the order given, serialised by `typestore` (default Humble's)."""
    import shutil

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
    from rosbags.typesys import Stores, get_typestore

    ts = typestore or get_typestore(Stores.ROS2_HUMBLE)
    shutil.rmtree(path, ignore_errors=True)
    plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
    w = Writer(path, version=9, storage_plugin=plugin)
    if compress:
        # MCAP's own zstd chunks (rosbag2's "storage" compression).
        w.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    w.open()
    conns = {}
    for t, topic, typename, msg in messages:
        if topic not in conns:
            conns[topic] = w.add_connection(topic, typename, typestore=ts)
        w.write(conns[topic], t, ts.serialize_cdr(msg, typename))
    w.close()


def write_split(path):
    """Two MCAP files under one metadata.yaml, as rosbag2 splits a bag."""
    import shutil

    import yaml
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    messages = list(rosbags_messages(ts))
    half = len(messages) // 2
    parts = []
    for i, chunk in enumerate([messages[:half], messages[half:]]):
        part = f"{path}.part{i}"
        write_rosbag2(part, chunk, "mcap", compress=True)
        parts.append(part)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    metas = []
    for i, part in enumerate(parts):
        name = f"odom_cmd_split_{i}.mcap"
        shutil.move(os.path.join(part, os.path.basename(part) + ".mcap"), os.path.join(path, name))
        with open(os.path.join(part, "metadata.yaml")) as f:
            metas.append(yaml.safe_load(f))
        shutil.rmtree(part)
    info = metas[0]["rosbag2_bagfile_information"]
    second = metas[1]["rosbag2_bagfile_information"]
    info["relative_file_paths"] = [f"odom_cmd_split_{i}.mcap" for i in range(2)]
    info["files"] = [dict(m["rosbag2_bagfile_information"]["files"][0], path=f"odom_cmd_split_{i}.mcap") for i, m in enumerate(metas)]
    info["message_count"] += second["message_count"]
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in second["topics_with_message_count"]}
    for t in info["topics_with_message_count"]:
        t["message_count"] += counts.get(t["topic_metadata"]["name"], 0)
    info["duration"]["nanoseconds"] = second["starting_time"]["nanoseconds_since_epoch"] + second["duration"]["nanoseconds"] - info["starting_time"]["nanoseconds_since_epoch"]
    with open(os.path.join(path, "metadata.yaml"), "w") as f:
        yaml.safe_dump(metas[0], f, sort_keys=False)


def write_old_db3(source, path):
    """`source` as a .db3 of schema version 3: no message definitions."""
    import shutil
    import sqlite3

    shutil.copy(source, path)
    db = sqlite3.connect(path, isolation_level=None)
    db.execute("DROP TABLE message_definitions")
    db.execute("UPDATE schema SET schema_version = 3")
    db.execute("VACUUM")
    db.close()


def write_db3_dir(path, messages, typestore=None):
    """A rosbag2 directory of one .db3, rows in the order of `messages`; its .db3's path."""
    write_rosbag2(path, messages, "sqlite3", typestore=typestore)
    return os.path.join(path, os.path.basename(path) + ".db3")


def write_unordered(here):
    """The messages of odom_cmd.mcap stored out of time order, as several
    writers or a recorder that writes topic by topic store them: a .db3 in
    topic blocks and one shuffled, an MCAP file whose chunks are in topic
    blocks (their log times overlap and go back)."""
    import random

    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    messages = list(rosbags_messages(ts))
    write_db3_dir(os.path.join(here, "odom_cmd_blocks"), sorted(messages, key=lambda m: (m[1], m[0])))
    shuffled = list(messages)
    random.Random(7).shuffle(shuffled)
    write_db3_dir(os.path.join(here, "odom_cmd_shuffled"), shuffled)
    write_rosbags_serialised(os.path.join(here, "odom_cmd_unordered.mcap"), order=lambda m: (m[1], m[0]))
    # The shuffled rows without rosbag2's timestamp index (as a bag whose index was dropped).
    import shutil
    import sqlite3

    path = os.path.join(here, "odom_cmd_noindex")
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    db3 = os.path.join(path, "odom_cmd_noindex.db3")
    shutil.copy(os.path.join(here, "odom_cmd_shuffled", "odom_cmd_shuffled.db3"), db3)
    db = sqlite3.connect(db3, isolation_level=None)
    db.execute("DROP INDEX timestamp_idx")
    db.execute("VACUUM")
    db.close()
    with open(os.path.join(here, "odom_cmd_shuffled", "metadata.yaml")) as f:
        meta = f.read().replace("odom_cmd_shuffled", "odom_cmd_noindex")
    with open(os.path.join(path, "metadata.yaml"), "w") as f:
        f.write(meta)


def write_wal(here):
    """odom_cmd as a .db3 whose messages are all in its write-ahead log (its
    `-wal` file), as a recorder killed before a checkpoint leaves it: the
    database and log copied while the writer still has them open."""
    import shutil
    import sqlite3

    source = os.path.join(here, "odom_cmd_blocks", "odom_cmd_blocks.db3")
    path = os.path.join(here, "odom_cmd_wal")
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    work = path + ".work.db3"
    for f in (work, work + "-wal", work + "-shm"):
        if os.path.exists(f):
            os.remove(f)
    src = sqlite3.connect(source)
    db = sqlite3.connect(work, isolation_level=None)
    for (sql,) in src.execute("SELECT sql FROM sqlite_master WHERE sql IS NOT NULL AND name NOT LIKE 'sqlite_%' ORDER BY rowid"):
        db.execute(sql)
    db.execute("PRAGMA journal_mode=WAL")
    db.execute("PRAGMA wal_autocheckpoint=0")
    for table in ("schema", "metadata", "topics", "message_definitions"):
        rows = src.execute(f"SELECT * FROM {table}").fetchall()
        if rows:
            db.executemany(f"INSERT INTO {table} VALUES ({','.join('?' * len(rows[0]))})", rows)
    # Time order, one transaction per 50 messages, as rosbag2 commits.
    rows = src.execute("SELECT * FROM messages ORDER BY timestamp, id").fetchall()
    for i in range(0, len(rows), 50):
        db.execute("BEGIN")
        db.executemany("INSERT INTO messages VALUES (?,?,?,?)", rows[i:i + 50])
        db.execute("COMMIT")
    shutil.copy(work, os.path.join(path, "odom_cmd_wal.db3"))
    shutil.copy(work + "-wal", os.path.join(path, "odom_cmd_wal.db3-wal"))
    db.close()
    src.close()
    for f in (work, work + "-wal", work + "-shm"):
        if os.path.exists(f):
            os.remove(f)
    with open(os.path.join(here, "odom_cmd_blocks", "metadata.yaml")) as f:
        meta = f.read().replace("odom_cmd_blocks", "odom_cmd_wal")
    with open(os.path.join(path, "metadata.yaml"), "w") as f:
        f.write(meta)


def joint_and_marker_messages(typestore):
    """/joint_states as joint_state_publisher publishes them (positions only:
    velocity and effort empty) and /marker (a visualization_msgs Marker, a type
    whose definition differs between distributions), 10 Hz for 1 s."""
    Time = typestore.types["builtin_interfaces/msg/Time"]
    Header = typestore.types["std_msgs/msg/Header"]
    Joint = typestore.types["sensor_msgs/msg/JointState"]
    Marker = typestore.types["visualization_msgs/msg/Marker"]
    Pose = typestore.types["geometry_msgs/msg/Pose"]
    Point = typestore.types["geometry_msgs/msg/Point"]
    Quat = typestore.types["geometry_msgs/msg/Quaternion"]
    Vector3 = typestore.types["geometry_msgs/msg/Vector3"]
    Color = typestore.types["std_msgs/msg/ColorRGBA"]
    Duration = typestore.types["builtin_interfaces/msg/Duration"]
    fields = {f for f, _ in typestore.fielddefs["visualization_msgs/msg/Marker"][1]}
    out = []
    for k in range(10):
        t = T0 + k * 100_000_000
        header = Header(stamp=Time(sec=t // 10**9, nanosec=t % 10**9), frame_id="base")
        out.append((t, "/joint_states", "sensor_msgs/msg/JointState", Joint(header=header, name=["shoulder", "elbow"], position=np.array([0.1 * k, -0.5]), velocity=np.zeros(0), effort=np.zeros(0))))
        marker = dict(header=header, ns="goal", id=k, type=2, action=0, pose=Pose(position=Point(x=1.0 + k, y=2.0, z=0.0), orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0)),
                      scale=Vector3(x=0.5, y=0.5, z=0.5), color=Color(r=1.0, g=0.0, b=0.0, a=1.0), lifetime=Duration(sec=0, nanosec=0), frame_locked=False,
                      points=[], colors=[], text="", mesh_resource="", mesh_use_embedded_materials=False)
        if "texture_resource" in fields:
            marker.update(texture_resource="", texture=typestore.types["sensor_msgs/msg/CompressedImage"](header=header, format="", data=np.zeros(0, dtype=np.uint8)),
                          uv_coordinates=[], mesh_file=typestore.types["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8)))
        out.append((t + 1_000_000, "/marker", "visualization_msgs/msg/Marker", Marker(**marker)))
    return out


def write_before_iron(here):
    """Bags as ROS 2 before Iron recorded them, no message definitions inside:
    `joints_humble/` (.db3 schema version 3, its `schema` table naming
    humble) and `joints_foxy/` (no `schema` table, metadata version 4, as
    Foxy wrote them), each /joint_states and /marker of that distribution."""
    import sqlite3

    import yaml
    from rosbags.typesys import Stores, get_typestore

    for distro, store in (("humble", Stores.ROS2_HUMBLE), ("foxy", Stores.ROS2_FOXY)):
        ts = get_typestore(store)
        path = os.path.join(here, f"joints_{distro}")
        db3 = write_db3_dir(path, joint_and_marker_messages(ts), ts)
        db = sqlite3.connect(db3, isolation_level=None)
        db.execute("DROP TABLE message_definitions")
        if distro == "humble":
            db.execute("UPDATE schema SET schema_version = 3, ros_distro = 'humble'")
        else:
            db.execute("DROP TABLE schema")
            db.execute("DROP TABLE metadata")
        db.execute("VACUUM")
        db.close()
        meta_path = os.path.join(path, "metadata.yaml")
        with open(meta_path) as f:
            meta = yaml.safe_load(f)
        info = meta["rosbag2_bagfile_information"]
        info["version"] = 5 if distro == "humble" else 4
        info.pop("ros_distro", None)
        for t in info["topics_with_message_count"]:
            t["topic_metadata"].pop("type_description_hash", None)
        with open(meta_path, "w") as f:
            yaml.safe_dump(meta, f, sort_keys=False)


def write_foxglove(path):
    """/odom as protobuf, /cmd_vel as JSON with a jsonschema: the samples of odom_cmd.mcap."""
    import json

    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory, timestamp_pb2
    from mcap.writer import CompressionType
    from mcap_protobuf.writer import Writer

    F = descriptor_pb2.FieldDescriptorProto
    fd = descriptor_pb2.FileDescriptorProto(name="stlc_test.proto", package="stlc.test", syntax="proto3", dependency=["google/protobuf/timestamp.proto"])
    vec = fd.message_type.add(name="Vec3")
    for i, n in enumerate("xyz"):
        vec.field.add(name=n, number=i + 1, type=F.TYPE_DOUBLE, label=F.LABEL_OPTIONAL)
    odom = fd.message_type.add(name="Odom")
    odom.field.add(name="timestamp", number=1, type=F.TYPE_MESSAGE, type_name=".google.protobuf.Timestamp", label=F.LABEL_OPTIONAL)
    odom.field.add(name="position", number=2, type=F.TYPE_MESSAGE, type_name=".stlc.test.Vec3", label=F.LABEL_OPTIONAL)
    odom.field.add(name="velocity", number=3, type=F.TYPE_MESSAGE, type_name=".stlc.test.Vec3", label=F.LABEL_OPTIONAL)
    odom.field.add(name="covariance", number=4, type=F.TYPE_DOUBLE, label=F.LABEL_REPEATED)
    odom.field.add(name="mode", number=5, type=F.TYPE_SINT32, label=F.LABEL_OPTIONAL)
    pool = descriptor_pool.DescriptorPool()
    pool.AddSerializedFile(timestamp_pb2.DESCRIPTOR.serialized_pb)
    pool.Add(fd)
    Odom = message_factory.GetMessageClass(pool.FindMessageTypeByName("stlc.test.Odom"))
    vector = {"type": "object", "properties": {a: {"type": "number"} for a in "xyz"}}
    schema = {"type": "object", "properties": {"linear": vector, "angular": vector}}
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=4096, compression=CompressionType.ZSTD)
        raw = w._writer
        sid = raw.register_schema("geometry_msgs/Twist", "jsonschema", json.dumps(schema).encode())
        cid = raw.register_channel("/cmd_vel", "json", sid)
        for t, topic, fields in samples():
            if topic == "/odom":
                m = Odom()
                m.timestamp.seconds, m.timestamp.nanos = fields["stamp"] // 10**9, fields["stamp"] % 10**9
                m.position.x, m.position.y = fields["x"], fields["y"]
                m.velocity.x = fields["vx"]
                m.covariance.extend(float(i) for i in range(36))
                m.mode = -2
                w.write_message(topic, m, log_time=t, publish_time=t)
            else:
                msg = {"linear": {"x": fields["v"], "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": fields["w"]}}
                raw.add_message(cid, log_time=t, data=json.dumps(msg).encode(), publish_time=t)
        w.finish()


def expected_csvs(out):
    """The expected samples, decoded back from the committed bags by rosbags, into `out`."""
    mcap = os.path.join(HERE, "odom_cmd.mcap")
    db3 = os.path.join(HERE, "odom_cmd_db3")
    columns = ["x", "y", "vx", "cov", "stamp", "v", "w"]
    write_expected_csv(mcap, os.path.join(out, "odom_cmd.csv"), columns, odom_cmd)
    write_expected_csv(mcap, os.path.join(out, "odom_cmd_linear.csv"), columns, odom_cmd, linear=True)
    write_expected_csv(db3, os.path.join(out, "scan.csv"), ["x", "y", "v"], odom_scan)


def check():
    """Decode the committed bags again and compare with the committed CSVs (CI)."""
    import filecmp
    import sys
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        expected_csvs(out)
        bad = [f for f in ("odom_cmd.csv", "odom_cmd_linear.csv", "scan.csv") if not filecmp.cmp(os.path.join(out, f), os.path.join(HERE, f), shallow=False)]
    if bad:
        sys.exit(f"rosbags decodes the committed bags to other samples than {', '.join(bad)}: run make_bags.py")
    print("the committed CSVs are rosbags' decode of the committed bags")


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["--check"]:
        check()
        sys.exit(0)
    write_rosbags_serialised(os.path.join(HERE, "odom_cmd.mcap"))
    write_mcap_ros2(os.path.join(HERE, "odom_cmd_lz4.mcap"))
    write_rosbags_serialised(os.path.join(HERE, "odom_cmd_be.mcap"), little_endian=False, compression="none")
    # /cmd_vel pauses after t0 + 1.005 s until t0 + 2.505 s.
    write_rosbags_serialised(os.path.join(HERE, "odom_cmd_gap.mcap"), keep=lambda t, topic: topic != "/cmd_vel" or not (T0 + 1_005_000_000 < t < T0 + 2_505_000_000))
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    db3 = os.path.join(HERE, "odom_cmd_db3")
    write_rosbag2(db3, sorted(list(rosbags_messages(ts)) + list(scan_messages(ts)), key=lambda m: m[0]), "sqlite3")
    write_split(os.path.join(HERE, "odom_cmd_split"))
    write_old_db3(os.path.join(db3, "odom_cmd_db3.db3"), os.path.join(HERE, "old_schema3.db3"))
    write_foxglove(os.path.join(HERE, "foxglove.mcap"))
    write_unordered(HERE)
    write_wal(HERE)
    write_before_iron(HERE)
    expected_csvs(HERE)
