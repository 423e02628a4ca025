//! Machine formats for diagnostics: JSON, GitHub workflow commands, SARIF 2.1.0.
//!
//! Each takes the diagnostics of several files at once. Paths are used as given: the
//! caller passes them relative to the repository root (SARIF and GitHub resolve
//! them against it). Lines and columns are 1-based; columns count characters.

use serde_json::{json, Value};

use super::{codes, Diagnostic, LineIndex, Severity, Source};

/// The diagnostics of one source file.
pub struct FileReport<'a> {
    /// The file's name in reports.
    pub path: &'a str,
    /// Its text.
    pub source: &'a str,
    /// Its diagnostics.
    pub diagnostics: &'a [Diagnostic],
}

fn position(index: &LineIndex<'_>, d: &Diagnostic) -> (usize, usize, usize, usize) {
    let span = d.span().unwrap_or_default();
    let (l1, c1) = index.line_col(span.start);
    let (l2, c2) = index.line_col(span.end);
    (l1, c1, l2, c2)
}

/// One diagnostic as the documented JSON object. `index` indexes `source`'s text.
pub(super) fn entry(d: &Diagnostic, source: Option<&Source<'_>>, index: &LineIndex<'_>) -> Value {
    let at = |offset: usize| source.map(|s| s.line_col(index, offset));
    let labels: Vec<Value> = d
        .primary
        .iter()
        .chain(&d.secondary)
        .map(|l| {
            let lc = at(l.span.start);
            json!({"start": l.span.start, "end": l.span.end, "line": lc.map(|p| p.0), "column": lc.map(|p| p.1), "message": l.message})
        })
        .collect();
    let span = d.span().filter(|_| source.is_some());
    let (start, end) = (span.and_then(|s| at(s.start)), span.and_then(|s| at(s.end)));
    json!({
        "file": source.map(|s| s.name),
        "code": d.code.0,
        "rule": d.code.info().rule,
        "severity": d.severity,
        "message": d.message,
        "help": d.help,
        "start": span.map(|s| s.start),
        "end": span.map(|s| s.end),
        "line": start.map(|p| p.0),
        "column": start.map(|p| p.1),
        "end_line": end.map(|p| p.0),
        "end_column": end.map(|p| p.1),
        "labels": labels,
    })
}

/// The documented JSON format (`docs/cli.md`): one object with every diagnostic and
/// the counts.
pub fn json(files: &[FileReport<'_>]) -> String {
    let mut all = Vec::new();
    let (mut errors, mut warnings) = (0, 0);
    for f in files {
        let index = LineIndex::new(f.source);
        let source = Source::file(f.path, f.source);
        for d in f.diagnostics {
            match d.severity {
                Severity::Error => errors += 1,
                Severity::Warning => warnings += 1,
            }
            all.push(entry(d, Some(&source), &index));
        }
    }
    let doc = json!({"version": 1, "diagnostics": all, "errors": errors, "warnings": warnings});
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}

fn escape_data(s: &str) -> String {
    s.replace('%', "%25").replace('\r', "%0D").replace('\n', "%0A")
}

fn escape_property(s: &str) -> String {
    escape_data(s).replace(':', "%3A").replace(',', "%2C")
}

/// GitHub Actions workflow commands, one line per diagnostic.
pub fn github(files: &[FileReport<'_>]) -> String {
    let mut out = String::new();
    for f in files {
        let index = LineIndex::new(f.source);
        for d in f.diagnostics {
            let (line, col, end_line, end_col) = position(&index, d);
            let level = match d.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            let mut message = d.message.clone();
            if let Some(help) = &d.help {
                message.push_str("\nhelp: ");
                message.push_str(help);
            }
            out.push_str(&format!(
                "::{level} file={},line={line},col={col},endLine={end_line},endColumn={end_col},title={}::{}\n",
                escape_property(f.path),
                escape_property(&format!("{} {}", d.code.0, d.code.info().rule)),
                escape_data(&message)
            ));
        }
    }
    out
}

/// Percent-encode a relative path for a SARIF `uri` (forward slashes kept).
fn uri_path(path: &str) -> String {
    let mut out = String::new();
    for b in path.replace('\\', "/").bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => out.push(b as char),
            _ => out.push_str(&format!("%{b:02X}")),
        }
    }
    out
}

/// SARIF 2.1.0: one run, every code of the table as a rule (so rule indices are
/// stable across runs), results with repo-relative artifact locations.
pub fn sarif(files: &[FileReport<'_>]) -> String {
    let rules: Vec<Value> = codes::ALL
        .iter()
        .map(|info| {
            let level = match info.code.severity() {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            json!({
                "id": info.code.0,
                "name": info.rule,
                "shortDescription": {"text": info.summary},
                "helpUri": format!("https://stlc.invalid/docs/language.md#{}", info.code.0.to_lowercase()),
                "defaultConfiguration": {"level": level},
            })
        })
        .collect();
    let mut results = Vec::new();
    let mut artifacts = Vec::new();
    for (artifact, f) in files.iter().enumerate() {
        artifacts.push(json!({"location": {"uri": uri_path(f.path), "uriBaseId": "%SRCROOT%"}}));
        let index = LineIndex::new(f.source);
        for d in f.diagnostics {
            let (line, col, end_line, end_col) = position(&index, d);
            let rule_index = codes::ALL.iter().position(|i| i.code == d.code).unwrap_or(0);
            let mut text = d.message.clone();
            if let Some(help) = &d.help {
                text.push_str(&format!(" (help: {help})"));
            }
            results.push(json!({
                "ruleId": d.code.0,
                "ruleIndex": rule_index,
                "level": match d.severity { Severity::Error => "error", Severity::Warning => "warning" },
                "message": {"text": text},
                "locations": [{
                    "physicalLocation": {
                        "artifactLocation": {"uri": uri_path(f.path), "uriBaseId": "%SRCROOT%", "index": artifact},
                        "region": {
                            "startLine": line, "startColumn": col,
                            "endLine": end_line, "endColumn": end_col,
                        }
                    }
                }],
            }));
        }
    }
    let doc = json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {
                "name": "stlc",
                "version": env!("CARGO_PKG_VERSION"),
                "rules": rules,
            }},
            "columnKind": "unicodeCodePoints",
            "artifacts": artifacts,
            "results": results,
        }],
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}
