"""Writes the example fleet: `python3 examples/fleet/make_fleet.py examples/fleet/logs`
(needs pyarrow).

Five rovers drive from the yard's corner to the dock, logged as Parquet with
irregular timestamps (10 Hz with ±30 ms jitter and about 3 % of messages
dropped), a millisecond UTC `time`, the position as a struct `pose { x, y }` and
`speed` as a 32-bit float. Rover 4 speeds (2.4 m/s for a few seconds): it breaks
the mission's speed limit; the others satisfy the mission. The output is
deterministic (a fixed pseudo-random sequence). The committed logs were written
by the Arrow project's Rust writer from the same sequence; this script gives the
same values through pyarrow's.
"""

import math
import os
import sys

import pyarrow as pa
import pyarrow.parquet as pq

M64 = (1 << 64) - 1


class Lcg:
    """A small linear congruential generator: the same logs on every machine."""

    def __init__(self, seed):
        self.state = seed & M64

    def next(self):
        self.state = (self.state * 6364136223846793005 + 1442695040888963407) & M64
        return float(self.state >> 11) / float(1 << 53)


def round_half_away(x):
    r = math.floor(x)
    return r + 1 if x - r >= 0.5 else r


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "examples/fleet/logs"
    os.makedirs(out, exist_ok=True)
    for rover in range(1, 6):
        rng = Lcg(rover * 7919)
        # 2026-12-14 08:00 UTC, a minute apart.
        start_ms = 1_797_235_200_000 + rover * 60_000
        x, y = 5.0 + rng.next(), 5.0 + rng.next()
        dock_x, dock_y = 44.0 + 2.0 * rng.next(), 24.0 + 2.0 * rng.next()
        times, xs, ys, speeds = [], [], [], []
        t, last = 0.0, 0.0
        while t < 66.0:
            dist = math.sqrt((dock_x - x) ** 2 + (dock_y - y) ** 2)
            speed = 1.5 + 0.2 * (rng.next() - 0.5) if dist > 0.05 else 0.0
            if rover == 4 and 18.0 <= t < 22.0:
                speed = 2.4
            step = max(t - last, 0.0)
            last = t
            travel = min(speed * step, dist)
            if dist > 0.0:
                x += (dock_x - x) / dist * travel
                y += (dock_y - y) / dist * travel
            # About 3 % of the messages never arrive.
            if rng.next() > 0.03:
                times.append(start_ms + round_half_away(t * 1000.0))
                xs.append(x)
                ys.append(y)
                speeds.append(speed)
            t += 0.1 + 0.06 * (rng.next() - 0.5)
        pose = pa.StructArray.from_arrays([pa.array(xs, pa.float64()), pa.array(ys, pa.float64())], fields=[pa.field("x", pa.float64(), False), pa.field("y", pa.float64(), False)])
        schema = pa.schema([pa.field("time", pa.timestamp("ms", tz="UTC"), False), pa.field("pose", pose.type, False), pa.field("speed", pa.float32(), False)])
        table = pa.table([pa.array(times, pa.timestamp("ms", tz="UTC")), pose, pa.array(speeds, pa.float32())], schema=schema)
        path = f"{out}/rover-{rover:02}.parquet"
        pq.write_table(table, path)
        print(f"{path}: {table.num_rows} rows")


if __name__ == "__main__":
    main()
