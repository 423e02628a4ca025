"""The Python package against stlc's own command line and independent
computations. `STLC_BIN` names an stlc binary for the comparisons with the
command line (CI sets it, with `STLC_REQUIRE_CLI=1` so that they cannot be
skipped there)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import stlc

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
CASE_STUDY = os.path.join(ROOT, "specs", "robot_monitoring.stl")
ROVER = os.path.join(ROOT, "examples", "fleet", "rover.stl")
ROVER_LOGS = os.path.join(ROOT, "examples", "fleet", "logs")

SIMPLE = """
model m { state x, y; }
spec s for m = G[0,3] x > 0 & F[0,2] y >= 1;
"""


def cli():
    path = os.environ.get("STLC_BIN")
    if not path:
        if os.environ.get("STLC_REQUIRE_CLI"):
            pytest.fail("STLC_REQUIRE_CLI is set but STLC_BIN is not")
        pytest.skip("STLC_BIN not set")
    return path


def simple_reference(x, y):
    """Robustness of G[0,3] x > 0 & F[0,2] y >= 1 at every step whose windows
    the trace covers, by the textbook definition (min/max over windows)."""
    n = len(x)
    out = np.full(n, np.nan)
    for k in range(n - 3):
        g = min(x[k + i] for i in range(4))
        f = max(y[k + i] - 1 for i in range(3))
        out[k] = min(g, f)
    return out


# ---------------------------------------------------------------- front end


def test_load_check_and_spec_selection():
    program = stlc.load(CASE_STUDY)
    spec = program.spec()
    assert [s.name for s in program.specs] == [spec.name]
    summary = spec.check()
    assert summary["length"] == 45
    assert [c["class"] for c in summary["conjuncts"]] == ["progress", "progress", "target", "safety"]
    assert all(len(c["complete_interval"]) == 2 for c in summary["conjuncts"])
    assert spec.model.states == ("x", "y")
    assert spec.model.inputs == (("ux", -1.0, 1.0), ("uy", -1.0, 1.0))


def test_parse_error_has_code_place_and_rendering():
    with pytest.raises(stlc.StlError) as info:
        stlc.parse("model m { state x; }\nspec s for m = G[0,5] (x > ;", name="bad.stl")
    e = info.value
    assert e.code == "E0003"
    assert (e.file, e.line, e.column) == ("bad.stl", 2, 28)
    assert "unexpected" in e.message
    assert "bad.stl:2:28" in e.rendered
    assert e.diagnostics[0]["code"] == "E0003"


def test_unknown_name_and_several_errors():
    with pytest.raises(stlc.StlError) as info:
        stlc.parse("model m { state x; }\nspec a for m = G[0,5] z > 1;\nspec b for m = F[0,2] w < 0;")
    assert info.value.code.startswith("E01")
    assert len(info.value.diagnostics) == 2


def test_missing_file_is_an_io_error():
    with pytest.raises(stlc.StlError) as info:
        stlc.load(os.path.join(ROOT, "no-such-file.stl"))
    assert info.value.code == "E0602"


def test_unknown_spec_lists_the_specs():
    program = stlc.parse(SIMPLE)
    with pytest.raises(stlc.StlError) as info:
        program.spec("nope")
    assert "s" in (info.value.help or "")


def test_wrong_argument_types_name_the_argument():
    with pytest.raises(TypeError, match="text"):
        stlc.parse(42)
    spec = stlc.parse(SIMPLE).spec()
    with pytest.raises(ValueError, match="form"):
        spec.split(form="sideways")
    with pytest.raises(TypeError, match="dt"):
        spec.monitor({"x": [1.0], "y": [1.0]}, time="x", dt="fast")
    with pytest.raises(ValueError, match="kappa"):
        spec.split(kappa="soon")


# ---------------------------------------------------------------- split, MILP, compile


def test_split_of_the_case_study():
    spec = stlc.load(CASE_STUDY).spec()
    doc = spec.split(kappa=[0, 15, 30, 45])
    segments = doc["segments"]
    assert [(s["start"], s["end"]) for s in segments] == [(0, 15), (15, 30), (30, 45)]
    # The `.stl` text of the split is itself a valid program.
    text = spec.split(kappa=[0, 15, 30, 45], emit="text")
    assert stlc.parse(text).specs
    assert spec.split(kappa=[0, 15, 30, 45], emit="svg").startswith("<svg")


def test_bad_split_points_are_stl_errors():
    spec = stlc.load(CASE_STUDY).spec()
    with pytest.raises(stlc.StlError) as info:
        spec.split(kappa=[0, 15, 30])
    assert info.value.code.startswith("E04")


def test_milp_as_lp_and_mps():
    spec = stlc.load(CASE_STUDY).spec()
    lp = spec.milp("lp")
    mps = spec.milp("mps")
    assert lp.index("Minimize") < lp.index("Subject To") < lp.index("Bounds") < lp.index("General") < lp.index("End")
    assert "ROWS" in mps and "COLUMNS" in mps
    seg = spec.milp("lp", segment=1, kappa=[0, 15, 30, 45])
    assert len(seg) < len(lp)


def test_compile_writes_the_build_and_its_manifest(tmp_path):
    spec = stlc.load(CASE_STUDY).spec()
    written = spec.compile(tmp_path)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    listed = {a["path"] for a in manifest["artifacts"]}
    assert listed and all((tmp_path / p).exists() for p in listed)
    assert str(tmp_path / "manifest.json") in written


def test_compile_writes_every_artifact_or_none(tmp_path):
    """As `stlc compile`: an artifact that cannot be written (its path is a
    directory) leaves every file as it was, and no temporary file behind."""
    spec = stlc.load(CASE_STUDY).spec()
    spec.compile(tmp_path)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    paths = [a["path"] for a in manifest["artifacts"]]
    first, last = tmp_path / paths[0], tmp_path / paths[-1]
    first.write_text("edited by hand\n")
    last.unlink()
    last.mkdir()
    (last / "keep").write_text("")
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    with pytest.raises(OSError):
        spec.compile(tmp_path)
    after = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before


# ---------------------------------------------------------------- monitoring


def test_monitor_signal_matches_the_textbook_definition():
    rng = np.random.default_rng(7)
    x = rng.normal(1.0, 1.0, 200)
    y = rng.normal(0.5, 1.0, 200)
    r = stlc.parse(SIMPLE).spec().monitor({"x": x, "y": y})
    expected = simple_reference(x, y)
    np.testing.assert_array_equal(np.isnan(r.robustness), np.isnan(expected))
    ok = ~np.isnan(expected)
    np.testing.assert_allclose(r.robustness[ok], expected[ok], rtol=0, atol=1e-12)
    # Away from 0 the verdict is the robustness' sign (at 0 the boolean semantics decides).
    clear = ok & (expected != 0)
    assert np.array_equal(r.verdicts[clear] == 1, expected[clear] > 0)
    assert ((r.verdicts == -1) == np.isnan(r.robustness)).all()
    assert r.report["robustness"] == pytest.approx(expected[0])


def every_kind(columns):
    """The same columns as a dict, pandas, Polars and pyarrow objects."""
    pd = pytest.importorskip("pandas")
    pl = pytest.importorskip("polars")
    pa = pytest.importorskip("pyarrow")
    table = pa.table(columns)
    return {
        "dict of arrays": columns,
        "dict of lists": {k: list(v) for k, v in columns.items()},
        "pandas": pd.DataFrame(columns),
        "polars": pl.DataFrame(columns),
        "pyarrow table": table,
        "pyarrow batch": table.to_batches()[0],
        "pyarrow reader": pa.RecordBatchReader.from_batches(table.schema, table.to_batches(max_chunksize=37)),
    }


def test_every_input_kind_gives_the_same_result():
    rng = np.random.default_rng(1)
    columns = {"x": rng.normal(1, 1, 300), "y": rng.normal(0.5, 1, 300)}
    spec = stlc.parse(SIMPLE).spec()
    first = spec.monitor(columns)
    for kind, data in every_kind(columns).items():
        r = spec.monitor(data)
        assert r.report == first.report, kind
        np.testing.assert_array_equal(r.robustness, first.robustness, err_msg=kind)


def test_non_contiguous_and_non_float_columns():
    spec = stlc.parse(SIMPLE).spec()
    x = np.arange(40, dtype=np.float64) - 3
    y = np.ones(40)
    base = spec.monitor({"x": x[::2].copy(), "y": y[::2].copy()})
    strided = spec.monitor({"x": x[::2], "y": y[::2]})
    assert strided.report == base.report
    ints = spec.monitor({"x": (np.arange(40) - 3)[::2].astype(np.int32), "y": np.ones(20, dtype=np.int64)})
    assert ints.report == base.report
    f32 = spec.monitor({"x": x[::2].astype(np.float32), "y": np.ones(20, dtype=bool)})
    assert f32.report == base.report


def test_nulls_and_nans_are_e0501_naming_row_and_column():
    pd = pytest.importorskip("pandas")
    pl = pytest.importorskip("polars")
    pa = pytest.importorskip("pyarrow")
    spec = stlc.parse(SIMPLE).spec()
    x = [1.0, 2.0, None, 3.0]
    cases = {
        "numpy nan": {"x": np.array([1.0, 2.0, np.nan, 3.0]), "y": np.ones(4)},
        "pandas": pd.DataFrame({"x": x, "y": [1.0] * 4}),
        "polars": pl.DataFrame({"x": x, "y": [1.0] * 4}),
        "pyarrow": pa.table({"x": pa.array(x, pa.float64()), "y": pa.array([1.0] * 4)}),
    }
    for kind, data in cases.items():
        with pytest.raises(stlc.StlError) as info:
            spec.monitor(data)
        assert info.value.code == "E0501", kind
        assert "row 3" in info.value.message and "`x`" in info.value.message, (kind, info.value.message)


def test_wrong_shapes_and_types_name_the_argument():
    spec = stlc.parse(SIMPLE).spec()
    with pytest.raises(ValueError, match=r"data\['x'\].*1-D"):
        spec.monitor({"x": np.ones((3, 2)), "y": np.ones(3)})
    with pytest.raises(TypeError, match=r"data\['x'\]"):
        spec.monitor({"x": np.array(["a", "b"]), "y": np.ones(2)})
    with pytest.raises(TypeError, match="data"):
        spec.monitor(42)
    with pytest.raises(stlc.StlError) as info:
        spec.monitor({"x": np.ones(3)})
    assert info.value.code == "E0501" and "`y`" in info.value.message
    with pytest.raises(stlc.StlError) as info:
        spec.monitor({"x": np.ones(3), "y": np.ones(4)})
    assert info.value.code == "E0501"
    pa = pytest.importorskip("pyarrow")
    with pytest.raises(stlc.StlError) as info:
        spec.monitor(pa.table({"x": ["a", "b"], "y": [1.0, 2.0]}))
    assert info.value.code == "E0501" and "not a number" in info.value.message


def test_map_and_struct_paths_agree_with_the_command_line():
    pq = pytest.importorskip("pyarrow.parquet")
    pl = pytest.importorskip("polars")
    spec = stlc.load(ROVER).spec()
    log = os.path.join(ROVER_LOGS, sorted(os.listdir(ROVER_LOGS))[0])
    table = pq.read_table(log)
    r = spec.monitor(table, time="time", map={"x": "pose.x", "y": "pose.y"})
    assert r.report["time"]["clock"] == "timestamp"
    assert spec.monitor(pl.read_parquet(log), time="time", map="x=pose.x,y=pose.y").report == r.report
    flat = table.flatten().to_pandas()
    assert spec.monitor(flat, time="time", map={"x": "pose.x", "y": "pose.y"}).report == r.report
    out = subprocess.run([cli(), "monitor", ROVER, log, "--time", "time", "--map", "x=pose.x,y=pose.y", "--format", "json"], capture_output=True, text=True)
    assert json.loads(out.stdout) == r.report


def test_signal_agrees_with_the_command_line_step_by_step(tmp_path):
    rng = np.random.default_rng(3)
    x, y = rng.normal(1, 1, 100), rng.normal(0.5, 1, 100)
    path = tmp_path / "trace.csv"
    path.write_text("x,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(x, y)))
    spec_path = tmp_path / "simple.stl"
    spec_path.write_text(SIMPLE)
    out = subprocess.run([cli(), "monitor", str(spec_path), str(path), "--signal", "--format", "csv"], capture_output=True, text=True)
    lines = out.stdout.strip().splitlines()
    header = lines[0].split(",")
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    r = stlc.load(spec_path).spec().monitor({"x": x, "y": y})
    for k, row in enumerate(rows):
        value = row["robustness"]
        if value == "":
            assert np.isnan(r.robustness[k])
        else:
            assert float(value) == r.robustness[k]


def test_timestamps_put_samples_on_the_grid():
    pd = pytest.importorskip("pandas")
    spec = stlc.parse("model m { state x; step 0.5; }\nspec s for m = G[0,2] x > 0;").spec()
    times = pd.to_datetime(["2026-01-01T00:00:00.0", "2026-01-01T00:00:00.5", "2026-01-01T00:00:01.0", "2026-01-01T00:00:01.6", "2026-01-01T00:00:02.0"], utc=True, format="ISO8601")
    df = pd.DataFrame({"t": times, "x": [1.0, 2.0, 3.0, -1.0, 5.0]})
    r = spec.monitor(df, time="t")
    assert r.report["time"]["clock"] == "timestamp"
    assert r.report["time"]["t0"] == pytest.approx(times[0].timestamp())
    # Held: step 3 (1.5 s) holds the sample of 1.0 s (3.0); step 4 (2.0 s) has its own (5.0),
    # so the -1.0 of 1.6 s is never on the grid.
    np.testing.assert_allclose(r.robustness[:3], [1.0, 2.0, 3.0])
    # Linear: step 3 is 3 + (0.5 / 0.6)(-1 - 3) = -1/3 (to the microsecond that
    # seconds since 1970 keep in a float64).
    linear = spec.monitor(df, time="t", resample="linear")
    np.testing.assert_allclose(linear.robustness[:3], [1.0, -1 / 3, -1 / 3], rtol=1e-5)
    with pytest.raises(ValueError, match="dt"):
        stlc.parse(SIMPLE).spec().monitor({"t": [0.0, 1.0], "x": [1.0, 1.0], "y": [1.0, 1.0]}, time="t")


def test_online_monitor_decides_what_the_offline_one_does():
    rng = np.random.default_rng(5)
    x, y = rng.normal(1, 1, 50), rng.normal(0.5, 1, 50)
    spec = stlc.parse(SIMPLE).spec()
    offline = spec.monitor({"x": x, "y": y})
    online = spec.online()
    decided = {}
    for a, b in zip(x, y):
        for step in online.update(x=a, y=b):
            decided[step.step] = step.robustness
    assert sorted(decided) == list(range(len(x) - 3))
    for k, v in decided.items():
        assert v == offline.robustness[k]
    assert online.finish()["robustness"] == offline.report["robustness"]
    with pytest.raises(TypeError, match="y"):
        spec.online().update(x=1.0)


# ---------------------------------------------------------------- synthesis


def test_synthesis_of_the_case_study_is_confirmed_by_the_monitor():
    spec = stlc.load(CASE_STUDY).spec()
    run = spec.synthesize(mode="modular", kappa=[0, 15, 30, 45], time_limit=30)
    assert run.satisfied, run.message
    assert run.states.shape == (46, 2) and run.inputs.shape == (45, 2)
    assert len(run.problems) >= 3 and all("binaries" in p for p in run.problems)
    assert np.all(np.abs(run.inputs) <= 1.0 + 1e-12)
    check = spec.monitor(run.trajectory())
    assert check.satisfied
    assert check.report["robustness"] == pytest.approx(run.robustness)


def test_monolithic_synthesis_and_infeasible_specs():
    spec = stlc.parse(
        "model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec far for m = F[0,3] x >= 10;\nspec near for m = F[0,3] x >= 2;"
    )
    near = spec.spec("near").synthesize(mode="monolithic", objective="feasibility")
    assert near.satisfied and near.states[:, 0].max() >= 2
    far = spec.spec("far").synthesize(mode="monolithic")
    assert far.outcome == "infeasible" and far.states is None
    with pytest.raises(ValueError, match="mode"):
        spec.spec("near").synthesize(mode="fast")


# ---------------------------------------------------------------- stlpy and fleets


STLPY_SCENARIOS = [
    ("ReachAvoid", lambda b: b.ReachAvoid((7, 8, 8, 9), (3, 5, 4, 6), 10), [1.0, 2.0, 0, 0], ["monolithic", "modular"]),
    ("EitherOr", lambda b: b.EitherOr((7, 8, 8, 9), (1, 2, 6, 7), (7, 8, 4.5, 5.5), (3, 5, 4, 6), 20, 5), [2.0, 2.0, 0, 0], ["monolithic"]),
    ("NarrowPassage", lambda b: b.NarrowPassage(25), [3.0, 3.6, 0, 0], ["monolithic", "modular"]),
]


@pytest.mark.parametrize("name, build, x0, modes", STLPY_SCENARIOS, ids=[s[0] for s in STLPY_SCENARIOS])
def test_stlpy_benchmarks_through_from_stlpy_satisfy_stlpys_robustness(name, build, x0, modes):
    benchmarks = pytest.importorskip("stlpy.benchmarks")
    scenario = build(benchmarks)
    formula, system = scenario.GetSpecification(), scenario.GetSystem()
    spec = stlc.from_stlpy(formula, system, x0, (-0.5, 0.5), states=["px", "py", "vx", "vy"], name=name.lower())
    assert spec.name == name.lower() and "model plant" in spec.program.source
    for mode in modes:
        run = spec.synthesize(mode=mode, objective="feasibility", solver="microlp", time_limit=30)
        assert run.satisfied, (mode, run.message)
        u = np.vstack([run.inputs, np.zeros((1, run.inputs.shape[1]))])
        y = system.C @ run.states.T + system.D @ u.T
        assert formula.robustness(y, 0)[0] >= 0, mode
        assert spec.monitor(run.trajectory()).satisfied


def test_from_stlpy_refuses_predicates_on_inputs():
    pytest.importorskip("stlpy")
    from stlpy.STL import LinearPredicate
    from stlpy.systems import LinearSystem

    system = LinearSystem(np.eye(1), np.eye(1), np.array([[1.0], [0.0]]), np.array([[0.0], [1.0]]))
    on_input = LinearPredicate(np.array([0.0, 1.0]), 0.2).always(0, 3)
    with pytest.raises(ValueError, match="inputs"):
        stlc.from_stlpy(on_input, system, [0.0], (-1, 1))


def test_monitor_fleet_matches_the_command_line():
    pq = pytest.importorskip("pyarrow.parquet")
    pa = pytest.importorskip("pyarrow")
    pl = pytest.importorskip("polars")
    files = sorted(f for f in os.listdir(ROVER_LOGS) if f.endswith(".parquet"))
    tables = []
    for f in files:
        t = pq.read_table(os.path.join(ROVER_LOGS, f))
        tables.append(t.append_column("log", pa.array([f"examples/fleet/logs/{f}"] * t.num_rows)))
    fleet = pa.concat_tables(tables)
    report = stlc.monitor_fleet(fleet, ROVER, by="log", time="time", map={"x": "pose.x", "y": "pose.y"})
    assert report.num_rows == len(files)
    as_polars = stlc.monitor_fleet(pl.from_arrow(fleet), ROVER, by="log", time="time", map={"x": "pose.x", "y": "pose.y"})
    assert as_polars.to_arrow().to_pylist() == report.to_pylist()
    out = subprocess.run([cli(), "monitor", ROVER, ROVER_LOGS, "--time", "time", "--map", "x=pose.x,y=pose.y", "--format", "json"], capture_output=True, text=True, cwd=ROOT)
    logs = {r["log"]: r for r in json.loads(out.stdout)["logs"]}
    for row in report.to_pylist():
        expected = logs[row["log"]]
        assert row["verdict"] == expected["status"]
        assert row["robustness"] == expected["robustness"]
        assert row["first_violation"] == expected["first_violation"]
        assert row["samples"] == expected["samples"]
        assert row["rows"] == expected["rows"]


def test_the_api_reference_is_current():
    tool = os.path.join(ROOT, "python", "tools", "api_doc.py")
    out = subprocess.run([sys.executable, tool, "--check"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_ctrl_c_interrupts_a_synthesis():
    """SIGINT during a long solve raises KeyboardInterrupt at once (the GIL is
    released and the waiting thread checks for signals)."""
    import signal
    import time as clock

    script = (
        "import stlc\n"
        f"spec = stlc.load({os.path.join(ROOT, 'specs', 'warehouse_patrol.stl')!r}).spec()\n"
        "print('solving', flush=True)\n"
        "spec.synthesize(mode='monolithic', solver='microlp', objective='robustness', time_limit=60)\n"
        "print('finished', flush=True)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "solving"
    clock.sleep(1.0)
    sent = clock.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert clock.monotonic() - sent < 5.0
    assert "KeyboardInterrupt" in err and "finished" not in out


# ---------------------------------------------------------------- log files

BAG_MAP = "x=/odom.pose.pose.position.x,y=/odom.pose.pose.position.y,v=/cmd_vel.linear.x"


def test_a_bag_file_is_monitored_by_the_readers_of_the_cli():
    """spec.monitor("run.mcap") reads the bag as `stlc monitor` does: the same
    report and signal, from MCAP and from rosbag2's SQLite storage alike."""
    spec = stlc.load("tests/data/bags/drive.stl").spec()
    mcap = spec.monitor("tests/data/bags/odom_cmd.mcap", map=BAG_MAP)
    db3 = spec.monitor("tests/data/bags/odom_cmd_db3", map=BAG_MAP)
    assert mcap.report["time"]["streams"] == {"first_message": 1_700_000_000.0, "skipped": 1}
    assert len(mcap.robustness) > 10 and mcap.verdict in ("satisfied", "violated", "undecided")
    np.testing.assert_array_equal(mcap.robustness, db3.robustness)
    out = subprocess.run([cli(), "monitor", "tests/data/bags/drive.stl", "tests/data/bags/odom_cmd.mcap", "--map", BAG_MAP, "--format", "json"], capture_output=True, text=True)
    assert json.loads(out.stdout) == mcap.report
    # Without a step the bag is refused as by the CLI, naming the keyword.
    bare = stlc.parse("model m { state x; }\nspec s for m = G[0,2] x > 0;").spec()
    with pytest.raises(stlc.StlError) as info:
        bare.monitor("tests/data/bags/odom_cmd.mcap", map="x=/odom.pose.pose.position.x")
    assert info.value.code == "E0601" and "dt" in (info.value.help or "")


def test_a_parquet_or_arrow_file_is_the_table_it_holds():
    """A log file read by stlc's readers gives the signal of the same rows
    handed over as a pyarrow table."""
    import pyarrow.parquet as pq

    spec = stlc.parse("model m { state x, y; }\nspec s for m = G[0,3] x > 0 & F[0,2] y >= 1;").spec()
    path = "tests/data/logs/columnar/log-1-seconds.parquet"
    from_file = spec.monitor(path, map="x=pose.x,y=pose.y", time="time", dt=0.1)
    from_table = spec.monitor(pq.read_table(path), map="x=pose.x,y=pose.y", time="time", dt=0.1)
    np.testing.assert_array_equal(from_file.robustness, from_table.robustness)
    assert from_file.report["time"]["rows"] == from_table.report["time"]["rows"] > 0
    arrow = spec.monitor("tests/data/logs/columnar/log-1-seconds.arrow", map="x=pose.x,y=pose.y", time="time", dt=0.1)
    np.testing.assert_array_equal(arrow.robustness, from_file.robustness)


def test_inspect_lists_what_a_log_holds_as_the_cli_does():
    bag = stlc.inspect("tests/data/bags/odom_cmd.mcap")
    topics = {t["topic"]: t for t in bag["topics"]}
    assert topics["/odom"]["message_type"] == "nav_msgs/msg/Odometry"
    assert "pose.pose.position.x" in topics["/odom"]["fields"]
    log = stlc.inspect("tests/data/logs/columnar/log-1-seconds.parquet")
    assert log["format"] == "parquet" and log["rows"] > 0
    for path in ["tests/data/bags/odom_cmd.mcap", "tests/data/logs/columnar/log-1-seconds.parquet"]:
        out = subprocess.run([cli(), "inspect", path, "--format", "json"], capture_output=True, text=True)
        assert json.loads(out.stdout) == stlc.inspect(path)
    with pytest.raises(stlc.StlError) as info:
        stlc.inspect("tests/data/no-such.mcap")
    assert info.value.code.startswith("E0")


def test_a_help_that_asks_for_a_setting_names_the_keyword():
    """The library's helps name no flag: Python says how it takes the setting."""
    spec = stlc.parse("model m { state x; }\nspec s for m = G[0,6] x >= 0;").spec()
    with pytest.raises(stlc.StlError) as info:
        spec.split()
    assert info.value.code == "E0410" and "kappa=" in info.value.help and "--kappa" not in info.value.help


def test_online_update_takes_chunks_with_the_values_of_one_monitor_call():
    """Streaming data arrives in batches: update() with arrays pushes them as
    consecutive samples; chunks of any sizes give the steps and values of
    pushing one sample at a time, and of monitoring the whole trace at once."""
    spec = stlc.parse(SIMPLE).spec()
    rng = np.random.default_rng(11)
    x, y = rng.normal(1.0, 1.0, 500), rng.normal(0.5, 1.0, 500)
    whole = spec.monitor({"x": x, "y": y})
    one = spec.online()
    singles = [s for k in range(len(x)) for s in one.update(x=float(x[k]), y=float(y[k]))]
    chunked = spec.online()
    steps, cuts = [], [0, 1, 2, 17, 100, 101, 350, 500]
    for a, b in zip(cuts, cuts[1:]):
        got = chunked.update(x=x[a:b], y=list(y[a:b]))
        assert isinstance(got, stlc.Steps) and len(got) == len(got.robustness)
        steps.extend(got)
    assert steps == singles and len(steps) == len(x) - 3
    decided = ~np.isnan(whole.robustness)
    np.testing.assert_array_equal([s.robustness for s in steps], whole.robustness[decided])
    assert chunked.finish() == one.finish()
    with pytest.raises(ValueError, match="has 2 values"):
        spec.online().update(x=[1.0, 2.0, 3.0], y=[1.0, 2.0])
    with pytest.raises(stlc.StlError):
        spec.online().update(x=[1.0, float("nan")], y=[1.0, 2.0])


def test_a_time_column_without_a_step_is_named_in_the_error():
    spec = stlc.parse("model m { state x; }\nspec s for m = G[0,2] x > 0;").spec()
    with pytest.raises(ValueError, match=r"^time = t needs the spec's step in seconds: dt ="):
        spec.monitor({"x": np.ones(5), "t": np.arange(5.0)}, time="t")


def test_terms_are_monitored_offline_and_online_and_refused_by_synthesis():
    """Products, `abs` and a term as a formula: robustness by hand, the online
    monitor the same values, and synthesis refusing the product with E0201."""
    source = "model m { state x, y; input u in [-1, 1]; x' = x + u; y' = y + u; init x = 0, y = 0; }\nspec s for m = G[0,2] (x * y - 1 | abs(x - 2) <= 0.5);\n"
    rng = np.random.default_rng(3)
    x, y = rng.normal(1.0, 1.5, 300), rng.normal(0.5, 1.5, 300)
    spec = stlc.parse(source).spec()
    r = spec.monitor({"x": x, "y": y})
    point = np.maximum(x * y - 1, 0.5 - np.abs(x - 2))
    expected = np.array([point[k:k + 3].min() for k in range(len(x) - 2)])
    np.testing.assert_array_equal(r.robustness[:len(expected)], expected)
    online = spec.online().update(x=x, y=y)
    np.testing.assert_array_equal(online.robustness[:len(expected)], expected)
    with pytest.raises(stlc.StlError) as e:
        spec.synthesize(mode="monolithic")
    assert e.value.code == "E0201" and "a product of states" in e.value.message


def test_an_either_or_spec_is_synthesised_modularly_through_its_alternatives():
    """Outside the fragment, with a disjunction of missions: the default mode
    takes the alternative that works (A is behind a wall, B is not)."""
    source = """model plane { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 0; }
region A = box { x in [4, 5], y in [4, 5] };
region B = box { x in [-6, -5], y in [0, 1] };
region WALL = box { x in [2, 3], y in [-9, 9] };
spec s = G[0,20] !WALL & (F[0,10] G[0,2] A | F[0,10] G[0,2] B) & G[0,20] y <= 8;
"""
    spec = stlc.parse(source).spec()
    r = spec.synthesize()
    assert r.satisfied, r.message
    assert r.states[:, 0].min() <= -5 and r.states[:, 0].max() < 2
    assert spec.monitor({"x": r.states[:, 0], "y": r.states[:, 1]}).report["verdict"] == "satisfied"
