//! `stlc inspect LOG [--format text|json]`: what a bag (or any log) holds,
//! so that a user can write `--map` without another tool.

use super::context::{Context, Exit, EXIT_OK};
use super::io;
use stlc::diagnostics::{codes, Diagnostic};
use stlc::monitor::source::Format;

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum InspectFormat {
    Text,
    Json,
}

pub fn run(ctx: &Context, path: &str, f: InspectFormat) -> Exit {
    let fail = |d: Diagnostic| ctx.fail(&[d], None);
    let name = io::report_path(path);
    let format = if io::is_rosbag2_dir(path) { Some(Format::Bag) } else { Format::of_path(path) };
    let open = || std::fs::File::open(path).map_err(|e| fail(Diagnostic::unlocated(codes::IO, format!("cannot read `{path}`: {e}"))));
    let info = match format {
        Some(Format::Bag) => None,
        Some(Format::Csv) => Some(stlc::monitor::source::inspect_text(open()?, false)),
        Some(Format::Jsonl) => Some(stlc::monitor::source::inspect_text(open()?, true)),
        Some(Format::Parquet) => Some(stlc::monitor::columnar::parquet_columns(open()?)),
        Some(Format::Arrow) => Some(stlc::monitor::columnar::arrow_columns(open()?)),
        None => return Err(fail(Diagnostic::unlocated(codes::USAGE, format!("`{path}`: not a log stlc knows by its extension")).help("bags (.mcap, .db3, rosbag2 directories), .csv, .jsonl, .parquet, .arrow"))),
    };
    let text = match info {
        Some(info) => {
            let info = info.map_err(|e| fail(e.diagnostic))?;
            match f {
                InspectFormat::Text => stlc::emit::inspect::log_text(&name, &info),
                InspectFormat::Json => stlc::emit::inspect::log_json(&name, &info),
            }
        }
        None => {
            let files = io::bag_files(path).map_err(fail)?;
            let topics = stlc::monitor::bag::inspect(&files, &mut io::open_bag_file).map_err(|e| fail(e.diagnostic))?;
            match f {
                InspectFormat::Text => stlc::emit::inspect::text(&name, &topics),
                InspectFormat::Json => stlc::emit::inspect::json(&name, &topics),
            }
        }
    };
    io::print(&text).map_err(fail)?;
    Ok(EXIT_OK)
}
