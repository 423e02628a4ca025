//! `stlc compile FILE… [--out-dir DIR] [--spec NAME]`: every artifact of every
//! spec into a build directory with a manifest; `--emit KIND` writes one artifact
//! of one spec (standard output or `-o`).

use std::path::{Path, PathBuf};

use stlc::diagnostics::{codes, Diagnostic};
use stlc::emit::build::{self, SpecBuild, SplitSource};
use stlc::synth::{self, MilpOf};

use super::args;
use super::context::{Exit, Context, EXIT_ERROR, EXIT_OK};
use super::io;
use super::synth::{objective, SolveArgs};

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum CompileEmit {
    /// The MILP (monolithic, or `--segment Z`) as CPLEX LP.
    Lp,
    /// The same MILP as (free) MPS.
    Mps,
    /// A dependency-free Rust module with a streaming monitor.
    MonitorRust,
    /// A C99 header/source pair (`-o BASE` writes BASE.h and BASE.c).
    MonitorC,
    /// The complete split as JSON.
    SplitJson,
    /// The complete split as `.stl` text.
    SplitStl,
    /// The check summary as JSON.
    SummaryJson,
}

#[derive(clap::Args)]
pub struct CompileArgs {
    /// `.stl` files.
    #[arg(required = true)]
    pub files: Vec<String>,
    /// Write only this artifact, of one spec of one file, to standard output or `-o`.
    #[arg(long, value_enum)]
    pub emit: Option<CompileEmit>,
    /// With `--emit`: the output file (`-` for standard output).
    #[arg(short, long)]
    pub out: Option<String>,
    /// Root of the build directories: each FILE is built into DIR/<file stem>/.
    #[arg(long, default_value = "build", value_name = "DIR")]
    pub out_dir: String,
    /// With `--emit lp|mps`: the MILP of this segment of the complete split (1-based).
    #[arg(long)]
    pub segment: Option<usize>,
    /// With `--segment`: its start state, comma-separated (default: the model's `init`).
    #[arg(long, allow_hyphen_values = true, value_name = "X,…")]
    pub start: Option<String>,
    #[command(flatten)]
    pub solve: SolveArgs,
}

pub fn run(ctx: &Context, a: &CompileArgs) -> Exit {
    match a.emit {
        Some(kind) => match a.files.as_slice() {
            [file] => emit_one(ctx, a, file, kind),
            _ => Err(ctx.fail(&[Diagnostic::unlocated(codes::USAGE, format!("--emit writes one artifact of one file; {} files given", a.files.len())).help("drop --emit to build every artifact of every file")], None)),
        },
        None => build_all(ctx, a),
    }
}

/// The split a fragment spec is built with, and where it came from; `None`
/// outside the fragment.
fn split_of(ctx: &Context, loaded: &io::Loaded, spec: &stlc::check::Spec, a: &CompileArgs) -> Result<Option<(stlc::check::SplitPlan, SplitSource)>, u8> {
    let Ok(fragment) = spec.fragment("compile") else { return Ok(None) };
    let planned = args::split_plan(ctx, loaded, &fragment, &a.solve.kappa, &a.solve.tau, args::Missing::Choose)?;
    let source = SplitSource::of(&planned, a.solve.kappa.is_some() || a.solve.tau.is_some());
    Ok(Some((planned.plan, source)))
}

/// The build directory of `path`: DIR/<file stem>.
fn build_dir(root: &str, path: &str) -> PathBuf {
    let stem = if path == "-" { "stdin".to_string() } else { Path::new(path).file_stem().map_or("spec".into(), |s| s.to_string_lossy().into_owned()) };
    Path::new(root).join(stem)
}

fn build_all(ctx: &Context, a: &CompileArgs) -> Exit {
    // Everything is checked and built in memory first: a file with errors means
    // nothing is written.
    let mut loaded = Vec::new();
    let mut dirs: Vec<PathBuf> = Vec::new();
    for path in &a.files {
        let dir = build_dir(&a.out_dir, path);
        if dirs.contains(&dir) {
            return Err(ctx.fail(&[Diagnostic::unlocated(codes::USAGE, format!("two inputs would both be built into `{}`", dir.display())).help("compile files with the same name in separate runs, with different --out-dir")], None));
        }
        dirs.push(dir);
        loaded.push(io::load(ctx, path)?);
    }
    let mut outputs: Vec<(PathBuf, Vec<build::Artifact>)> = Vec::new();
    for (l, dir) in loaded.iter().zip(&dirs) {
        let specs: Vec<&stlc::check::Spec> = match &a.solve.spec {
            Some(_) => vec![l.spec(ctx, a.solve.spec.as_deref())?],
            None => l.program.specs.iter().collect(),
        };
        let mut builds = Vec::new();
        for spec in specs {
            builds.push(SpecBuild { spec, split: split_of(ctx, l, spec, a)? });
        }
        let (mut artifacts, skipped) = build::artifacts(&l.file, &l.program, &l.name, &builds, objective(&a.solve), &ctx.limits);
        ctx.report(&skipped, Some(&l.source()));
        let manifest = build::manifest(&build::Input { path: &l.name, bytes: &l.bytes }, &artifacts);
        artifacts.push(build::Artifact { path: "manifest.json".into(), kind: "manifest", spec: String::new(), text: manifest });
        outputs.push((dir.clone(), artifacts));
    }
    let mut status = EXIT_OK;
    for (dir, artifacts) in &outputs {
        match write_build(dir, artifacts) {
            Ok(lines) => {
                if let Err(d) = io::print(&lines) {
                    status = status.max(ctx.fail(&[d], None));
                }
            }
            Err(d) => status = status.max(ctx.fail(&[d], None)),
        }
    }
    Ok(status)
}

/// Write a build directory: files whose content is unchanged are left alone (a
/// build tool sees them untouched), the rest are replaced atomically together;
/// artifacts the previous manifest listed and this build does not make are
/// removed. Returns one line per artifact.
fn write_build(dir: &Path, artifacts: &[build::Artifact]) -> Result<String, Diagnostic> {
    let paths: Vec<PathBuf> = artifacts.iter().map(|a| dir.join(&a.path)).collect();
    for p in &paths {
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Diagnostic::unlocated(codes::IO, format!("cannot create `{}`: {e}", parent.display())))?;
        }
    }
    let old_manifest = std::fs::read_to_string(dir.join("manifest.json")).ok();
    let mut lines = String::new();
    let mut changed: Vec<(String, &str)> = Vec::new();
    for (a, p) in artifacts.iter().zip(&paths) {
        let shown = p.display().to_string();
        let same = std::fs::read(p).is_ok_and(|old| old == a.text.as_bytes());
        lines.push_str(&format!("{:<9} {shown} ({})\n", if same { "unchanged" } else { "wrote" }, a.kind));
        if !same {
            changed.push((shown, &a.text));
        }
    }
    let pairs: Vec<(&str, &str)> = changed.iter().map(|(p, t)| (p.as_str(), *t)).collect();
    io::write_files(&pairs)?;
    // Stale artifacts of an earlier build: only paths that manifest listed.
    if let Some(old) = old_manifest.and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok()) {
        let listed = old["artifacts"].as_array().cloned().unwrap_or_default();
        for entry in listed {
            let Some(rel) = entry["path"].as_str() else { continue };
            let safe = Path::new(rel).components().all(|c| matches!(c, std::path::Component::Normal(_)));
            if safe && !artifacts.iter().any(|a| a.path == rel) && std::fs::remove_file(dir.join(rel)).is_ok() {
                lines.push_str(&format!("{:<9} {}\n", "removed", dir.join(rel).display()));
            }
        }
    }
    Ok(lines)
}

fn emit_one(ctx: &Context, a: &CompileArgs, path: &str, kind: CompileEmit) -> Exit {
    let loaded = io::load(ctx, path)?;
    let program = &loaded.program;
    let spec = loaded.spec(ctx, a.solve.spec.as_deref())?;
    let sys = program.model_of(spec);
    let text = match kind {
        CompileEmit::MonitorRust => {
            if let Err(d) = stlc::monitor::check_limits(spec, sys.states.len(), &ctx.limits) {
                return Err(loaded.fail(ctx, &[d]));
            }
            stlc::emit::monitor_code::rust(&spec.formula, &spec.name, &sys.states)
        }
        CompileEmit::MonitorC => {
            let Some(base) = &a.out else {
                return Err(ctx.fail(&[Diagnostic::unlocated(codes::USAGE, "--emit monitor-c writes two files").help("give their base name with -o BASE (writes BASE.h and BASE.c)")], None));
            };
            if let Err(d) = stlc::monitor::check_limits(spec, sys.states.len(), &ctx.limits) {
                return Err(loaded.fail(ctx, &[d]));
            }
            let (header, source) = (format!("{base}.h"), format!("{base}.c"));
            let header_name = Path::new(&header).file_name().map_or(header.clone(), |n| n.to_string_lossy().into_owned());
            let (h, c) = stlc::emit::monitor_code::c(&spec.formula, &spec.name, &sys.states, &build::c_prefix(&spec.name), &header_name);
            // Both files or neither: a header without its source is worse than none.
            return match io::write_files(&[(&header, &h), (&source, &c)]) {
                Ok(()) => Ok(EXIT_OK),
                Err(d) => Err(ctx.fail(&[d], None)),
            };
        }
        CompileEmit::SummaryJson | CompileEmit::SplitJson | CompileEmit::SplitStl => {
            let split = split_of(ctx, &loaded, spec, a)?;
            if kind == CompileEmit::SummaryJson {
                build::summary_json(program, spec, split.as_ref())
            } else {
                let fragment = args::fragment(ctx, &loaded, spec, "splitting")?;
                // A spec in the fragment always has a split (declared, flags or automatic).
                let Some((plan, _)) = split else { return Err(EXIT_ERROR) };
                let split = stlc::lower::complete(&fragment, &plan);
                if kind == CompileEmit::SplitJson {
                    stlc::emit::split::json(&stlc::emit::split::document(program, spec, &split))
                } else {
                    stlc::emit::split::text(&loaded.file, program, spec, &split, &loaded.name)
                }
            }
        }
        CompileEmit::Lp | CompileEmit::Mps => milp_text(ctx, &loaded, spec, a, kind)?,
    };
    match io::write_output(a.out.as_deref(), &text) {
        Ok(()) => Ok(EXIT_OK),
        Err(d) => Err(ctx.fail(&[d], None)),
    }
}

fn milp_text(ctx: &Context, loaded: &io::Loaded, spec: &stlc::check::Spec, a: &CompileArgs, kind: CompileEmit) -> Result<String, u8> {
    let plant = loaded.program.model_of(spec).plant().map_err(|d| loaded.fail(ctx, &[d]))?;
    let start = args::optional_list("--start", &a.start).map_err(|d| ctx.fail(&[d], None))?;
    let planned;
    let which = match a.segment {
        None => MilpOf::Monolithic,
        Some(number) => {
            let fragment = args::fragment(ctx, loaded, spec, "a segment's MILP")?;
            let plan = args::split_plan(ctx, loaded, &fragment, &a.solve.kappa, &a.solve.tau, args::Missing::Choose)?.plan;
            planned = stlc::lower::complete(&fragment, &plan);
            MilpOf::Segment { split: &planned, number }
        }
    };
    let encoding = synth::milp_of(&plant, spec, which, start.as_deref(), objective(&a.solve), &ctx.limits).map_err(|e| match e {
        synth::MilpError::Refused(d) => loaded.fail(ctx, &[d]),
        e => ctx.fail(&[e.diagnostic(&plant, "--start", "--segment")], None),
    })?;
    let size = encoding.model.size();
    if !ctx.json {
        eprintln!("{} binaries, {} continuous variables, {} constraints", size.binaries, size.continuous, size.constraints);
    }
    Ok(match kind {
        CompileEmit::Mps => stlc::milp::write::mps(&encoding.model),
        _ => stlc::milp::write::lp(&encoding.model),
    })
}
