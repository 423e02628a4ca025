//! Any bytes as a ROS 2 bag, as MCAP (chunks, zstd and lz4, CRCs, ros2msg,
//! protobuf and JSON schemas, CDR) and as a rosbag2 `.db3` (SQLite pages,
//! overflow chains, records): the fields of the tests' odometry and velocity
//! topics, array elements included, put on a grid topic by topic: rows or an
//! E0501, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use stlc::diagnostics::codes;
use stlc::monitor::bag::{read_bag, BagFile, BagOptions, Input, Storage, TimeSource};
use stlc::monitor::resample::{Grid, Method};
use stlc::monitor::source::Fields;

fuzz_target!(|data: &[u8]| {
    let fields = Fields { states: vec!["/odom.pose.pose.position.x".into(), "/odom.pose.covariance[-1]".into(), "/cmd_vel.linear.x".into()], time: None };
    for storage in [Storage::Mcap, Storage::Sqlite] {
        for (time, method) in [(TimeSource::Log, Method::Hold), (TimeSource::Header, Method::Linear)] {
            let files = [BagFile::new("fuzz", storage)];
            let options = BagOptions { time, grid: Grid::new(0.1, method, 10.0).unwrap(), definitions: Default::default() };
            let mut open = |_: &str| Ok(Box::new(std::io::Cursor::new(data.to_vec())) as Box<dyn Input>);
            let result = read_bag(&files, &mut open, &fields, &options, &mut |row| {
                assert!(row.values.len() == 3 && row.values.iter().all(|v| v.is_finite()));
                assert!(row.time.is_some());
                std::ops::ControlFlow::Continue(())
            });
            if let Err(e) = result {
                assert_eq!(e.diagnostic.code, codes::BAD_TRACE, "{:?}", e.diagnostic);
            }
        }
    }
});
