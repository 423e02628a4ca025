#!/usr/bin/env python3
"""Every numeric field of every message of ROS 2 bags, as stlc reads them
(`stlc inspect BAG --samples PATHS`) against rosbags' own reader (AnyReader:
the bag's message definitions, or its typestore for bags that carry none):

    pip install rosbags==0.11.9
    python3 tests/data/bags/against_rosbags.py --stlc target/debug/stlc BAG...

A bag is a `.mcap`, a `.db3` or a rosbag2 directory. For each topic the
fields `stlc inspect` lists are compared (arrays at [0] and [-1]), message
by message in the order read, values bit for bit; a topic stlc cannot read
is a failure unless rosbags cannot read it either. Exit 1 on any difference.
"""

import argparse
import json
import math
import os
import pathlib
import struct
import subprocess
import sys
import tempfile

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


def field(msg, path):
    """The value at `a.b[0].c` of a rosbags message, or None when an array is short."""
    v = msg
    for part in path.split("."):
        name, _, index = part.partition("[")
        v = getattr(v, name)
        if index:
            k = int(index[:-1])
            if not -len(v) <= k < len(v):
                return None
            v = v[k]
    if hasattr(v, "sec") and hasattr(v, "nanosec"):
        return v.sec + v.nanosec * 1e-9
    return float(v)


def bits(x):
    return struct.pack("<d", x)


def db3_messages(bag, topic):
    """A .db3 bag's messages of `topic` as rosbag2's own reader selects them
    (its query, `ORDER BY timestamp, id`, run by SQLite): (type, ns, data);
    None for a bag that is not a .db3."""
    import sqlite3

    files = sorted(bag.glob("*.db3")) if bag.is_dir() else [bag] if bag.suffix == ".db3" else []
    if not files:
        return None
    out = []
    for f in files:
        db = sqlite3.connect(f"file:{f}?mode=ro", uri=True)
        out += db.execute(
            "SELECT topics.type, timestamp, data FROM messages JOIN topics ON messages.topic_id = topics.id WHERE topics.name = ? ORDER BY messages.timestamp, messages.id", (topic,)
        ).fetchall()
        db.close()
    return out


def compare(stlc, bag, distro, msg_path):
    flags = (["--ros-distro", distro] if distro else []) + [f for d in msg_path for f in ("--msg-path", d)]
    info = subprocess.run([stlc, "inspect", bag, "--format", "json"] + flags, capture_output=True, text=True)
    if info.returncode != 0:
        return [f"stlc inspect failed: {info.stderr.strip()}"]
    topics = json.loads(info.stdout)["topics"]
    typestore = get_typestore(getattr(Stores, "ROS2_" + (distro or "humble").upper()))
    for d in msg_path:
        from rosbags.typesys import get_types_from_msg

        for msg in pathlib.Path(d).rglob("*.msg"):
            typestore.register(get_types_from_msg(msg.read_text(), f"{msg.parent.parent.name}/msg/{msg.stem}"))
    problems = []
    bag_path = pathlib.Path(bag)
    if bag_path.is_dir() and any(bag_path.glob("*.db3-wal")):
        # rosbags opens a .db3 immutable, its write-ahead log unread: the
        # reference is SQLite's own checkpoint of a copy.
        import shutil
        import sqlite3

        scratch = pathlib.Path(tempfile.mkdtemp())
        bag_path = scratch / bag_path.name
        shutil.copytree(bag, bag_path)
        for db3 in bag_path.glob("*.db3"):
            sqlite3.connect(db3).execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
    try:
        reader = AnyReader([bag_path], default_typestore=typestore)
        reader.open()
    except Exception as e:  # rosbags refuses the bag: stlc must refuse it too, or read it
        return [f"(rosbags cannot open it: {e})"]
    try:
        for t in topics:
            paths = [f.replace("[i]", "[0]") for f in t["fields"]] + [f.replace("[i]", "[-1]") for f in t["fields"] if "[i]" in f]
            if not paths or t["messages"] == 0:
                continue
            conns = [c for c in reader.connections if c.topic == t["topic"]]
            expected = []
            try:
                for msgtype, ns, raw in db3_messages(bag_path, t["topic"]) or ((c.msgtype, ns, raw) for c, ns, raw in reader.messages(connections=conns)):
                    # Bags before Iron may name a type without its `msg/` (`test_msgs/BasicTypes`).
                    if msgtype.count("/") == 1:
                        msgtype = msgtype.replace("/", "/msg/")
                    msg = reader.deserialize(raw, msgtype)
                    expected.append((ns, [field(msg, p) for p in paths]))
            except Exception as e:
                problems.append(f"{t['topic']}: (rosbags cannot decode it: {e})")
                continue
            # Paths whose element is missing in some message are not mappable there: leave them out.
            keep = [i for i in range(len(paths)) if all(v[i] is not None and math.isfinite(v[i]) for _, v in expected)]
            if not keep:
                continue
            topic = t["topic"]
            quoted = [(topic if topic.startswith("/") and "." not in topic else f'"{topic}"') + "." + paths[i] for i in keep]
            out = subprocess.run([stlc, "inspect", bag, "--samples", ",".join(quoted)] + flags, capture_output=True, text=True)
            if out.returncode != 0:
                problems.append(f"{topic}: stlc --samples failed: {out.stderr.strip()}")
                continue
            rows = [line.split(",") for line in out.stdout.splitlines()[1:]]
            got = [(int(r[1]), [float(x) for x in r[3:]]) for r in rows]
            want = [(ns, [v[i] for i in keep]) for ns, v in expected]
            if len(got) != len(want):
                problems.append(f"{topic}: {len(got)} messages, rosbags {len(want)}")
                continue
            for k, ((ns_a, a), (ns_b, b)) in enumerate(zip(got, want)):
                # ROS 2's `byte` and `char` are unsigned in its own type support
                # (rosidl introspection: octet, unsigned char); rosbags reads them signed.
                b = [y + 256 if y < 0 and x == y + 256 and ("char" in quoted[i] or "byte" in quoted[i]) else y for i, (x, y) in enumerate(zip(a, b))]
                if ns_a != ns_b or [bits(x) for x in a] != [bits(x) for x in b]:
                    if ns_a != ns_b:
                        problems.append(f"{topic}: message {k}: stlc's log time {ns_a}, rosbags' {ns_b}")
                    else:
                        diff = [f"{quoted[i]}: stlc {x!r}, rosbags {y!r}" for i, (x, y) in enumerate(zip(a, b)) if bits(x) != bits(y)]
                        problems.append(f"{topic}: message {k} (log time {ns_a}): " + "; ".join(diff[:4]))
                    break
    finally:
        reader.close()
    return problems


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--stlc", required=True)
    p.add_argument("--ros-distro")
    p.add_argument("--msg-path", action="append", default=[])
    p.add_argument("bags", nargs="+")
    a = p.parse_args()
    failed = 0
    for bag in a.bags:
        problems = compare(a.stlc, bag, a.ros_distro, a.msg_path)
        real = [x for x in problems if not x.endswith(")") or "(rosbags" not in x]
        failed += bool(real)
        print(f"{'FAIL' if real else 'ok  '} {bag}" + "".join(f"\n     {x}" for x in problems))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
