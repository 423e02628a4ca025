//! ROS 2 bags (MCAP) through `stlc monitor`: the bags of tests/data/bags/,
//! written by rosbags' and mcap-ros2-support's serialisers
//! (tests/data/bags/make_bags.py), against the same samples decoded by rosbags
//! and written as CSV: equal reports and signals byte for byte. Corrupt and
//! truncated bags, unknown topics and fields are errors that say where.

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
        v
    };
    let csv_report = report(&stlc(&["monitor", SPEC, "tests/data/bags/odom_cmd.csv", "--time", "time", "--format", "json"]));
    for bag in ["tests/data/bags/odom_cmd.mcap", "tests/data/bags/odom_cmd_lz4.mcap", "tests/data/bags/odom_cmd_be.mcap"] {
        let out = monitor_bag(bag, &["--signal", "--format", "csv"]);
        assert_eq!(code(&out), 0, "{bag}: {}", text(&out.stderr));
        assert_eq!(text(&out.stdout), text(&csv.stdout), "{bag}: the signal byte for byte");
        assert_eq!(report(&monitor_bag(bag, &["--format", "json"])), csv_report, "{bag}");
    }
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
    let o = stlc(&["inspect", "tests/data/bags/odom_cmd.csv"]);
    assert_eq!(code(&o), 2);
}
