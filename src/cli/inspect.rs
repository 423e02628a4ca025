//! `stlc inspect LOG [--format text|json]`: what a bag holds, so that a user
//! can write `--map` without another tool.

use super::context::{Context, Exit, EXIT_OK};
use super::io;
use stlc::diagnostics::{codes, Diagnostic};
use stlc::monitor::source::Format;

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum InspectFormat {
    Text,
    Json,
}

pub fn run(ctx: &Context, path: &str, format: InspectFormat) -> Exit {
    let fail = |d: Diagnostic| ctx.fail(&[d], None);
    if Format::of_path(path) != Some(Format::Bag) && !io::is_rosbag2_dir(path) {
        return Err(fail(
            Diagnostic::unlocated(codes::USAGE, format!("`{path}`: stlc inspect reads ROS 2 bags (.mcap, .db3, rosbag2 directories)")).help("CSV, JSON Lines, Parquet and Arrow logs name their columns themselves"),
        ));
    }
    let files = io::bag_files(path).map_err(fail)?;
    let topics = stlc::monitor::bag::inspect(&files, &mut io::open_bag_file).map_err(|e| fail(e.diagnostic))?;
    let name = io::report_path(path);
    let text = match format {
        InspectFormat::Text => stlc::emit::inspect::text(&name, &topics),
        InspectFormat::Json => stlc::emit::inspect::json(&name, &topics),
    };
    io::print(&text).map_err(fail)?;
    Ok(EXIT_OK)
}
