//! ROS 2 bags through `stlc monitor`: the bags of tests/data/bags/ (MCAP
//! written by rosbags' and mcap-ros2-support's serialisers, rosbag2
//! directories of .db3 and split MCAP files, protobuf and JSON channels;
//! tests/data/bags/make_bags.py), against the same samples decoded by rosbags
//! and put on the grid topic by topic in Python, written as CSV: equal reports
//! and signals byte for byte. Corrupt and truncated bags, unknown topics and
//! fields, old .db3 files are errors that say where.

use super::common::{code, scratch, stlc, text};

const SPEC: &str = "tests/data/bags/drive.stl";
const MAP: &str = "x=/odom.pose.pose.position.x,y=/odom.pose.pose.position.y,v=/cmd_vel.linear.x";

fn monitor_bag(bag: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["monitor", SPEC, bag, "--map", MAP];
    args.extend_from_slice(extra);
    stlc(&args)
}

#[test]
fn a_bag_reads_the_samples_an_independent_decoder_reads() {
    let csv = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.csv", "--time", "time", "--signal", "--format", "csv"]);
    assert_eq!(code(&csv), 0, "{}", text(&csv.stderr));
    let report = |o: &std::process::Output| {
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        // A bag's times are timestamps; the CSV's column is plain seconds.
        v["time"]["clock"] = serde_json::Value::Null;
        // Where a bag's grid began (the CSV's rows are already on it).
        v["time"].as_object_mut().unwrap().remove("streams");
        v
    };
    let csv_report = report(&stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.csv", "--time", "time", "--format", "json"]));
    for bag in [
        "tests/data/bags/odom_cmd.mcap",
        "tests/data/bags/odom_cmd_lz4.mcap",
        "tests/data/bags/odom_cmd_be.mcap",
        "tests/data/bags/odom_cmd_db3",
        "tests/data/bags/odom_cmd_db3/odom_cmd_db3.db3",
        "tests/data/bags/odom_cmd_split",
    ] {
        let out = monitor_bag(bag, &["--signal", "--format", "csv"]);
        assert_eq!(code(&out), 0, "{bag}: {}", text(&out.stderr));
        assert_eq!(text(&out.stdout), text(&csv.stdout), "{bag}: the signal byte for byte");
        assert_eq!(report(&monitor_bag(bag, &["--format", "json"])), csv_report, "{bag}");
    }
    // The grid starts at the first /odom message; /cmd_vel's first is 5 ms
    // later, so step 0 of the grid is not monitored.
    let v: serde_json::Value = serde_json::from_slice(&monitor_bag("tests/data/bags/odom_cmd.mcap", &["--format", "json"]).stdout).unwrap();
    assert_eq!(v["time"]["streams"], serde_json::json!({"first_message": 1_700_000_000.0, "skipped": 1}));
    let report_text = text(&monitor_bag("tests/data/bags/odom_cmd.mcap", &[]).stdout);
    assert!(report_text.contains("monitored from t = 2023-11-14T22:13:20.100Z: the first step at which every mapped topic has had a message (1 grid step after"), "{report_text}");
}

#[test]
fn each_topic_is_interpolated_from_its_own_messages() {
    // The CSV holds the per-topic linear values on the grid (computed in
    // Python): its rows are on the grid already, held as they are.
    let csv = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd_linear.csv", "--time", "time", "--signal", "--format", "csv"]);
    assert_eq!(code(&csv), 0, "{}", text(&csv.stderr));
    let bag = monitor_bag("tests/data/bags/odom_cmd.mcap", &["--resample", "linear", "--signal", "--format", "csv"]);
    assert_eq!(code(&bag), 0, "{}", text(&bag.stderr));
    assert_eq!(text(&bag.stdout), text(&csv.stdout));
    let held = monitor_bag("tests/data/bags/odom_cmd.mcap", &["--signal", "--format", "csv"]);
    assert_ne!(text(&held.stdout), text(&bag.stdout), "the commands change between messages: linear differs from hold");
    let v: serde_json::Value = serde_json::from_slice(&monitor_bag("tests/data/bags/odom_cmd.mcap", &["--resample", "linear", "--format", "json"]).stdout).unwrap();
    assert_eq!(v["time"]["method"], "linear");
}

#[test]
fn protobuf_and_json_channels_read_like_cdr() {
    // foxglove.mcap carries the samples of odom_cmd.mcap: /odom as protobuf,
    // /cmd_vel as JSON.
    let csv = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.csv", "--time", "time", "--signal", "--format", "csv"]);
    let map = "x=/odom.position.x,y=/odom.position.y,v=/cmd_vel.linear.x";
    let out = stlc(&["monitor", SPEC, "tests/data/bags/foxglove.mcap", "--map", map, "--signal", "--format", "csv"]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), text(&csv.stdout));
    // Repeated fields, sint32 and a Timestamp read as seconds.
    let out = stlc(&["monitor", SPEC, "tests/data/bags/foxglove.mcap", "--map", "x=/odom.covariance[-1],y=/odom.mode,v=/cmd_vel.angular.z", "--format", "json"]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    let out = stlc(&["monitor", SPEC, "tests/data/bags/foxglove.mcap", "--map", "x=/odom.position.x,y=/odom.timestamp,v=/cmd_vel.linear.x", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["verdict"], "violated", "y is the stamp, 1.7e9 s, not <= 3.1: {v}");
    // The worst step of the window is the last, t0 + 3.1 s: its stamp is 3 ms earlier.
    assert!((v["robustness"].as_f64().unwrap() - (3.1 - 1_700_000_003.097)).abs() < 1e-3, "{v}");
    // --time-source header: the protobuf messages' `timestamp` (3 ms before
    // their log times); the JSON commands have none and keep their log times.
    let stamped = stlc(&["monitor", SPEC, "tests/data/bags/foxglove.mcap", "--map", map, "--time-source", "header", "--format", "json"]);
    let cdr = monitor_bag("tests/data/bags/odom_cmd.mcap", &["--time-source", "header", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&stamped.stdout).unwrap();
    assert_eq!(v["time"]["streams"]["first_message"].as_f64(), Some(1_699_999_999.997), "{v}");
    assert_eq!(v["time"], serde_json::from_slice::<serde_json::Value>(&cdr.stdout).unwrap()["time"]);
    let err = text(&stlc(&["monitor", SPEC, "tests/data/bags/foxglove.mcap", "--map", "x=/odom.pose.x,y=/odom.position.y,v=/cmd_vel.linear.x"]).stderr);
    assert!(err.contains("has no field `pose`") && err.contains("timestamp, position, velocity, covariance, mode"), "{err}");
    let err = text(&stlc(&["monitor", SPEC, "tests/data/bags/foxglove.mcap", "--map", "x=/odom.position.x,y=/odom.position.y,v=/cmd_vel.speed"]).stderr);
    assert!(err.contains("E0501") && err.contains("no field `speed`") && err.contains("angular, linear"), "{err}");
}

#[test]
fn a_db3_row_longer_than_a_page_is_read_from_its_overflow_pages() {
    // /scan's 2000 ranges (8 KB) span three 4 KiB pages.
    let csv = stlc(&["monitor", SPEC, "tests/data/bags/scan.csv", "--time", "time", "--signal", "--format", "csv"]);
    assert_eq!(code(&csv), 0, "{}", text(&csv.stderr));
    let out = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd_db3", "--map", "x=/odom.pose.pose.position.x,y=/odom.pose.pose.position.y,v=/scan.ranges[-1]", "--signal", "--format", "csv"]);
    assert_eq!(code(&out), 0, "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), text(&csv.stdout));
}

#[test]
fn a_db3_without_message_definitions_says_so() {
    let o = monitor_bag("tests/data/bags/old_schema3.db3", &[]);
    assert_eq!(code(&o), 2);
    let err = text(&o.stderr);
    assert!(err.contains("E0501") && err.contains("schema version 3") && err.contains("no message definitions") && err.contains("/odom"), "{err}");
    // A .db3 whose write-ahead log was never folded in.
    let dir = scratch("wal");
    let db = dir.join("run.db3");
    std::fs::copy(super::common::root().join("tests/data/bags/odom_cmd_db3/odom_cmd_db3.db3"), &db).unwrap();
    std::fs::write(dir.join("run.db3-wal"), b"frames").unwrap();
    let err = text(&monitor_bag(db.to_str().unwrap(), &[]).stderr);
    assert!(err.contains("was not closed") && err.contains("wal_checkpoint"), "{err}");
}

#[test]
fn a_gap_in_one_topic_is_reported_with_the_topic() {
    // odom_cmd_gap.mcap: the commands pause from t0 + 1.005 s to t0 + 2.505 s
    // (15 steps, more than --max-gap 10); odometry goes on.
    let o = monitor_bag("tests/data/bags/odom_cmd_gap.mcap", &["--format", "json"]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let gap = &v["time"]["gap"];
    assert_eq!((gap["topic"].as_str(), gap["from"].as_f64(), gap["to"].as_f64()), (Some("/cmd_vel"), Some(1_700_000_001.005), Some(1_700_000_002.505)), "{v}");
    // Monitored up to the last command before the gap: steps 0.1 … 1.0 s.
    assert_eq!(v["samples"], 10, "{v}");
    assert_eq!(v["verdict"], "undecided");
    let o = monitor_bag("tests/data/bags/odom_cmd_gap.mcap", &[]);
    assert!(text(&o.stdout).contains("steps in topic /cmd_vel between"), "{}", text(&o.stdout));
    // A gap before every topic has had a message: no samples, and still the gap.
    let o = monitor_bag("tests/data/bags/odom_cmd.mcap", &["--max-gap", "0.5", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((v["samples"].as_u64(), v["time"]["gap"]["topic"].as_str()), (Some(0), Some("/cmd_vel")), "{v}");
}

#[test]
fn bags_in_a_fleet() {
    let dir = scratch("bag-fleet");
    for f in ["odom_cmd.mcap", "odom_cmd_lz4.mcap", "old_schema3.db3"] {
        std::fs::copy(super::common::root().join("tests/data/bags").join(f), dir.join(f)).unwrap();
    }
    // A rosbag2 directory is one log, not two files.
    let split = dir.join("run_split");
    std::fs::create_dir_all(&split).unwrap();
    for f in ["metadata.yaml", "odom_cmd_split_0.mcap", "odom_cmd_split_1.mcap"] {
        std::fs::copy(super::common::root().join("tests/data/bags/odom_cmd_split").join(f), split.join(f)).unwrap();
    }
    let o = stlc(&["monitor", SPEC, dir.to_str().unwrap(), "--map", MAP, "--jobs", "2", "--format", "json"]);
    assert_eq!(code(&o), 2, "an unreadable log: {}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let logs = v["logs"].as_array().unwrap();
    assert_eq!(logs.len(), 4, "{v}");
    let verdict = |name: &str| logs.iter().find(|l| l["log"].as_str().unwrap().ends_with(name)).map(|l| l["status"].clone()).unwrap();
    assert_eq!(verdict("odom_cmd.mcap"), "satisfied");
    assert_eq!(verdict("odom_cmd_lz4.mcap"), "satisfied");
    assert_eq!(verdict("run_split"), "satisfied");
    assert_eq!(verdict("old_schema3.db3"), "unreadable");
    // A glob takes rosbag2 directories too.
    let pattern = format!("{}/run_*", dir.to_str().unwrap());
    let o = stlc(&["monitor", SPEC, &pattern, "--map", MAP, "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((code(&o), v["summary"]["satisfied"].as_u64()), (0, Some(1)), "{v}");
}

#[test]
fn header_stamps_and_array_elements() {
    // The stamps are 3 ms before the log times: the grid starts 3 ms earlier.
    let log = monitor_bag("tests/data/bags/odom_cmd.mcap", &["--format", "json"]);
    let header = monitor_bag("tests/data/bags/odom_cmd.mcap", &["--format", "json", "--time-source", "header"]);
    assert_eq!(code(&header), 0, "{}", text(&header.stderr));
    let t0 = |o: &std::process::Output| serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["time"]["t0"].as_f64().unwrap();
    // /cmd_vel has no header: its messages keep their log time; the first row
    // is the first /odom message after both topics have one.
    assert!((t0(&log) - t0(&header)).abs() < 0.01, "{} {}", t0(&log), t0(&header));
    // covariance[-1] is 35 in every odometry message (0..36), [0] is 0.
    let last = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.mcap", "--map", "x=/odom.pose.covariance[-1],y=/odom.pose.covariance[0],v=/cmd_vel.linear.x", "--format", "json"]);
    assert_eq!(code(&last), 0, "{}", text(&last.stderr));
    let v: serde_json::Value = serde_json::from_slice(&last.stdout).unwrap();
    assert_eq!(v["verdict"], "satisfied", "{v}");
}

#[test]
fn unknown_topics_and_fields_say_what_there_is() {
    let o = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.mcap", "--map", "x=/odometry.pose.pose.position.x,y=/odom.pose.pose.position.y,v=/cmd_vel.linear.x"]);
    assert_eq!(code(&o), 2);
    let err = text(&o.stderr);
    assert!(err.contains("E0501") && err.contains("no topic `/odometry`") && err.contains("/odom") && err.contains("/cmd_vel"), "{err}");
    let o = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.mcap", "--map", "x=/odom.pose.position.x,y=/odom.pose.pose.position.y,v=/cmd_vel.linear.x"]);
    let err = text(&o.stderr);
    assert!(err.contains("has no field `position`") && err.contains("pose, covariance"), "{err}");
    let o = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.mcap", "--map", "x=/odom.child_frame_id,y=/odom.pose.pose.position.y,v=/cmd_vel.linear.x"]);
    assert!(text(&o.stderr).contains("is a string, not a number"), "{}", text(&o.stderr));
    let o = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.mcap"]);
    assert!(text(&o.stderr).contains("is not a message path"), "{}", text(&o.stderr));
}

#[test]
fn truncated_and_corrupt_bags_are_errors_not_panics() {
    let bytes = std::fs::read(super::common::root().join("tests/data/bags/odom_cmd.mcap")).unwrap();
    let dir = scratch("bags");
    for (name, data) in [
        ("truncated.mcap", bytes[..bytes.len() / 2].to_vec()),
        ("header-only.mcap", bytes[..12].to_vec()),
        ("corrupt.mcap", {
            let mut b = bytes.clone();
            // A byte inside the first chunk's compressed records.
            b[200] ^= 0x5a;
            b
        }),
        ("not-mcap.mcap", b"hello".to_vec()),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, &data).unwrap();
        let o = monitor_bag(path.to_str().unwrap(), &[]);
        assert_eq!(code(&o), 2, "{name}: {}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(err.contains("E0501") && !err.contains("panicked"), "{name}: {err}");
    }
}

#[test]
fn inspect_lists_topics_counts_rates_and_field_paths() {
    let o = stlc(&["inspect", "tests/data/bags/odom_cmd_lz4.mcap", "--format", "json"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let topics = v["topics"].as_array().unwrap();
    let odom = topics.iter().find(|t| t["topic"] == "/odom").unwrap();
    let cmd = topics.iter().find(|t| t["topic"] == "/cmd_vel").unwrap();
    // make_bags.py writes 200 odometry messages at 50 Hz and 40 commands at 10 Hz.
    assert_eq!((odom["messages"].as_u64(), cmd["messages"].as_u64()), (Some(200), Some(40)));
    assert!((odom["rate"].as_f64().unwrap() - 50.0).abs() < 1e-6 && (cmd["rate"].as_f64().unwrap() - 10.0).abs() < 1e-6);
    assert_eq!(odom["message_type"], "nav_msgs/msg/Odometry");
    let fields: Vec<&str> = odom["fields"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert!(fields.contains(&"pose.pose.position.x") && fields.contains(&"pose.covariance[i]") && !fields.iter().any(|f| f.contains("frame_id")));
    // The text listing writes them as --map paths.
    let text_listing = text(&stlc(&["inspect", "tests/data/bags/odom_cmd_lz4.mcap"]).stdout);
    assert!(text_listing.contains("/odom.pose.pose.position.x") && text_listing.contains("/cmd_vel.angular.z"), "{text_listing}");
    let o = stlc(&["inspect", "tests/data/bags/drive.stl"]);
    assert_eq!(code(&o), 2, "not a log");
    // A rosbag2 directory of .db3, a split one, protobuf and JSON channels.
    let topics = |bag: &str| {
        let o = stlc(&["inspect", bag, "--format", "json"]);
        assert_eq!(code(&o), 0, "{bag}: {}", text(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["topics"].as_array().unwrap().clone()
    };
    let db3 = topics("tests/data/bags/odom_cmd_db3");
    let scan = db3.iter().find(|t| t["topic"] == "/scan").unwrap();
    assert_eq!((scan["messages"].as_u64(), scan["message_type"].as_str()), (Some(20), Some("sensor_msgs/msg/LaserScan")));
    assert!(scan["fields"].as_array().unwrap().iter().any(|f| f == "ranges[i]"));
    let split = topics("tests/data/bags/odom_cmd_split");
    assert_eq!(split.len(), 2, "one entry per topic across the files");
    assert_eq!(split.iter().find(|t| t["topic"] == "/odom").unwrap()["messages"].as_u64(), Some(200));
    let fox = topics("tests/data/bags/foxglove.mcap");
    let odom = fox.iter().find(|t| t["topic"] == "/odom").unwrap();
    assert_eq!((odom["encoding"].as_str(), odom["schema_encoding"].as_str()), (Some("protobuf"), Some("protobuf")));
    let fields: Vec<&str> = odom["fields"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert_eq!(fields, ["timestamp", "position.x", "position.y", "position.z", "velocity.x", "velocity.y", "velocity.z", "covariance[i]", "mode"]);
    let cmd = fox.iter().find(|t| t["topic"] == "/cmd_vel").unwrap();
    assert_eq!(cmd["fields"].as_array().unwrap().len(), 6, "{cmd}");
    let old = topics("tests/data/bags/old_schema3.db3");
    assert!(old[0]["note"].as_str().unwrap().contains("schema version 3"), "{old:?}");
}

#[test]
fn inspect_lists_the_columns_of_any_other_log() {
    let json = |args: &[&str]| {
        let o = stlc(args);
        assert_eq!(code(&o), 0, "{args:?}: {}", text(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let v = json(&["inspect", "tests/data/bags/scan.csv", "--format", "json"]);
    assert_eq!((v["format"].as_str(), v["rows"].as_u64()), (Some("csv"), Some(38)), "scan.csv: a header and 38 rows");
    let names: Vec<&str> = v["columns"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["time", "x", "y", "v"]);
    // Parquet: leaf paths with their types; a decimal and a float16 are numbers.
    let v = json(&["inspect", "tests/data/logs/columnar/types-int-decimals.parquet", "--format", "json"]);
    assert_eq!(v["rows"], 40);
    let col = |v: &serde_json::Value, name: &str| v["columns"].as_array().unwrap().iter().find(|c| c["name"] == name).cloned().unwrap();
    assert_eq!(col(&v, "d38")["numeric"], true);
    assert_eq!(col(&v, "f16")["kind"], "FIXED_LEN_BYTE_ARRAY (FLOAT16)");
    let v = json(&["inspect", "tests/data/logs/columnar/null-parent.arrow", "--format", "json"]);
    assert_eq!((v["rows"].as_u64(), col(&v, "pose.x")["kind"].as_str()), (Some(3), Some("Float64")));
    // JSON Lines: nested paths; a field that is text in one row is not numeric.
    let dir = scratch("inspect-jsonl");
    let log = dir.join("run.jsonl");
    std::fs::write(&log, "{\"t\": 0, \"pose\": {\"x\": 1.5, \"frame\": \"map\"}, \"ok\": true}\n{\"t\": 1, \"pose\": {\"x\": 2, \"frame\": \"map\"}, \"ok\": \"yes\"}\n").unwrap();
    let v = json(&["inspect", log.to_str().unwrap(), "--format", "json"]);
    assert_eq!(v["rows"], 2);
    assert_eq!((col(&v, "pose.x")["numeric"].as_bool(), col(&v, "pose.frame")["numeric"].as_bool(), col(&v, "ok")["numeric"].as_bool()), (Some(true), Some(false), Some(false)));
    let t = text(&stlc(&["inspect", log.to_str().unwrap()]).stdout);
    assert!(t.contains("jsonl log, 2 rows") && t.contains("  pose.x  number") && t.contains("not numeric:"), "{t}");
}
