//! `stlc inspect LOG [--format text|json]`: what a bag (or any log) holds,
//! so that a user can write `--map` without another tool.

use super::context::{Context, Exit, EXIT_OK};
use super::io::{self, Disk};
use stlc::diagnostics::{codes, Diagnostic};
use stlc::logs::open::Contents;
use stlc::logs::{Format, Log};

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum InspectFormat {
    Text,
    Json,
}

#[derive(clap::Args)]
pub struct InspectArgs {
    /// The bag (`.mcap`, `.db3`, a rosbag2 directory) or any other log.
    pub log: String,
    #[arg(long, value_enum, default_value_t = InspectFormat::Text)]
    pub format: InspectFormat,
    /// Print these fields of every message or row, as stlc reads them. A bag:
    /// message paths, every message of their topics in the order read (CSV:
    /// topic, log time in ns, time, then one column per path; empty for another
    /// topic's paths). A Parquet or Arrow log: columns or struct paths, every
    /// row (CSV: row, the --time column in seconds if given, then the paths).
    #[arg(long, value_name = "PATH,…")]
    pub samples: Option<String>,
    /// For --samples of a Parquet or Arrow log: its time column (seconds, or a
    /// timestamp or duration of any unit), printed in seconds.
    #[arg(long, value_name = "COLUMN")]
    pub time: Option<String>,
    /// For --samples: each message's time is its log time or its `header.stamp`.
    #[arg(long, value_enum, default_value_t = super::args::TimeSourceArg::Log)]
    pub time_source: super::args::TimeSourceArg,
    #[command(flatten)]
    pub definitions: super::args::DefinitionArgs,
}

pub fn run(ctx: &Context, a: &InspectArgs) -> Exit {
    let path = a.log.as_str();
    let fail = |d: Diagnostic| ctx.fail(&[d], None);
    let name = io::report_path(path);
    // Inspecting needs the format told by the file, not CSV by default.
    if Format::of_path(path).is_none() && !stlc::logs::bag::is_rosbag2_dir(path, &Disk) {
        return Err(fail(Diagnostic::unlocated(codes::USAGE, format!("`{path}`: not a log stlc knows by its extension")).help("bags (.mcap, .db3, rosbag2 directories), .csv, .jsonl, .parquet, .arrow")));
    }
    let log = Log::open(path, None, &Disk).map_err(|e| fail(e.diagnostic))?;
    let definitions = a.definitions.definitions().map_err(fail)?;
    match (&a.samples, log.format) {
        (Some(paths), Format::Parquet | Format::Arrow) => return rows(ctx, &log, paths, a.time.clone()),
        (Some(paths), Format::Bag) => return samples(ctx, &log, paths, a.time_source.into(), &definitions),
        (Some(_), _) => return Err(fail(Diagnostic::unlocated(codes::USAGE, "--samples prints what a bag, Parquet or Arrow log holds: give one (.mcap, .db3, a rosbag2 directory, .parquet, .arrow)"))),
        (None, _) => {}
    }
    let text = match log.inspect(&definitions, &Disk).map_err(|e| fail(e.diagnostic))? {
        Contents::Log(info) => match a.format {
            InspectFormat::Text => stlc::emit::inspect::log_text(&name, &info),
            InspectFormat::Json => stlc::emit::inspect::log_json(&name, &info),
        },
        Contents::Bag { mut topics, cut } => {
            // What a note asks for, as this command line gives it.
            use stlc::logs::bag::{GIVE_DEFINITIONS, NAME_DISTRIBUTION};
            for note in topics.iter_mut().filter_map(|t| t.note.as_mut()) {
                *note = note.replace(GIVE_DEFINITIONS, &format!("{GIVE_DEFINITIONS} (--msg-path DIR)")).replace(NAME_DISTRIBUTION, &format!("{NAME_DISTRIBUTION} (--ros-distro)"));
            }
            if let Some(c) = &cut {
                ctx.warn(codes::RECORDING_CUT, &format!("`{name}` ends at byte {}, inside {}: its recorder stopped without closing it; what it holds up to there is listed", c.byte, c.what));
            }
            match a.format {
                InspectFormat::Text => stlc::emit::inspect::text(&name, &topics),
                InspectFormat::Json => stlc::emit::inspect::json(&name, &topics),
            }
        }
    };
    io::print(&text).map_err(fail)?;
    Ok(EXIT_OK)
}

/// `--samples` of a Parquet or Arrow log: its rows' values as CSV, streamed.
fn rows(ctx: &Context, log: &Log, paths: &str, time: Option<String>) -> Exit {
    use std::fmt::Write as _;
    use std::io::Write as _;
    let fail = |d: Diagnostic| ctx.fail(&[d], None);
    let states: Vec<String> = paths.split(',').map(|p| p.trim().to_string()).filter(|p| !p.is_empty()).collect();
    let mut line = format!("row,{}{}\n", time.as_ref().map_or(String::new(), |t| format!("{t},")), states.join(","));
    let fields = stlc::logs::Fields { states, time };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut broken = false;
    let mut sink = |row: stlc::logs::Sample<'_>| {
        let _ = write!(line, "{}", row.index);
        if let Some(t) = row.time {
            let _ = write!(line, ",{t}");
        }
        for v in row.values {
            let _ = write!(line, ",{v}");
        }
        line.push('\n');
        if line.len() > 1 << 16 {
            broken = out.write_all(line.as_bytes()).is_err();
            line.clear();
        }
        if broken {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    };
    let result = log.read(&fields, &stlc::logs::ReadOptions::default(), &Disk, &mut sink);
    result.map_err(|e| fail(e.diagnostic))?;
    let _ = out.write_all(line.as_bytes()).and_then(|()| out.flush());
    Ok(EXIT_OK)
}

/// `--samples`: every message of the paths' topics as CSV, streamed.
fn samples(ctx: &Context, log: &Log, paths: &str, time: stlc::logs::bag::TimeSource, definitions: &stlc::logs::bag::Definitions) -> Exit {
    use std::fmt::Write as _;
    use std::io::Write as _;
    let fail = |d: Diagnostic| ctx.fail(&[d], None);
    let paths: Vec<String> = paths.split(',').map(|p| p.trim().to_string()).filter(|p| !p.is_empty()).collect();
    // The columns of each topic's paths, in the order given.
    let mut columns: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, p) in paths.iter().enumerate() {
        let topic = stlc::logs::bag::topic_path(p).map_err(|e| fail(Diagnostic::unlocated(codes::USAGE, e)))?.topic;
        match columns.iter_mut().find(|(t, _)| *t == topic) {
            Some((_, cs)) => cs.push(i),
            None => columns.push((topic, vec![i])),
        }
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut line = format!("topic,log_time_ns,time,{}\n", paths.join(","));
    let mut cells = vec![String::new(); paths.len()];
    let mut broken = false;
    let result = log.bag_samples(&paths, time, definitions, &Disk, &mut |stream, t, ns, values| {
        let (topic, cs) = &columns[stream];
        cells.iter_mut().for_each(String::clear);
        for (c, v) in cs.iter().zip(values) {
            let _ = write!(cells[*c], "{v}");
        }
        let _ = writeln!(line, "{topic},{ns},{t},{}", cells.join(","));
        if line.len() > 1 << 16 {
            broken = out.write_all(line.as_bytes()).is_err();
            line.clear();
        }
        Ok(if broken { std::ops::ControlFlow::Break(()) } else { std::ops::ControlFlow::Continue(()) })
    });
    result.map_err(|e| fail(super::args::with_definitions_help(e.diagnostic)))?;
    let _ = out.write_all(line.as_bytes()).and_then(|()| out.flush());
    Ok(EXIT_OK)
}
