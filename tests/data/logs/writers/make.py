#!/usr/bin/env python3
"""Parquet and Arrow IPC logs as other tools write them, and what pyarrow reads from them:

    pip install pyarrow==26.0.1 pandas==3.1.2 fastparquet==2026.11.0 polars==2.2.0 duckdb==2.0.1
    python3 tests/data/logs/writers/make.py           # write the logs and expected/*.csv
    python3 tests/data/logs/writers/make.py --check   # expected/*.csv is pyarrow's read of the committed logs

Writers: pyarrow (every codec, data page v1 and v2, dictionaries or not,
BYTE_STREAM_SPLIT, DELTA_* encodings, INT96, timestamps of every unit,
decimals to 256 bits, float16, structs, an empty row group), pandas with the
pyarrow and the fastparquet engines (flattened names with dots, as
`json_normalize` writes them), fastparquet itself, Polars (its own Rust
writer) and DuckDB (its own C++ writer); Arrow IPC files and streams from
pyarrow (uncompressed, LZ4, zstd, a dictionary-encoded column), pandas'
`to_feather` and Polars' `write_ipc`/`write_ipc_stream`.

`expected/<log>.csv` holds, for every numeric leaf column, every row's value
as pyarrow reads it, converted exactly: a timestamp of v units of 10^-k s is
the double nearest v / 10^k, a decimal the double nearest its value. The
header names each column as `stlc inspect --samples` takes it (`pose.x` a
struct field, `"pose.x"` a flattened name).
"""

import decimal
import fractions
import math
import os
import sys

import pyarrow as pa
import pyarrow.parquet as pq

HERE = os.path.dirname(os.path.abspath(__file__))
N = 50
T0_NS = 1_797_235_440_123_456_789  # 2026-12-14, with digits in every place


def base_columns():
    """The rows every writer writes: times, floats, ints, a decimal."""
    k = range(N)
    return {
        "t_ns": [T0_NS + i * 100_000_001 for i in k],
        "x": [math.sin(i / 7) * 3.0 + 1e-9 * i for i in k],
        "y": [float(i) / 3.0 for i in k],
        "i": [i * 17 - 300 for i in k],
    }


def pyarrow_logs(out):
    c = base_columns()
    ts = {unit: pa.array([v // 10 ** (9 - d) for v in c["t_ns"]], pa.timestamp(unit, tz="UTC")) for unit, d in (("s", 0), ("ms", 3), ("us", 6), ("ns", 9))}
    pose = pa.StructArray.from_arrays([pa.array(c["x"]), pa.array(c["y"], pa.float32())], names=["x", "y"])
    table = pa.table({
        "time_ms": ts["ms"], "time_ns": ts["ns"], "time_us": ts["us"], "time_s": ts["s"],
        "x": c["x"], "y": pa.array(c["y"], pa.float32()), "i": pa.array(c["i"], pa.int32()),
        "u": pa.array([i * 1000 for i in range(N)], pa.uint32()), "u64": pa.array([2**63 + i for i in range(N)], pa.uint64()),
        "d": pa.array([decimal.Decimal(i * 1234567) / decimal.Decimal(10**6) for i in range(N)], pa.decimal128(18, 6)),
        "d256": pa.array([decimal.Decimal(10**30 + i) / decimal.Decimal(10**10) for i in range(N)], pa.decimal256(40, 10)),
        "h": pa.array([float(i) / 8 for i in range(N)], pa.float16()),
        "pose": pose,
    })
    for codec in ["none", "snappy", "gzip", "brotli", "zstd", "lz4"]:
        for version in ["1.0", "2.0"]:
            pq.write_table(table, f"{out}/pyarrow-{codec}-v{version[0]}.parquet", compression=codec, data_page_version=version, row_group_size=20)
    pq.write_table(table, f"{out}/pyarrow-plain.parquet", use_dictionary=False, compression="zstd")
    pq.write_table(table.drop_columns(["pose", "d", "d256", "h"]), f"{out}/pyarrow-encodings.parquet", use_dictionary=False,
                   column_encoding={"x": "BYTE_STREAM_SPLIT", "y": "BYTE_STREAM_SPLIT", "i": "DELTA_BINARY_PACKED", "time_ns": "DELTA_BINARY_PACKED", "time_ms": "DELTA_BINARY_PACKED", "u": "DELTA_BINARY_PACKED"})
    pq.write_table(table.select(["time_ns", "x", "y"]), f"{out}/pyarrow-int96.parquet", use_deprecated_int96_timestamps=True)
    # Decimals as FIXED_LEN_BYTE_ARRAY in DELTA_BYTE_ARRAY, as parquet-mr's v2 writer stores them.
    pq.write_table(table.select(["time_ms", "x", "d", "d256"]), f"{out}/pyarrow-delta-decimals.parquet", use_dictionary=False, data_page_version="2.0",
                   column_encoding={"d": "DELTA_BYTE_ARRAY", "d256": "DELTA_BYTE_ARRAY"})
    # An empty batch between two: a row group of 0 rows, its chunks at offset 0.
    with pq.ParquetWriter(f"{out}/pyarrow-empty-row-group.parquet", table.schema) as w:
        w.write_table(table.slice(0, 25))
        w.write_table(table.slice(0, 0))
        w.write_table(table.slice(25))


def pandas_logs(out):
    import pandas as pd

    c = base_columns()
    records = [{"time": pd.Timestamp(t, unit="ns", tz="UTC"), "pose": {"x": x, "y": y}, "i": i} for t, x, y, i in zip(c["t_ns"], c["x"], c["y"], c["i"])]
    df = pd.json_normalize(records)  # columns time, i, pose.x, pose.y
    df.to_parquet(f"{out}/pandas-pyarrow-dotted.parquet", engine="pyarrow")
    df.to_parquet(f"{out}/pandas-fastparquet-dotted.parquet", engine="fastparquet")


def fastparquet_logs(out):
    import fastparquet
    import pandas as pd

    c = base_columns()
    df = pd.DataFrame({"time": pd.to_datetime(c["t_ns"], unit="ns", utc=True), "x": c["x"], "y": c["y"], "i": c["i"]})
    for codec in ["SNAPPY", "GZIP", "ZSTD", "BROTLI", "LZ4"]:
        fastparquet.write(f"{out}/fastparquet-{codec.lower()}.parquet", df, compression=codec, row_group_offsets=[0, 20, 40])
    fastparquet.write(f"{out}/fastparquet-int96.parquet", df, times="int96")


def polars_logs(out):
    import polars as pl

    c = base_columns()
    df = pl.DataFrame({"time": pl.Series(c["t_ns"]).cast(pl.Datetime("ns", "UTC")), "x": c["x"], "y": pl.Series(c["y"], dtype=pl.Float32), "i": c["i"]})
    df = df.with_columns(pl.struct([pl.col("x"), pl.col("y")]).alias("pose"), pl.col("time").cast(pl.Datetime("ms", "UTC")).alias("time_ms"))
    for codec in ["zstd", "lz4", "snappy", "gzip", "brotli", "uncompressed"]:
        df.write_parquet(f"{out}/polars-{codec}.parquet", compression=codec, row_group_size=20)


def duckdb_logs(out):
    import duckdb

    c = base_columns()
    con = duckdb.connect()
    rows = ", ".join(f"({t}, {x!r}, {y!r}, {i})" for t, x, y, i in zip(c["t_ns"], c["x"], c["y"], c["i"]))
    con.execute(f"CREATE TABLE log AS SELECT make_timestamp_ns(t::BIGINT) AS time, make_timestamp_ns(t::BIGINT)::TIMESTAMP AS time_us, x::DOUBLE AS x, y::FLOAT AS y, i::INTEGER AS i, (i / 8)::DECIMAL(18, 3) AS d, {{'x': x::DOUBLE, 'y': y::FLOAT}} AS pose FROM (VALUES {rows}) v(t, x, y, i)")
    for codec in ["zstd", "snappy", "gzip", "brotli", "lz4", "uncompressed"]:
        con.execute(f"COPY log TO '{out}/duckdb-{codec}.parquet' (FORMAT PARQUET, COMPRESSION {codec}, ROW_GROUP_SIZE 20)")


def arrow_logs(out):
    """Arrow IPC as pyarrow (file and stream; uncompressed, LZ4 frame, zstd),
    pandas (`to_feather`, flattened dotted names) and Polars (`write_ipc`,
    `write_ipc_stream`) write it."""
    import pandas as pd
    import polars as pl
    import pyarrow.feather as feather
    import pyarrow.ipc as ipc

    c = base_columns()
    table = pa.table({
        "time": pa.array(c["t_ns"], pa.timestamp("ns", tz="UTC")),
        "time_ms": pa.array([v // 10**6 for v in c["t_ns"]], pa.timestamp("ms")),
        "x": c["x"], "y": pa.array(c["y"], pa.float32()), "i": pa.array(c["i"], pa.int16()),
        "d": pa.array([decimal.Decimal(i * 1234567) / decimal.Decimal(10**6) for i in range(N)], pa.decimal128(18, 6)),
        "pose": pa.StructArray.from_arrays([pa.array(c["x"]), pa.array(c["y"])], names=["x", "y"]),
        "level": pa.array([float(i % 4) for i in range(N)]).dictionary_encode(),
    })
    for codec in [None, "lz4", "zstd"]:
        name = codec or "none"
        with ipc.new_file(f"{out}/pyarrow-{name}.arrow", table.schema, options=ipc.IpcWriteOptions(compression=codec)) as w:
            for batch in table.to_batches(max_chunksize=20):
                w.write_batch(batch)
        with ipc.new_stream(f"{out}/pyarrow-{name}.arrows", table.schema, options=ipc.IpcWriteOptions(compression=codec)) as w:
            for batch in table.to_batches(max_chunksize=20):
                w.write_batch(batch)
    records = [{"time": pd.Timestamp(t, unit="ns", tz="UTC"), "pose": {"x": x, "y": y}, "i": i} for t, x, y, i in zip(c["t_ns"], c["x"], c["y"], c["i"])]
    feather.write_feather(pd.json_normalize(records), f"{out}/pandas-feather-dotted.arrow")
    df = pl.DataFrame({"time": pl.Series(c["t_ns"]).cast(pl.Datetime("ns", "UTC")), "x": c["x"], "y": pl.Series(c["y"], dtype=pl.Float32), "i": c["i"]})
    df = df.with_columns(pl.struct([pl.col("x"), pl.col("y")]).alias("pose"))
    for codec in ["uncompressed", "lz4", "zstd"]:
        df.write_ipc(f"{out}/polars-{codec}.arrow", compression=codec)
        df.write_ipc_stream(f"{out}/polars-{codec}.arrows", compression=codec)


def exact(value, field_type):
    """pyarrow's value as the double nearest its exact value."""
    if value is None:
        return None
    if pa.types.is_timestamp(field_type):
        digits = {"s": 0, "ms": 3, "us": 6, "ns": 9}[field_type.unit]
        return float(fractions.Fraction(value, 10**digits))
    if pa.types.is_decimal(field_type):
        return float(value)
    if isinstance(value, bool):
        return float(value)
    return float(value)


def leaves(schema):
    """(path as stlc takes it, pyarrow field path, type) of every numeric leaf."""
    out = []

    def walk(field, prefix, names):
        t = field.type
        if pa.types.is_dictionary(t):
            t = t.value_type
        if pa.types.is_struct(t):
            for sub in t:
                walk(sub, prefix + [sub.name], names + [sub.name])
            return
        numeric = pa.types.is_integer(t) or pa.types.is_floating(t) or pa.types.is_decimal(t) or pa.types.is_timestamp(t) or pa.types.is_boolean(t)
        if numeric:
            path = ".".join(f'"{n}"' if "." in n else n for n in prefix)
            out.append((path, names, t))

    for f in schema:
        walk(f, [f.name], [f.name])
    return out


def read(path):
    """pyarrow's read of a log: Parquet, Arrow IPC file or stream."""
    import pyarrow.ipc as ipc

    if path.endswith(".parquet"):
        return pq.read_table(path)
    if path.endswith(".arrows"):
        return ipc.open_stream(path).read_all()
    return ipc.open_file(path).read_all()


def expected(path):
    table = read(path)
    columns = leaves(table.schema)
    values = []
    for _, names, t in columns:
        col = table.column(names[0]).combine_chunks()
        for n in names[1:]:
            col = col.field(n)
        if pa.types.is_dictionary(col.type):
            col = col.dictionary_decode()
        raw = col.cast(pa.int64()).to_pylist() if pa.types.is_timestamp(t) else col.to_pylist()
        values.append([exact(v, t) for v in raw])
    lines = [",".join(["row"] + [p for p, _, _ in columns])]
    for r in range(table.num_rows):
        lines.append(",".join([str(r)] + [repr(v[r]) for v in values]))
    return "\n".join(lines) + "\n"


def logs():
    return sorted(f for f in os.listdir(HERE) if f.endswith((".parquet", ".arrow", ".arrows")))


def stem(f):
    return f.rsplit(".", 1)[0] + ("-stream" if f.endswith(".arrows") else "-file" if f.endswith(".arrow") else "")


def write_expected(out):
    os.makedirs(os.path.join(out, "expected"), exist_ok=True)
    for f in logs():
        with open(os.path.join(out, "expected", stem(f) + ".csv"), "w") as fh:
            fh.write(expected(os.path.join(HERE, f)))


def check():
    bad = []
    for f in logs():
        with open(os.path.join(HERE, "expected", stem(f) + ".csv")) as fh:
            if fh.read() != expected(os.path.join(HERE, f)):
                bad.append(f)
    if bad:
        sys.exit(f"pyarrow reads other values than expected/ from {', '.join(bad)}: run make.py")
    print(f"expected/ is pyarrow's read of the {len(logs())} committed logs")


if __name__ == "__main__":
    if sys.argv[1:] == ["--check"]:
        check()
        sys.exit(0)
    for writer in (pyarrow_logs, pandas_logs, fastparquet_logs, polars_logs, duckdb_logs, arrow_logs):
        writer(HERE)
    write_expected(HERE)
