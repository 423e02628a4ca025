//! Diagnostics: one type for every error and warning stlc reports, rendered with
//! ariadne for people and as JSON, GitHub workflow commands or SARIF for machines
//! (see [`format`]). Every diagnostic has a stable code from [`codes`].

pub mod codes;
pub mod format;

use serde::Serialize;

use crate::syntax::span::Span;
pub use codes::Code;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
}

/// A span with a message, underlined in the rendered report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    /// Where the problem is. Every diagnostic has one, so every report can
    /// underline source.
    pub primary: Label,
    pub secondary: Vec<Label>,
    /// What to write instead, where stlc can tell.
    pub help: Option<String>,
}

impl Diagnostic {
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Self {
        let message = message.into();
        Diagnostic {
            severity: code.severity(),
            code,
            primary: Label { span, message: String::new() },
            message,
            secondary: Vec::new(),
            help: None,
        }
    }

    /// The text under the primary span (defaults to the message).
    pub fn label(mut self, text: impl Into<String>) -> Self {
        self.primary.message = text.into();
        self
    }

    pub fn with_secondary(mut self, span: Span, text: impl Into<String>) -> Self {
        self.secondary.push(Label { span, message: text.into() });
        self
    }

    pub fn help(mut self, text: impl Into<String>) -> Self {
        self.help = Some(text.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A list of diagnostics in source order.
pub fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by(|a, b| (a.primary.span.start, a.code.0).cmp(&(b.primary.span.start, b.code.0)));
}

/// Line starts of a source text, to turn byte offsets into lines and columns in
/// O(log n) each (files may have hundreds of thousands of diagnostics).
pub struct LineIndex<'a> {
    source: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub fn new(source: &'a str) -> Self {
        let starts = std::iter::once(0).chain(source.match_indices('\n').map(|(i, _)| i + 1)).collect();
        LineIndex { source, starts }
    }

    /// 1-based line and column (in characters) of a byte offset; offsets past the
    /// end or inside a character clamp to the nearest preceding boundary.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.source.len());
        while !self.source.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|s| *s <= offset);
        let start = self.starts[line - 1];
        (line, self.source[start..offset].chars().count() + 1)
    }
}

/// 1-based line and column of one offset (see [`LineIndex`] for many).
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    LineIndex::new(source).line_col(offset)
}

/// How many diagnostics one file renders as text.
pub const RENDER_LIMIT: usize = 200;

/// Render diagnostics as text with ariadne: the message, the code, the source with
/// the spans underlined, and the help. `color` only where the output is a terminal.
/// At most [`RENDER_LIMIT`] diagnostics are rendered; a count of the rest follows.
pub fn render(diags: &[Diagnostic], path: &str, source: &str, color: bool) -> String {
    use ariadne::{Config, IndexType, Label as ALabel, Report, ReportKind, Source};
    let mut out = Vec::new();
    // Built once: it indexes the lines of the whole file.
    let src = Source::from(source);
    for d in diags.iter().take(RENDER_LIMIT) {
        let kind = match d.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let clamp = |s: Span| {
            let end = s.end.min(source.len());
            let start = s.start.min(end);
            start..end
        };
        let primary_text = if d.primary.message.is_empty() { d.message.clone() } else { d.primary.message.clone() };
        let mut report = Report::build(kind, (path, clamp(d.primary.span)))
            .with_config(Config::default().with_index_type(IndexType::Byte).with_color(color))
            .with_code(d.code.0)
            .with_message(&d.message)
            .with_label(ALabel::new((path, clamp(d.primary.span))).with_message(primary_text));
        for s in &d.secondary {
            report = report.with_label(ALabel::new((path, clamp(s.span))).with_message(&s.message));
        }
        if let Some(help) = &d.help {
            report = report.with_help(help);
        }
        // Writing into a Vec cannot fail.
        let _ = report.finish().write((path, &src), &mut out);
    }
    let mut text = String::from_utf8_lossy(&out).into_owned();
    if diags.len() > RENDER_LIMIT {
        text.push_str(&format!("… and {} more diagnostics in {path} (use --format json for all of them)\n", diags.len() - RENDER_LIMIT));
    }
    text
}
