//! Any bytes as an MCAP bag of ROS 2 messages (chunks, zstd and lz4, CRCs,
//! ros2msg schemas, CDR), the fields of the tests' odometry and velocity
//! topics, array elements included: rows or an E0501, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use stlc::diagnostics::codes;
use stlc::monitor::bag::{read_mcap, TimeSource};
use stlc::monitor::source::Fields;

fuzz_target!(|data: &[u8]| {
    let fields = Fields {
        states: vec!["/odom.pose.pose.position.x".into(), "/odom.pose.covariance[-1]".into(), "/cmd_vel.linear.x".into()],
        time: None,
    };
    for time in [TimeSource::Log, TimeSource::Header] {
        let result = read_mcap(data, &fields, time, &mut |row| {
            assert!(row.values.len() == 3 && row.values.iter().all(|v| v.is_finite()));
            assert!(row.time.is_some());
            std::ops::ControlFlow::Continue(())
        });
        if let Err(e) = result {
            assert_eq!(e.diagnostic.code, codes::BAD_TRACE, "{:?}", e.diagnostic);
        }
    }
});
