"""Writes the Parquet and Arrow IPC fixtures of tests/it/logs.rs with pyarrow,
a writer independent of stlc's readers: `python3 make.py` in this directory
(pyarrow 26 wrote the committed files).

* `log-{seed}-{ts}.{parquet,arrow,arrows}`: the logs of `log(seed, 60)` in
  tests/it/logs.rs (the same xorshift generator), `time` a millisecond timestamp
  (`ts`) or float seconds, `pose { x: decimal(10, 2), y: int32 }`. Each seed is
  written with other writer settings (codecs, page versions, dictionaries,
  encodings, row groups, pages, columns before the wanted ones), so that the
  test covers them all against one independent zero-order hold.
* `types.{parquet,arrow}` and `types.csv`: one column per numeric type, and
  the same values as text (Python's repr, exact).
* `null.parquet`, `nan.parquet`, `null-parent.{parquet,arrow}`: errors.
"""

import decimal
import math

import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq

M64 = (1 << 64) - 1


def log(seed, rows):
    s = ((seed * 0x9E3779B97F4A7C15) & M64) | 1

    def nxt(m):
        nonlocal s
        s ^= (s << 13) & M64
        s ^= s >> 7
        s ^= (s << 17) & M64
        return s % m

    t = 1000 + nxt(1000)
    ms, x, y = [], [], []
    for _ in range(rows):
        ms.append(t)
        x.append((float(nxt(800)) - 100.0) / 100.0)
        y.append(nxt(4))
        t += 10 * nxt(30)
    return ms, x, y


def table(seed, ts, extra=False):
    ms, x, y = log(seed, 60)
    if ts:
        time = pa.array(ms, pa.timestamp("ms"))
    else:
        time = pa.array([m / 1000.0 for m in ms], pa.float64())
    xs = pa.array([decimal.Decimal(round(v * 100)).scaleb(-2) for v in x], pa.decimal128(10, 2))
    pose = pa.StructArray.from_arrays([xs, pa.array(y, pa.int32())], names=["x", "y"])
    columns, names = [time, pose], ["time", "pose"]
    if extra:
        # Columns of other layouts before and between the wanted ones: strings,
        # lists, a dictionary, views.
        n = len(ms)
        columns = [
            pa.array([f"r{i}" for i in range(n)]),
            pa.array([[i, i + 1] for i in range(n)], pa.list_(pa.int64())),
            time,
            pa.array(["a", "b"] * (n // 2)).dictionary_encode(),
            pa.array([f"view-{i}" * 3 for i in range(n)], pa.string_view()),
            pose,
        ]
        names = ["name", "pair", "time", "label", "note", "pose"]
    return pa.Table.from_arrays(columns, names=names)


PARQUET = {
    1: dict(compression="snappy", row_group_size=16),
    2: dict(compression="zstd", data_page_version="2.0", use_dictionary=False, data_page_size=64, write_batch_size=8),
    3: dict(compression="gzip", data_page_version="2.0", row_group_size=25),
    4: dict(compression="lz4", use_dictionary=False, column_encoding={"pose.y": "DELTA_BINARY_PACKED", "time": "DELTA_BINARY_PACKED"}),
}
ARROW = {1: None, 2: "lz4", 3: "zstd", 4: None}

for seed in range(1, 5):
    for ts in (True, False):
        name = f"log-{seed}-{'ts' if ts else 'seconds'}"
        t = table(seed, ts, extra=seed == 4)
        options = dict(PARQUET[seed])
        if seed == 3:
            # Seconds split by byte stream; timestamps as the legacy INT96.
            options.update(use_byte_stream_split=["time"] if not ts else False, use_deprecated_int96_timestamps=ts)
        if seed == 4 and not ts:
            options["column_encoding"] = {"pose.y": "DELTA_BINARY_PACKED"}
        if seed == 4:
            t = t.drop_columns(["note"])  # views are Arrow's alone
        pq.write_table(t, f"{name}.parquet", **options)
        t = table(seed, ts, extra=seed == 4)
        write = ipc.IpcWriteOptions(compression=ARROW[seed])
        batches = t.to_batches(max_chunksize=16)
        with ipc.new_file(f"{name}.arrow", t.schema, options=write) as w:
            for b in batches:
                w.write_batch(b)
        with ipc.new_stream(f"{name}.arrows", t.schema, options=write) as w:
            for b in batches:
                w.write_batch(b)

# One column per numeric type; the same values in types.csv.
n = 40
base = [(i * 37 % 23) - 11 for i in range(n)]
cols = {
    "i8": pa.array(base, pa.int8()),
    "u8": pa.array([b + 11 for b in base], pa.uint8()),
    "i16": pa.array([b * 1000 for b in base], pa.int16()),
    "u16": pa.array([(b + 11) * 2000 for b in base], pa.uint16()),
    "i32": pa.array([b * 100_000 for b in base], pa.int32()),
    "u32": pa.array([(b + 11) * 190_000_000 for b in base], pa.uint32()),
    "i64": pa.array([b * 10**15 for b in base], pa.int64()),
    "u64": pa.array([(b + 11) * 8 * 10**17 for b in base], pa.uint64()),
    "f16": pa.array([b / 4 for b in base], pa.float16()),
    "f32": pa.array([b / 3 for b in base], pa.float32()),
    "f64": pa.array([b / 7 for b in base], pa.float64()),
    "flag": pa.array([b > 0 for b in base], pa.bool_()),
    "d9": pa.array([decimal.Decimal(b * 12345).scaleb(-3) for b in base], pa.decimal128(9, 3)),
    "d18": pa.array([decimal.Decimal(b * 10**12 + 7).scaleb(-4) for b in base], pa.decimal128(18, 4)),
    "d38": pa.array([decimal.Decimal(b * 10**30 + 3).scaleb(-6) for b in base], pa.decimal128(38, 6)),
    "d76": pa.array([decimal.Decimal(b * 10**60 + 1).scaleb(-2) for b in base], pa.decimal256(76, 2)),
    "elapsed": pa.array([i * 250 for i in range(n)], pa.duration("ms")),
}
types = pa.table(cols)
pq.write_table(types, "types.parquet", row_group_size=15)
# The same with values stored as integers where the format allows it.
pq.write_table(types, "types-int-decimals.parquet", store_decimal_as_integer=True, data_page_version="2.0")
with ipc.new_file("types.arrow", types.schema) as w:
    w.write_table(types, max_chunksize=15)


def text(col, v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, decimal.Decimal):
        return repr(float(v))
    if col == "elapsed":
        return repr(v.total_seconds())
    return repr(float(v))


with open("types.csv", "w") as f:
    f.write(",".join(cols) + "\n")
    py = {k: v.to_pylist() for k, v in cols.items()}
    for i in range(n):
        f.write(",".join(text(k, py[k][i]) for k in cols) + "\n")

# Errors: a null in the second row group (row 12), a NaN, a null struct.
x = [1.0] * 10 + [1.0, None, 1.0]
bad = pa.table({"x": pa.array(x), "y": pa.array([2.0] * 13), "name": pa.array(["a"] * 13)})
pq.write_table(bad, "null.parquet", row_group_size=10)
nan = pa.table({"x": pa.array([1.0, math.nan]), "y": pa.array([2.0, 2.0]), "name": pa.array(["a", "a"])})
pq.write_table(nan, "nan.parquet")
pose = pa.StructArray.from_arrays([pa.array([1.0, 2.0, 3.0]), pa.array([1.0, 2.0, 3.0])], names=["x", "y"], mask=pa.array([False, False, True]))
parent = pa.table({"pose": pose})
pq.write_table(parent, "null-parent.parquet")
with ipc.new_file("null-parent.arrow", parent.schema) as w:
    w.write_table(parent)

# Union columns beside the states, in metadata V4 (where unions have a validity
# buffer) and V5 (where they have none): the buffers after them must be found.
sparse = pa.UnionArray.from_sparse(pa.array([0, 1, 0], pa.int8()), [pa.array([1, 2, 3]), pa.array(["a", "b", "c"])])
dense = pa.UnionArray.from_dense(pa.array([0, 1, 0], pa.int8()), pa.array([0, 0, 1], pa.int32()), [pa.array([1, 2]), pa.array(["a"])])
unions = pa.table({"u": sparse, "dense": dense, "x": [1.0, 2.0, 3.0], "y": [4.0, 5.0, 6.0]})
for version, name in ((ipc.MetadataVersion.V4, "v4"), (ipc.MetadataVersion.V5, "v5")):
    with ipc.new_file(f"unions-{name}.arrow", unions.schema, options=ipc.IpcWriteOptions(metadata_version=version)) as w:
        w.write_table(unions)

# Dictionary-encoded states: a file (one dictionary batch) and a stream whose
# dictionary grows by deltas from batch to batch; their values are x and y.
values = pa.array([0.5, 1.5, 2.5, 1.5, 0.5, 3.25, 2.5, 0.5])
codes = pa.DictionaryArray.from_arrays(pa.array([0, 1, 2, 1, 0, 3, 2, 0], pa.int8()), pa.array([0.5, 1.5, 2.5, 3.25]))
dictionary = pa.table({"x": codes, "y": values, "label": pa.array(list("abcdabcd")).dictionary_encode()})
with ipc.new_file("dictionary.arrow", dictionary.schema) as w:
    w.write_table(dictionary)
with ipc.new_stream("dictionary-deltas.arrows", dictionary.schema, options=ipc.IpcWriteOptions(emit_dictionary_deltas=True)) as w:
    for lo, hi in ((0, 3), (3, 6), (6, 8)):
        part = pa.table({
            "x": pa.DictionaryArray.from_arrays(pa.array(list(range(hi - lo)), pa.int8()), pa.array(values[lo:hi].to_pylist())),
            "y": values[lo:hi],
            "label": pa.array(list("abcdabcd"[lo:hi])).dictionary_encode(),
        })
        w.write_table(part)

# A flattened name with a dot beside a struct (pandas' json_normalize, then to_feather).
dotted = pa.table({"pose.x": [1.0, 2.0], "pose": pa.StructArray.from_arrays([pa.array([3.0, 4.0])], names=["y"])})
with ipc.new_file("dotted.arrow", dotted.schema) as w:
    w.write_table(dotted)
