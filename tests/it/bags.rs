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

/// `stlc inspect BAG --samples PATHS`, its CSV rows without the header.
fn samples(bag: &str, paths: &str, extra: &[&str]) -> (i32, Vec<String>, String) {
    let mut args = vec!["inspect", bag, "--samples", paths];
    args.extend_from_slice(extra);
    let o = stlc(&args);
    (code(&o), text(&o.stdout).lines().skip(1).map(str::to_string).collect(), text(&o.stderr))
}

#[test]
fn messages_stored_out_of_time_order_are_read_in_time_order() {
    // The same messages as odom_cmd.mcap: rows of a .db3 in topic blocks and
    // shuffled, MCAP chunks in topic blocks (overlapping, going back in time),
    // and a .db3 whose messages are all in its write-ahead log. rosbag2 reads
    // a .db3 by timestamp and id, the MCAP readers by log time.
    let csv = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.csv", "--time", "time", "--signal", "--format", "csv"]);
    assert_eq!(code(&csv), 0, "{}", text(&csv.stderr));
    for bag in ["tests/data/bags/odom_cmd_blocks", "tests/data/bags/odom_cmd_shuffled", "tests/data/bags/odom_cmd_noindex", "tests/data/bags/odom_cmd_unordered.mcap", "tests/data/bags/odom_cmd_wal"] {
        let out = monitor_bag(bag, &["--signal", "--format", "csv"]);
        assert_eq!(code(&out), 0, "{bag}: {}", text(&out.stderr));
        assert_eq!(text(&out.stdout), text(&csv.stdout), "{bag}: the signal byte for byte");
    }
    let (_, in_order, _) = samples("tests/data/bags/odom_cmd.mcap", "/odom.pose.pose.position.x,/cmd_vel.linear.x", &[]);
    for bag in ["tests/data/bags/odom_cmd_shuffled", "tests/data/bags/odom_cmd_noindex", "tests/data/bags/odom_cmd_unordered.mcap"] {
        let (c, rows, err) = samples(bag, "/odom.pose.pose.position.x,/cmd_vel.linear.x", &[]);
        assert_eq!(c, 0, "{err}");
        assert_eq!(rows, in_order, "{bag}: every message, in log-time order");
    }
    // The write-ahead log is read, never written: no -shm appears, nothing changes.
    let wal = super::common::root().join("tests/data/bags/odom_cmd_wal");
    let before: Vec<_> = std::fs::read_dir(&wal).unwrap().map(|e| e.unwrap().path()).collect();
    let (c, rows, _) = samples(wal.to_str().unwrap(), "/odom.pose.pose.position.x,/cmd_vel.linear.x", &[]);
    assert_eq!((c, rows.len()), (0, in_order.len()));
    assert_eq!(std::fs::read_dir(&wal).unwrap().count(), before.len());
}

#[test]
fn a_db3_without_message_definitions_reads_with_the_standard_ones() {
    // Schema version 3, no definitions: Odometry and Twist are alike in every
    // distribution before Iron, so the embedded ones read it.
    let csv = stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.csv", "--time", "time", "--signal", "--format", "csv"]);
    let o = monitor_bag("tests/data/bags/old_schema3.db3", &["--signal", "--format", "csv"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout), text(&csv.stdout));
    // Humble's .db3 names its distribution; joint_state_publisher's empty
    // velocity and effort (float64[] of length 0: no padding in Fast-CDR).
    let paths = "/joint_states.position[0],/joint_states.position[1],/marker.pose.position.x";
    let (c, rows, err) = samples("tests/data/bags/joints_humble", paths, &[]);
    assert_eq!(c, 0, "{err}");
    assert_eq!(rows.len(), 20);
    assert_eq!(rows[2], "/joint_states,1700000000100000000,1700000000.1,0.1,-0.5,");
    assert_eq!(rows[3], "/marker,1700000000101000000,1700000000.101,,,2");
    // Foxy's names none, and Marker differs between distributions: the error
    // says which and how to choose; naming Foxy reads it, naming Humble's
    // layout misreads no message silently (the message is too short for it).
    let (c, _, err) = samples("tests/data/bags/joints_foxy", paths, &[]);
    assert_eq!(c, 2);
    assert!(err.contains("`visualization_msgs/msg/Marker` is defined differently in dashing/eloquent, foxy/galactic and humble") && err.contains("--ros-distro"), "{err}");
    let (c, foxy, err) = samples("tests/data/bags/joints_foxy", paths, &["--ros-distro", "foxy"]);
    assert_eq!(c, 0, "{err}");
    assert_eq!(foxy, rows);
    let (c, _, err) = samples("tests/data/bags/joints_foxy", "/marker.pose.position.x", &["--ros-distro", "humble"]);
    assert_eq!(c, 2, "{err}");
    // JointState alone is the same everywhere: no distribution needed.
    let (c, _, err) = samples("tests/data/bags/joints_foxy", "/joint_states.position[0]", &[]);
    assert_eq!(c, 0, "{err}");
    // A type outside the standard packages: named, and read from the user's .msg files.
    let bag = "tests/data/bags/rosbag2/convert_a_sqlite3";
    let (c, _, err) = samples(bag, "b_basictypes.int32_value", &[]);
    assert_eq!(c, 2);
    assert!(err.contains("`test_msgs/msg/BasicTypes`") && err.contains("--msg-path"), "{err}");
    let (c, rows, err) = samples(bag, "b_basictypes.int32_value,b_basictypes.float64_value,a_empty.structure_needs_at_least_one_member", &["--msg-path", "tests/data/bags/rosbag2/msg"]);
    assert_eq!(c, 0, "{err}");
    assert_eq!(rows.len(), 150);
    assert!(rows.iter().filter(|r| r.starts_with("b_basictypes,")).all(|r| r.ends_with(",")), "{rows:?}");
}

#[test]
fn a_recording_cut_short_is_read_up_to_its_last_complete_chunk() {
    let full = super::common::root().join("tests/data/bags/odom_cmd.mcap");
    let bytes = std::fs::read(&full).unwrap();
    let dir = scratch("cut");
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let paths = "/odom.pose.pose.position.x,/cmd_vel.linear.x";
    let (_, all, _) = samples(full.to_str().unwrap(), paths, &[]);
    let (c, part, err) = samples(cut.to_str().unwrap(), paths, &[]);
    assert_eq!(c, 0, "{err}");
    assert!(!part.is_empty() && part.len() < all.len() && all.starts_with(&part), "the messages before the cut, as in the whole file");
    let o = stlc(&["inspect", cut.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert!(err.contains("W0501") && err.contains("ends at byte"), "{err}");
    let o = monitor_bag(cut.to_str().unwrap(), &[]);
    assert_ne!(code(&o), 2, "{}", text(&o.stderr));
    let report = text(&o.stdout);
    assert!(report.contains("warning: the recording") && report.contains("ends at byte") && report.contains("inside chunk"), "{report}");
    let v: serde_json::Value = serde_json::from_slice(&monitor_bag(cut.to_str().unwrap(), &["--format", "json"]).stdout).unwrap();
    assert!(v["time"]["cut"]["byte"].as_u64().unwrap() < bytes.len() as u64 / 2, "{v}");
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
    for f in ["odom_cmd.mcap", "odom_cmd_lz4.mcap"] {
        std::fs::copy(super::common::root().join("tests/data/bags").join(f), dir.join(f)).unwrap();
    }
    std::fs::write(dir.join("broken.db3"), b"SQLite format 3\0 and then nothing").unwrap();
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
    assert_eq!(verdict("broken.db3"), "unreadable");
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
    assert!(text(&o.stderr).contains("names the topic `x` but no field"), "{}", text(&o.stderr));
}

#[test]
fn truncated_and_corrupt_bags_are_errors_not_panics() {
    let bytes = std::fs::read(super::common::root().join("tests/data/bags/odom_cmd.mcap")).unwrap();
    let dir = scratch("bags");
    for (name, data) in [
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
        assert!(err.contains("E0501") && err.contains(name) && !err.contains("panicked"), "{name}: {err}");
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
    // No definitions in the file: the type from its topics table, the fields
    // from the standard packages' definitions.
    let old = topics("tests/data/bags/old_schema3.db3");
    assert_eq!(old[0]["message_type"], "nav_msgs/msg/Odometry", "{old:?}");
    assert!(old[0]["fields"].as_array().unwrap().iter().any(|f| f == "pose.pose.position.x"), "{old:?}");
    let foxy = topics("tests/data/bags/joints_foxy");
    assert!(foxy[1]["note"].as_str().unwrap().contains("schema version before 3") && foxy[1]["message_type"] == "visualization_msgs/msg/Marker", "{foxy:?}");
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

#[test]
fn bags_the_rosbag2_recorder_wrote_are_read() {
    // rosbag2's own test bags (tests/data/bags/rosbag2/README.md): every topic's
    // fields listed, every listed field read from every message (CI compares
    // the values with rosbags: tests/data/bags/against_rosbags.py).
    let msg = ["--msg-path", "tests/data/bags/rosbag2/msg"];
    let root = super::common::root().join("tests/data/bags/rosbag2");
    let mut bags: Vec<String> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().path()).filter(|p| p.join("metadata.yaml").is_file()).map(|p| p.to_string_lossy().into_owned()).collect();
    bags.extend(["only_topics.mcap", "only_services.mcap", "topics_and_services.mcap", "topics_and_services.db3"].map(|f| root.join("recorder_bags").join(f).to_string_lossy().into_owned()));
    bags.sort();
    assert!(bags.len() >= 10, "{bags:?}");
    for bag in &bags {
        let o = stlc(&["inspect", bag, "--format", "json", msg[0], msg[1]]);
        assert_eq!(code(&o), 0, "{bag}: {}", text(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for t in v["topics"].as_array().unwrap() {
            let topic = t["topic"].as_str().unwrap();
            let fields: Vec<String> = t["fields"].as_array().unwrap().iter().map(|f| f.as_str().unwrap().replace("[i]", "[-1]")).collect();
            // Only the fake rmw format of wrong_rmw_test has none.
            assert!(t["note"].is_null() || t["encoding"] == "wrong_format", "{bag} {topic}: {}", t["note"]);
            if fields.is_empty() || t["messages"] == 0 {
                continue;
            }
            // Service events hold a request or a response, not both: read the event info.
            let fields: Vec<&String> = fields.iter().filter(|f| !f.starts_with("request") && !f.starts_with("response") && !f.contains("[-1]")).collect();
            let paths: Vec<String> = fields.iter().map(|f| if topic.starts_with('/') { format!("{topic}.{f}") } else { format!("\"{topic}\".{f}") }).collect();
            if paths.is_empty() {
                continue;
            }
            let (c, rows, err) = samples(bag, &paths.join(","), &msg);
            assert_eq!(c, 0, "{bag} {topic}: {err}");
            assert_eq!(rows.len() as u64, t["messages"].as_u64().unwrap(), "{bag} {topic}");
        }
    }
    // The recorder's own /parameter_events (decoded by hand from its bytes:
    // one new parameter, `use_sim_time`, of type 1, bool): empty int64[] and
    // float64[] sequences take no padding.
    let bag = root.join("recorder_bags/only_topics.mcap");
    let (c, rows, err) = samples(bag.to_str().unwrap(), "/parameter_events.stamp.sec,/parameter_events.new_parameters[0].value.type,/parameter_events.new_parameters[0].value.bool_value", &[]);
    assert_eq!(c, 0, "{err}");
    assert!(rows[0].ends_with(",1697521620,1,0"), "{}", rows[0]);
}
