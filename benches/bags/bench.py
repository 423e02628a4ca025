#!/usr/bin/env python3
"""A ROS 2 bag of 10^6 messages through `stlc monitor`, whole process, beside
decoding the same bag with the rosbags package alone.

    pip install mcap==1.6.0 rosbags==0.11.9
    cargo build --release
    python3 benches/bags/bench.py --stlc target/release/stlc [--messages 1000000] [--runs 5]

The bag (written once into --dir, default target/bench-bags/): /odom
(nav_msgs/msg/Odometry, 50 Hz) and /cmd_vel (geometry_msgs/msg/Twist, 10 Hz),
serialised by rosbags' CDR serialiser, written by the mcap package in zstd
chunks of 1 MiB. stlc monitors tests/data/bags/drive.stl on it (x, y from
/odom, v from /cmd_vel; 0.1 s grid); rosbags reads every message and
deserialises it (`Reader` + `deserialize_cdr`), touching the same three
fields. Times are whole-process wall seconds (median of --runs), peak memory
the maximum resident set size as /usr/bin/time reports it. The same messages
are then written by rosbags' Writer as a rosbag2 directory in SQLite storage
and monitored too (the same report).
"""

import argparse
import math
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SPEC = os.path.join(ROOT, "tests/data/bags/drive.stl")
MAP = "x=/odom.pose.pose.position.x,y=/odom.pose.pose.position.y,v=/cmd_vel.linear.x"
T0 = 1_700_000_000_000_000_000

sys.path.insert(0, os.path.join(ROOT, "tests/data/bags"))
import make_bags  # noqa: E402  (the schemas of the test bags)


def write_bag(path, messages):
    """`messages` messages, 5 odometry for each command (50 Hz and 10 Hz)."""
    import numpy as np
    from mcap.writer import CompressionType, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    cov = np.arange(36, dtype=np.float64)
    zeros = np.zeros(36)
    tmp = path + ".part"
    with open(tmp, "wb") as f:
        w = Writer(f, chunk_size=1 << 20, compression=CompressionType.ZSTD)
        w.start(profile="ros2", library="stlc benches/bags/bench.py")
        odom_s = w.register_schema("nav_msgs/msg/Odometry", "ros2msg", make_bags.ODOMETRY.encode())
        twist_s = w.register_schema("geometry_msgs/msg/Twist", "ros2msg", make_bags.TWIST.encode())
        odom_c = w.register_channel("/odom", "cdr", odom_s)
        cmd_c = w.register_channel("/cmd_vel", "cdr", twist_s)
        k = 0
        for n in range(messages):
            # Every sixth message is a command: 5 odometry at 20 ms, 1 command, per 100 ms.
            block, i = divmod(n, 6)
            if i < 5:
                t = T0 + block * 100_000_000 + i * 20_000_000
                s = (t - T0) * 1e-9
                stamp = T["builtin_interfaces/msg/Time"](sec=t // 10**9, nanosec=t % 10**9)
                msg = T["nav_msgs/msg/Odometry"](
                    header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="odom"),
                    child_frame_id="base_link",
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=1.0 + 0.001 * (k % 1000), y=2.0 + math.sin(s), z=0.0), orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)), covariance=cov),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.5, y=0.0, z=0.0), angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)), covariance=zeros),
                )
                w.add_message(odom_c, log_time=t, publish_time=t, data=ts.serialize_cdr(msg, "nav_msgs/msg/Odometry"))
                k += 1
            else:
                t = T0 + block * 100_000_000 + 5_000_000
                msg = T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.25 * (block % 5), y=0.0, z=0.0), angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=-0.1))
                w.add_message(cmd_c, log_time=t, publish_time=t, data=ts.serialize_cdr(msg, "geometry_msgs/msg/Twist"))
        w.finish()
    os.replace(tmp, path)


def write_db3(path, bag):
    """The same messages as a rosbag2 directory in SQLite storage, by rosbags' Writer."""
    import shutil

    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    tmp = path + ".part"
    shutil.rmtree(tmp, ignore_errors=True)
    w = Writer(tmp, version=9, storage_plugin=StoragePlugin.SQLITE3)
    w.open()
    with Reader(bag) as r:
        conns = {c.topic: w.add_connection(c.topic, c.msgtype, typestore=ts) for c in r.connections}
        for c, t, raw in r.messages():
            w.write(conns[c.topic], t, raw)
    w.close()
    os.replace(tmp, path)


def timed(cmd):
    """Wall seconds and peak RSS (MiB) of one run of `cmd`."""
    start = time.perf_counter()
    out = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if out.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)} failed ({out.returncode}):\n{out.stderr}")
    peak_kib = int(out.stderr.strip().splitlines()[-1])
    return wall, peak_kib / 1024, out.stdout


ROSBAGS = """
import sys
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
ts = get_typestore(Stores.ROS2_HUMBLE)
n = 0
acc = 0.0
with Reader(sys.argv[1]) as r:
    for conn, t, raw in r.messages():
        m = ts.deserialize_cdr(raw, conn.msgtype)
        acc += m.pose.pose.position.x + m.pose.pose.position.y if conn.topic == "/odom" else m.linear.x
        n += 1
print(n, acc)
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--stlc", required=True)
    ap.add_argument("--messages", type=int, default=1_000_000)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--dir", default=os.path.join(ROOT, "target/bench-bags"))
    ap.add_argument("--rosbags-runs", type=int, default=1)
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    bag = os.path.join(a.dir, f"odom_cmd_{a.messages}.mcap")
    if not os.path.exists(bag):
        t = time.perf_counter()
        write_bag(bag, a.messages)
        print(f"wrote {bag} ({os.path.getsize(bag) / 2**20:.1f} MiB) in {time.perf_counter() - t:.0f} s", file=sys.stderr)
    cmd = [a.stlc, "monitor", SPEC, bag, "--map", MAP, "--format", "json"]
    timed(cmd)  # warm the page cache
    runs = [timed(cmd) for _ in range(a.runs)]
    wall = statistics.median(r[0] for r in runs)
    peak = max(r[1] for r in runs)
    verdict = runs[0][2].split('"verdict": "')[-1].split('"')[0]
    # The same messages in rosbag2's SQLite storage (a directory with metadata.yaml).
    db3 = os.path.join(a.dir, f"odom_cmd_{a.messages}_db3")
    if not os.path.exists(db3):
        write_db3(db3, bag)
    db3_cmd = [a.stlc, "monitor", SPEC, db3, "--map", MAP, "--format", "json"]
    timed(db3_cmd)
    db3_runs = [timed(db3_cmd) for _ in range(a.runs)]
    assert all(r[2] == runs[0][2] for r in db3_runs), "the .db3 gives the MCAP bag's report"
    rb = [timed([sys.executable, "-c", ROSBAGS, bag]) for _ in range(a.rosbags_runs)]
    rb_wall = statistics.median(r[0] for r in rb)
    assert int(rb[0][2].split()[0]) == a.messages, rb[0][2]
    print(f"bag: {a.messages} messages, {os.path.getsize(bag) / 2**20:.1f} MiB (zstd chunks of 1 MiB)")
    print(f"{'':28} {'wall s':>8} {'msg/s':>12} {'peak MiB':>9}")
    print(f"{'stlc monitor (verdict ' + verdict + ')':28} {wall:8.3f} {a.messages / wall:12,.0f} {peak:9.1f}")
    db3_wall = statistics.median(r[0] for r in db3_runs)
    print(f"{'stlc monitor, the same as .db3':28} {db3_wall:8.3f} {a.messages / db3_wall:12,.0f} {max(r[1] for r in db3_runs):9.1f}")
    print(f"{'rosbags decode alone':28} {rb_wall:8.3f} {a.messages / rb_wall:12,.0f} {max(r[1] for r in rb):9.1f}")
    print(f"stlc / rosbags time: {wall / rb_wall:.4f} ({rb_wall / wall:.0f}x faster)")


if __name__ == "__main__":
    main()
