//! Diagnostics: one type for every error and warning stlc reports, rendered with
//! ariadne for people and as JSON, GitHub workflow commands or SARIF for machines
//! (see [`format`](mod@format)). Every diagnostic has a stable code from [`codes`].

pub mod codes;
pub mod format;

use serde::Serialize;

use crate::span::Span;
pub use codes::Code;

/// How serious a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The input is wrong, or the job cannot be done.
    Error,
    /// Worth a look; an error under `--deny warnings`.
    Warning,
}

/// A span with a message, underlined in the rendered report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Label {
    /// What it points at.
    pub span: Span,
    /// What it says there.
    pub message: String,
}

/// One error or warning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostic {
    /// Its stable code.
    pub code: Code,
    /// Error or warning (follows from the code).
    pub severity: Severity,
    /// What is wrong, in one sentence.
    pub message: String,
    /// Where the problem is in the file the diagnostic is about; `None` for a
    /// problem with no place in a file (a flag, an unreadable file, the solver).
    pub primary: Option<Label>,
    /// Other places that explain it.
    pub secondary: Vec<Label>,
    /// What to write instead, where stlc can tell.
    pub help: Option<String>,
    /// The setting the help asks for, still to be named the way the front end
    /// takes it ([`Diagnostic::naming`]).
    #[serde(skip)]
    pub setting: Option<Setting>,
}

/// A setting a diagnostic's help asks the user to change, which each front
/// end names its own way (a flag on the command line, an argument in Python):
/// the library's words name none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// Which spec of the file.
    Spec,
    /// The split points κ.
    SplitPoints,
    /// The longest time bound accepted.
    MaxHorizon,
    /// The most values a monitor may buffer.
    MaxMonitorValues,
    /// The most constraint entries a MILP may have.
    MaxMilpEntries,
}

impl Diagnostic {
    /// A diagnostic about the text at `span`.
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic { primary: Some(Label { span, message: String::new() }), ..Diagnostic::unlocated(code, message) }
    }

    /// A diagnostic with no place in a file: a command-line flag, an unreadable
    /// file, a solver failure.
    pub fn unlocated(code: Code, message: impl Into<String>) -> Self {
        Diagnostic { severity: code.severity(), code, message: message.into(), primary: None, secondary: Vec::new(), help: None, setting: None }
    }

    /// The text under the primary span (defaults to the message).
    pub fn label(mut self, text: impl Into<String>) -> Self {
        if let Some(p) = &mut self.primary {
            p.message = text.into();
        }
        self
    }

    /// The same place, another code and message (for a diagnostic from a shared
    /// helper that means something more precise where it is used).
    pub fn recode(self, code: Code, message: impl Into<String>) -> Self {
        Diagnostic { code, severity: code.severity(), message: message.into(), ..self }
    }

    /// The primary span, if the diagnostic has a place in the file.
    pub fn span(&self) -> Option<Span> {
        self.primary.as_ref().map(|p| p.span)
    }

    /// Add a secondary label at `span`.
    pub fn with_secondary(mut self, span: Span, text: impl Into<String>) -> Self {
        self.secondary.push(Label { span, message: text.into() });
        self
    }

    /// Add a help line: what to do about it.
    pub fn help(mut self, text: impl Into<String>) -> Self {
        self.help = Some(text.into());
        self
    }

    /// A help that asks for `setting`: a front end appends how it takes it
    /// ([`Diagnostic::naming`]), so `text` must read whole without it.
    pub fn help_asking(mut self, text: impl Into<String>, setting: Setting) -> Self {
        self.help = Some(text.into());
        self.setting = Some(setting);
        self
    }

    /// The help with its setting named: `name` gives the words appended
    /// (` with --max-horizon`).
    pub fn naming(mut self, name: impl Fn(Setting) -> String) -> Self {
        if let (Some(help), Some(setting)) = (&mut self.help, self.setting.take()) {
            help.push_str(&name(setting));
        }
        self
    }

    /// An error, not a warning.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// A diagnostic about how stlc was run or what it could read, write or
    /// solve, rather than about the specification: exit code 2, not 1.
    pub fn is_usage_or_io(&self) -> bool {
        self.code.is_usage_or_io()
    }
}

/// A list of diagnostics in source order.
pub fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by_key(|d| (d.span().map(|s| s.start), d.code.0));
}

/// Line starts of a source text, to turn byte offsets into lines and columns in
/// O(log n) each (files may have hundreds of thousands of diagnostics).
pub struct LineIndex<'a> {
    source: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    /// The index of line starts of `source`.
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
        let line = self.line_of(offset);
        (line + 1, self.source[self.starts[line]..offset].chars().count() + 1)
    }

    /// The 0-based line that byte `offset` is on.
    pub fn line_of(&self, offset: usize) -> usize {
        self.starts.partition_point(|s| *s <= offset) - 1
    }

    /// The byte range of 0-based line `line` without its line break, or `None`
    /// past the last line.
    pub fn line_range(&self, line: usize) -> Option<std::ops::Range<usize>> {
        let start = *self.starts.get(line)?;
        let end = self.starts.get(line + 1).map_or(self.source.len(), |n| n - 1);
        Some(start..end)
    }
}

/// 1-based line and column of one offset (see [`LineIndex`] for many).
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    LineIndex::new(source).line_col(offset)
}

/// The text a diagnostic's spans point into: a whole source file, or one line of
/// a trace (which is streamed, not kept), with where that line starts.
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    /// The name shown in reports.
    pub name: &'a str,
    /// The text.
    pub text: &'a str,
    /// Line number of the text's first line, 0-based (0 for a whole file).
    pub first_line: usize,
    /// Byte offset of the text in its file (0 for a whole file).
    pub offset: usize,
}

impl<'a> Source<'a> {
    /// A whole file.
    pub fn file(name: &'a str, text: &'a str) -> Self {
        Source { name, text, first_line: 0, offset: 0 }
    }

    /// 1-based line and column of a byte offset in the file.
    fn line_col(&self, index: &LineIndex<'_>, at: usize) -> (usize, usize) {
        let (l, c) = index.line_col(at.saturating_sub(self.offset));
        (l + self.first_line, c)
    }
}

/// How many diagnostics one file renders as text.
pub const RENDER_LIMIT: usize = 200;

/// Render diagnostics as text with ariadne: the message, the code, the source with
/// the spans underlined, and the help. `source` is what the spans point into
/// (`None` when the diagnostics have no place in a file); `color` only where the
/// output is a terminal. At most [`RENDER_LIMIT`] diagnostics are rendered; a
/// count of the rest follows.
pub fn render(diags: &[Diagnostic], source: Option<&Source<'_>>, color: bool) -> String {
    use ariadne::{Config, IndexType, Label as ALabel, Report, ReportKind};
    let mut out = Vec::new();
    let (path, text, first_line, offset) = source.map_or(("", "", 0, 0), |s| (s.name, s.text, s.first_line, s.offset));
    // Built once: it indexes the lines of the whole file.
    let src = ariadne::Source::from(text).with_display_line_offset(first_line);
    for d in diags.iter().take(RENDER_LIMIT) {
        let kind = match d.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        // Within the text and on character boundaries (ariadne slices there):
        // a span from another view of the bytes must not end inside a character.
        let clamp = |s: Span| {
            let mut end = s.end.saturating_sub(offset).min(text.len());
            while !text.is_char_boundary(end) {
                end += 1;
            }
            let mut start = s.start.saturating_sub(offset).min(end);
            while !text.is_char_boundary(start) {
                start -= 1;
            }
            start..end
        };
        let config = Config::default().with_index_type(IndexType::Byte).with_color(color);
        let (Some(primary), Some(_)) = (&d.primary, source) else {
            // Nothing to underline: ariadne's header (it prints no help without a
            // label), then the help.
            let _ = Report::build(kind, (path, 0..0)).with_config(config).with_code(d.code.0).with_message(&d.message).finish().write((path, &src), &mut out);
            if let Some(help) = &d.help {
                out.extend_from_slice(format!("    help: {help}\n").as_bytes());
            }
            continue;
        };
        let primary_text = if primary.message.is_empty() { d.message.clone() } else { primary.message.clone() };
        let mut report = Report::build(kind, (path, clamp(primary.span)))
            .with_config(config)
            .with_code(d.code.0)
            .with_message(&d.message)
            .with_label(ALabel::new((path, clamp(primary.span))).with_message(primary_text));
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
    if first_line > 0 {
        text = renumber_gutter(&text, first_line);
    }
    if diags.len() > RENDER_LIMIT {
        let whence = if path.is_empty() { String::new() } else { format!(" in {path}") };
        text.push_str(&format!("… and {} more diagnostics{whence} (use --message-format json for all of them)\n", diags.len() - RENDER_LIMIT));
    }
    text
}

/// ariadne (0.6) numbers an excerpt's lines in the gutter from 1 whatever its
/// display offset (which only its header line honours): a log's line 12 345
/// would show as line 1. So the gutter is renumbered here: each numbered line
/// gets its number plus `first_line`, and every other line of a report (but
/// its title) is widened to the new width, as ariadne would have drawn it.
/// Colour escapes are stepped over. The widths come from the numbers ariadne
/// drew (it may count more lines than `str::lines`: a vertical tab breaks one).
fn renumber_gutter(report: &str, first_line: usize) -> String {
    let digits = |n: usize| n.to_string().len();
    // The visible characters of `line` with their byte offsets, between colour escapes.
    fn visible(line: &str) -> Vec<(usize, char)> {
        let mut out = Vec::new();
        let mut chars = line.char_indices();
        while let Some((i, c)) = chars.next() {
            if c == '\u{1b}' {
                // CSI: ESC [ parameters final byte.
                for (_, c) in chars.by_ref() {
                    if c.is_ascii_alphabetic() {
                        break;
                    }
                }
                continue;
            }
            out.push((i, c));
        }
        out
    }
    enum Row {
        /// A report's title (`[E0501] Error: …`), the count of the rest, a blank.
        Plain,
        /// A gutter numbered at these bytes.
        Numbered(usize, usize),
        /// The closing `───╯`, its first `─` at this byte.
        Closing(usize),
        /// Any other line of a report: its gutter starts with spaces.
        Gutter,
    }
    let rows: Vec<(&str, Row)> = report
        .split_inclusive('\n')
        .enumerate()
        .map(|(k, line)| {
            let shown = visible(line);
            let Some(f) = shown.iter().position(|(_, c)| *c != ' ' && *c != '\n') else { return (line, Row::Plain) };
            if k == 0 || matches!(shown[f].1, '[' | '…') {
                return (line, Row::Plain);
            }
            if shown[f].1 == '─' {
                return (line, Row::Closing(shown[f].0));
            }
            let end = shown[f..].iter().position(|(_, c)| !c.is_ascii_digit()).map_or(shown.len(), |e| f + e);
            let numbered = end > f && shown.get(end).is_some_and(|(_, c)| *c == ' ') && shown.get(end + 1).is_some_and(|(_, c)| *c == '│');
            (line, if numbered { Row::Numbered(shown[f].0, shown[end].0) } else { Row::Gutter })
        })
        .collect();
    let old_max = rows.iter().filter_map(|(line, r)| if let Row::Numbered(a, b) = r { line[*a..*b].parse::<usize>().ok() } else { None }).max().unwrap_or(1);
    let (old_width, new_width) = (digits(old_max), digits(old_max.saturating_add(first_line)));
    let extra = new_width.saturating_sub(old_width);
    let mut out = String::with_capacity(report.len() + 64);
    for (line, row) in rows {
        match row {
            Row::Plain => out.push_str(line),
            Row::Numbered(start, stop) => {
                let old = &line[start..stop];
                let n = old.parse::<usize>().unwrap_or(0).saturating_add(first_line).to_string();
                // The padding before the digits was old_width − |old| wide; now new_width − |n|.
                let delta = (new_width as isize - n.len() as isize) - (old_width as isize - old.len() as isize);
                let before = &line[..start];
                if delta >= 0 {
                    out.push_str(before);
                    out.push_str(&" ".repeat(delta.unsigned_abs()));
                } else {
                    // Drop that many of the spaces just before the digits.
                    let spaces = before.len() - before.trim_end_matches(' ').len();
                    out.push_str(&before[..before.len() - spaces.min(delta.unsigned_abs())]);
                }
                out.push_str(&n);
                out.push_str(&line[stop..]);
            }
            Row::Closing(at) => {
                out.push_str(&line[..at]);
                out.push_str(&"─".repeat(extra));
                out.push_str(&line[at..]);
            }
            Row::Gutter => {
                out.push_str(&" ".repeat(extra));
                out.push_str(line);
            }
        }
    }
    out
}

/// Diagnostics as JSON Lines, one object per diagnostic with the fields of the
/// `lint --format json` entries (`docs/cli.md`); `file`, `line` and `column` are
/// null for a diagnostic with no place in a file.
pub fn json_lines(diags: &[Diagnostic], source: Option<&Source<'_>>) -> String {
    let index = LineIndex::new(source.map_or("", |s| s.text));
    let mut out = String::new();
    for d in diags {
        out.push_str(&serde_json::to_string(&format::entry(d, source, &index)).unwrap_or_default());
        out.push('\n');
    }
    out
}
