//! `stlc compile`'s build directory: every artifact of every spec of a file, and
//! a manifest with content hashes so that a build system can cache on them.
//!
//! Per spec `S`, paths relative to the build directory:
//! - `S/summary.json`: conjuncts, classes, complete intervals, L, the split used;
//! - in the fragment: `S/split.json` and `S/split.stl` (the complete split);
//! - in the fragment, with dynamics: `S/segment-Z.lp` for every segment (segment
//!   1 from the model's initial state, later ones from the box of states
//!   reachable at their start);
//! - with dynamics: `S/monolithic.lp` and `S/monolithic.mps`;
//! - `S/monitor.rs` and `S/monitor.h` + `S/monitor.c`: the streaming monitor.
//!
//! Everything is a function of the source text and the options, so a rebuild is
//! byte-identical. No I/O here: the CLI writes the files.

use serde::Serialize;
use serde_json::json;
use sha2::{Digest, Sha256};

use crate::check::{Class, Limits, Program, Spec, SplitPlan};
use crate::diagnostics::Diagnostic;
use crate::ir::print;
use crate::lower;
use crate::synth::{self, Method, Objective};
use crate::syntax::ast;

/// One file of the build.
#[derive(Debug, Clone)]
pub struct Artifact {
    /// Relative to the build directory, `/`-separated.
    pub path: String,
    /// What it is: `summary`, `split-json`, `split-stl`, `segment-lp`,
    /// `monolithic-lp`, `monolithic-mps`, `monitor-rust`, `monitor-c-header`,
    /// `monitor-c-source`.
    pub kind: &'static str,
    /// The spec it belongs to.
    pub spec: String,
    /// Its content.
    pub text: String,
}

/// Where a spec's split came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitSource {
    /// The file's `split` declaration.
    Declared,
    /// `--kappa`/`--tau` on the command line.
    Flags,
    /// Chosen by `synth::autosplit`.
    Automatic,
}

impl SplitSource {
    /// Where `planned` came from: chosen automatically, else from split
    /// points the caller gave (`given`: flags, keyword arguments), else the
    /// file's declaration.
    pub fn of(planned: &crate::synth::autosplit::Planned, given: bool) -> SplitSource {
        match (&planned.auto, given) {
            (Some(_), _) => SplitSource::Automatic,
            (None, true) => SplitSource::Flags,
            (None, false) => SplitSource::Declared,
        }
    }
}

/// What to build a spec with.
pub struct SpecBuild<'a> {
    /// The spec.
    pub spec: &'a Spec,
    /// Its split (fragment specs only) and where it came from.
    pub split: Option<(SplitPlan, SplitSource)>,
}

/// The hex SHA-256 of `bytes`.
pub fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// A spec name as a C identifier prefix: `stl_<name>`, other characters as `_`.
pub fn c_prefix(spec: &str) -> String {
    format!("stl_{spec}").chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect()
}

/// `stlc check`'s summary of one spec as JSON.
pub fn summary_json(program: &Program, spec: &Spec, split: Option<&(SplitPlan, SplitSource)>) -> String {
    let model = program.model_of(spec);
    let conjuncts: Vec<_> = spec
        .conjuncts
        .iter()
        .map(|c| {
            let complete = c.complete_interval();
            let (interval, window, reason) = match &c.class {
                Class::Safety { interval, .. } => (Some(*interval), None, None),
                Class::Progress { interval, c, .. } | Class::Target { interval, c, .. } => (Some(*interval), Some(*c), None),
                Class::BoundedTarget { interval, length, .. } => (Some(*interval), Some(*length), None),
                Class::Until { interval, .. } => (Some(*interval), None, None),
                Class::Response { interval, c, .. } => (Some(*interval), Some(*c), None),
                Class::General { reason } => (None, None, Some(reason.clone())),
            };
            json!({
                "text": print::body(&c.formula, &model.states),
                "class": c.kind_name(),
                "interval": interval.map(|i| [i.a, i.b]),
                "window": window,
                "complete_interval": [complete.a, complete.b],
                "reason": reason,
            })
        })
        .collect();
    let doc = json!({
        "spec": spec.name,
        "model": model.name,
        "states": model.states,
        "inputs": model.inputs.iter().map(|i| json!({"name": i.name, "lo": i.lo, "hi": i.hi})).collect::<Vec<_>>(),
        "has_dynamics": model.dynamics.is_some(),
        "length": spec.length,
        "step": model.step,
        "in_fragment": spec.in_fragment(),
        "conjuncts": conjuncts,
        "split": split.map(|(p, source)| json!({"kappa": p.points(), "tau": p.tau(), "source": source})),
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}

/// Every artifact of the specs in `builds`, in a fixed order, with warnings for
/// the ones left out (a MILP or monitor beyond the limits). `file` and
/// `source_name` are for the split's `.stl` text.
pub fn artifacts(file: &ast::File, program: &Program, source_name: &str, builds: &[SpecBuild<'_>], objective: Objective, limits: &Limits) -> (Vec<Artifact>, Vec<Diagnostic>) {
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for b in builds {
        let spec = b.spec;
        let name = &spec.name;
        let mut add = |file: String, kind: &'static str, text: String| out.push(Artifact { path: format!("{name}/{file}"), kind, spec: name.clone(), text });
        add("summary.json".into(), "summary", summary_json(program, spec, b.split.as_ref()));
        let model = program.model_of(spec);
        let plant = model.plant().ok();
        if let (Some((plan, _)), Ok(fragment)) = (&b.split, spec.fragment("compile")) {
            let split = lower::complete(&fragment, plan);
            add("split.json".into(), "split-json", super::split::json(&super::split::document(program, spec, &split)));
            add("split.stl".into(), "split-stl", super::split::text(file, program, spec, &split, source_name));
            if let Some(plant) = &plant {
                match synth::preflight(plant, spec, Method::Modular(&split), limits) {
                    Ok(()) => {
                        for z in 0..split.segments.len() {
                            let enc = if z == 0 {
                                synth::segment_encoding(plant, &split, 0, plant.init, objective)
                            } else {
                                synth::segment_encoding_from_reachable(plant, &split, z, objective)
                            };
                            add(format!("segment-{}.lp", z + 1), "segment-lp", crate::milp::write::lp(&enc.model));
                        }
                    }
                    Err(d) => skipped.push(skip(d, "the segments' MILPs")),
                }
            }
        }
        if let Some(plant) = &plant {
            match synth::preflight(plant, spec, Method::Monolithic, limits) {
                Ok(()) => {
                    let enc = synth::monolithic_encoding(plant, spec, plant.init, objective);
                    add("monolithic.lp".into(), "monolithic-lp", crate::milp::write::lp(&enc.model));
                    add("monolithic.mps".into(), "monolithic-mps", crate::milp::write::mps(&enc.model));
                }
                Err(d) => skipped.push(skip(d, "the monolithic MILP")),
            }
        }
        match crate::monitor::check_limits(spec, model.states.len(), limits) {
            Ok(()) => {
                add("monitor.rs".into(), "monitor-rust", super::monitor_code::rust(&spec.formula, name, &model.states));
                let (h, c) = super::monitor_code::c(&spec.formula, name, &model.states, &c_prefix(name), "monitor.h");
                add("monitor.h".into(), "monitor-c-header", h);
                add("monitor.c".into(), "monitor-c-source", c);
            }
            Err(d) => skipped.push(skip(d, "the monitor")),
        }
    }
    (out, skipped)
}

fn skip(d: Diagnostic, what: &str) -> Diagnostic {
    let message = format!("{what} not written: {}", d.message);
    Diagnostic { severity: crate::diagnostics::Severity::Warning, message, ..d }
}

/// One input of a build, for the manifest.
pub struct Input<'a> {
    /// As the user named it (relative to the repository when inside one).
    pub path: &'a str,
    /// Its content as read.
    pub bytes: &'a [u8],
}

/// The manifest: stlc's version, the input with its hash, and every artifact
/// with its kind, spec, size and hash, in build order.
pub fn manifest(input: &Input<'_>, artifacts: &[Artifact]) -> String {
    let files: Vec<_> = artifacts
        .iter()
        .map(|a| json!({"path": a.path, "kind": a.kind, "spec": a.spec, "bytes": a.text.len(), "sha256": sha256(a.text.as_bytes())}))
        .collect();
    let doc = json!({
        "stlc": env!("CARGO_PKG_VERSION"),
        "inputs": [{"path": input.path, "bytes": input.bytes.len(), "sha256": sha256(input.bytes)}],
        "artifacts": files,
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}
