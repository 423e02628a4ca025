"""A Parquet log for the columnar reading benchmark (README, "Real logs and
fleets"): `python3 benches/columnar_log.py OUT.parquet [ROWS] [CODEC]` (needs
pyarrow and numpy). ROWS (default 10^7) samples 10 ms apart with ±2 ms jitter, a
microsecond UTC timestamp `time`, the position as a struct `pose { x, y }`
wandering in the case study's room; CODEC (default Snappy; `zstd` is Polars' and
ClickHouse's default), row groups of 10^6 rows, as pyarrow writes by default
otherwise.

    stlc monitor specs/robot_monitoring.stl OUT.parquet --time time --dt 0.01 --map x=pose.x,y=pose.y
"""

import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

out = sys.argv[1]
rows = int(float(sys.argv[2])) if len(sys.argv) > 2 else 10**7
rng = np.random.default_rng(7)
t_us = 1_797_235_200_000_000 + np.arange(rows, dtype=np.int64) * 10_000 + rng.integers(-2_000, 2_001, rows)
angle = np.cumsum(rng.normal(0, 0.05, rows))
x = np.clip(4 + np.cumsum(0.01 * np.cos(angle)) % 8, 0, 8)
y = np.clip(3.5 + np.cumsum(0.01 * np.sin(angle)) % 7, 0, 7)
pose = pa.StructArray.from_arrays([pa.array(x), pa.array(y)], names=["x", "y"])
table = pa.table({"time": pa.array(t_us, pa.timestamp("us", tz="UTC")), "pose": pose})
codec = sys.argv[3] if len(sys.argv) > 3 else "snappy"
pq.write_table(table, out, compression=codec, row_group_size=10**6)
