"""stlc.spark on a real standalone Spark cluster: a master and two workers on
127.0.0.1 started here and stopped after, the example fleet grouped by log,
every row compared with `stlc monitor`'s fleet report. Runs with STLC_SPARK=1
(pyspark and a Java runtime installed); `.ci/run` runs it as its own step."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

if not os.environ.get("STLC_SPARK"):
    pytest.skip("the Spark cluster test runs with STLC_SPARK=1", allow_module_level=True)

pyspark = pytest.importorskip("pyspark")

import stlc  # noqa: E402
import stlc.spark  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
ROVER = os.path.join(ROOT, "examples", "fleet", "rover.stl")
LOGS = os.path.join(ROOT, "examples", "fleet", "logs")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(check, seconds, what):
    deadline = time.time() + seconds
    while time.time() < deadline:
        try:
            if check():
                return
        except OSError:
            pass
        time.sleep(0.5)
    raise TimeoutError(f"{what} did not come up in {seconds} s")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    home = os.path.dirname(pyspark.__file__)
    spark_class = os.path.join(home, "bin", "spark-class")
    port, ui = free_port(), free_port()
    env = dict(os.environ, SPARK_HOME=home, PYSPARK_PYTHON=sys.executable, SPARK_LOCAL_IP="127.0.0.1", SPARK_NO_DAEMONIZE="1")
    logs = tmp_path_factory.mktemp("spark-logs")
    procs = []

    def start(name, *args):
        out = open(logs / f"{name}.log", "w")
        procs.append(subprocess.Popen([spark_class, *args], env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True))

    start("master", "org.apache.spark.deploy.master.Master", "--host", "127.0.0.1", "--port", str(port), "--webui-port", str(ui))
    master = f"spark://127.0.0.1:{port}"
    try:
        wait_for(lambda: socket.create_connection(("127.0.0.1", port), timeout=1).close() or True, 120, "the Spark master")
        for i in range(2):
            work = tmp_path_factory.mktemp(f"worker{i}")
            start(f"worker{i}", "org.apache.spark.deploy.worker.Worker", master, "--host", "127.0.0.1", "--cores", "1", "--memory", "1g",
                  "--webui-port", str(free_port()), "--work-dir", str(work))

        def two_workers():
            state = json.load(urllib.request.urlopen(f"http://127.0.0.1:{ui}/json", timeout=2))
            return sum(1 for w in state.get("workers", []) if w.get("state") == "ALIVE") == 2

        wait_for(two_workers, 120, "two Spark workers")
        yield master
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


def test_fleet_on_a_two_worker_cluster_equals_the_command_line(cluster):
    from pyspark.sql import SparkSession
    from pyspark.sql import functions as F

    cli = os.environ.get("STLC_BIN")
    if not cli:
        pytest.fail("STLC_BIN must name the stlc binary to compare with")
    # The executors' Python: this one, which has stlc (Spark takes the
    # variable, and `python3` from the PATH without it).
    os.environ["PYSPARK_PYTHON"] = sys.executable
    spark = (
        SparkSession.builder.master(cluster).appName("stlc-fleet")
        .config("spark.executor.memory", "768m").config("spark.pyspark.python", sys.executable)
        .config("spark.sql.shuffle.partitions", "4").getOrCreate()
    )
    try:
        files = sorted(os.path.abspath(os.path.join(LOGS, f)) for f in os.listdir(LOGS) if f.endswith(".parquet"))
        df = spark.read.parquet(*files).withColumn("log", F.element_at(F.split(F.input_file_name(), "/"), -1))
        fn = stlc.spark.monitor(ROVER, by="log", time="time", map="x=pose.x,y=pose.y")
        rows = df.groupBy("log").applyInArrow(fn, stlc.spark.SCHEMA).collect()
        pandas_rows = df.groupBy("log").applyInPandas(stlc.spark.monitor_pandas(ROVER, by="log", time="time", map="x=pose.x,y=pose.y"), stlc.spark.SCHEMA).collect()
        executors = spark.sparkContext._jsc.sc().getExecutorMemoryStatus().size() - 1
    finally:
        spark.stop()
    assert executors == 2
    out = subprocess.run([cli, "monitor", ROVER, LOGS, "--time", "time", "--map", "x=pose.x,y=pose.y", "--format", "json"], capture_output=True, text=True, cwd=ROOT)
    expected = {os.path.basename(r["log"]): r for r in json.loads(out.stdout)["logs"]}
    assert len(rows) == len(expected) == len(files)
    for got in (rows, pandas_rows):
        for row in got:
            e = expected[row["log"]]
            assert row["verdict"] == e["status"]
            assert row["robustness"] == e["robustness"]
            assert row["first_violation"] == e["first_violation"]
            assert row["first_violation_time"] == e["first_violation_time"]
            assert row["conjunct"] == e["conjunct"]
            assert (row["samples"], row["rows"]) == (e["samples"], e["rows"])
