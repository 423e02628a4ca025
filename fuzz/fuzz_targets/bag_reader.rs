//! Any bytes as a ROS 2 bag, as MCAP (chunks, zstd and lz4, CRCs, ros2msg,
//! protobuf and JSON schemas, CDR) and as a rosbag2 `.db3` (SQLite pages,
//! overflow chains, records): the fields of the tests' odometry and velocity
//! topics, array elements included, put on a grid topic by topic: rows or an
//! E0501/E0502, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use stlc::diagnostics::codes;
use stlc::logs::bag::{read_bag, streams, BagFile, Storage, TimeSource};
use stlc::logs::Input;
use stlc::logs::Fields;
use stlc::monitor::align::{Aligner, Grid, Method};

fuzz_target!(|data: &[u8]| {
    let fields = Fields { states: vec!["/odom.pose.pose.position.x".into(), "/odom.pose.covariance[-1]".into(), "/cmd_vel.linear.x".into()], time: None };
    for storage in [Storage::Mcap, Storage::Sqlite] {
        for (time, method) in [(TimeSource::Log, Method::Hold), (TimeSource::Header, Method::Linear)] {
            let files = [BagFile::new("fuzz", storage)];
            let definitions = Default::default();
            let topics = streams(&fields).unwrap();
            let mut aligner = Aligner::new(Grid::new(0.1, method, 10.0).unwrap(), 3, &topics);
            let mut failed = None;
            let mut open = |_: &str| Ok(Box::new(std::io::Cursor::new(data.to_vec())) as Box<dyn Input>);
            let result = read_bag(&files, &mut open, &fields, time, &definitions, &mut |sample| {
                assert!(sample.values.len() == topics[sample.stream].states.len() && sample.values.iter().all(|v| v.is_finite()));
                match aligner.push(sample, &mut |_, _, x| assert!(x.len() == 3 && x.iter().all(|v| v.is_finite()))) {
                    Ok(flow) => flow,
                    Err(e) => {
                        failed = Some(e);
                        std::ops::ControlFlow::Break(())
                    }
                }
            });
            for e in result.err().into_iter().chain(failed) {
                assert!([codes::BAD_TRACE, codes::BAD_TIME].contains(&e.diagnostic.code), "{:?}", e.diagnostic);
            }
        }
    }
});
