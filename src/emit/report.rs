//! Reports of synthesis and monitoring runs: the text people read, the JSON and
//! CSV that tools read (formats in `docs/cli.md`).

use std::fmt::Write as _;

use serde_json::json;

use crate::check::Model;
use crate::monitor::report::{Report, Verdict};
use crate::logs::Clock;
use crate::monitor::stream::Step;
use crate::synth::{Objective, Synthesis, Trajectory};

fn status_name<T: serde::Serialize>(v: T) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
}

/// What `stlc synth` prints: the outcome, the robustness of the original spec and
/// every MILP solved.
pub fn synth_text(spec: &str, result: &Synthesis, wall_seconds: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "spec {spec}: {} ({}, solver {})", status_name(result.outcome), result.mode.name(), result.backend.name());
    let _ = writeln!(out, "  {}", result.message);
    if let (Some(r), Some(o)) = (result.robustness, result.objective) {
        let _ = writeln!(out, "  robustness of the original spec: {:.6} ({r:e}); objective {:.6}", r + 0.0, o + 0.0);
    }
    let total_bin: usize = result.problems.iter().map(|p| p.binaries).sum();
    let n = result.problems.len();
    let reused = result.problems.iter().filter(|p| p.reused_from.is_some()).count();
    let repeats = if reused > 0 { format!(" ({reused} repeating an earlier one, its answer reused)") } else { String::new() };
    let _ = writeln!(out, "  {n} MILP{}{repeats} solved in {:.3} s (wall {wall_seconds:.3} s); {total_bin} binaries in all", if n == 1 { "" } else { "s" }, result.solve_seconds);
    for p in &result.problems {
        let _ = writeln!(
            out,
            "    {:<28} {:>5} binaries {:>5} continuous {:>6} constraints {:>8.3} s  {}",
            p.label,
            p.binaries,
            p.continuous,
            p.constraints,
            p.seconds,
            status_name(p.status)
                + if p.refuted { " (refuted by probing, before branching)" } else { "" }
                + &p.gap.map(|g| format!(" (gap {:.1}% at the time limit)", 100.0 * g)).unwrap_or_default()
                + &p.started_from.map(|o| format!(" (started from a solution of objective {o})")).unwrap_or_default()
                + &p.reused_from.as_ref().map(|l| format!(" (the same MILP as {l}: its answer reused)")).unwrap_or_default()
        );
    }
    out
}

/// `stlc synth --stats`: the run as JSON.
pub fn synth_stats(spec: &str, objective: Objective, plan: Option<&crate::check::SplitPlan>, coarsenings: &[crate::synth::Coarsening], result: &Synthesis, wall_seconds: f64) -> String {
    let tried: Vec<_> = coarsenings.iter().map(|c| json!({"kappa": c.plan.points(), "tau": c.plan.tau(), "status": c.outcome, "message": c.message, "merged": [c.merged.0, c.merged.1]})).collect();
    let stats = json!({
        "spec": spec,
        "mode": result.mode.name(),
        "solver": result.backend.name(),
        "status": result.outcome,
        "message": result.message,
        "failed_segment": result.failed_segment,
        "robustness": result.robustness,
        "objective": result.objective,
        "objective_kind": objective,
        "solve_seconds": result.solve_seconds,
        "wall_seconds": wall_seconds,
        "kappa": plan.map(|p| p.points().to_vec()),
        "tau": plan.map(|p| p.tau().to_vec()),
        "splits_failed": tried,
        "problems": result.problems,
    });
    serde_json::to_string_pretty(&stats).unwrap_or_default() + "\n"
}

/// A trajectory as CSV, `k,<states>,<inputs>`, every value written so that it
/// reads back exactly (Rust's shortest round-trip formatting), so `stlc monitor`
/// checks the very states synthesis checked.
pub fn trajectory_csv(model: &Model, traj: &Trajectory) -> String {
    let mut out = String::from("k");
    for s in &model.states {
        out.push(',');
        out.push_str(s);
    }
    for u in &model.inputs {
        out.push(',');
        out.push_str(&u.name);
    }
    out.push('\n');
    for (k, x) in traj.states.iter().enumerate() {
        let _ = write!(out, "{k}");
        for v in x {
            let _ = write!(out, ",{v}");
        }
        match traj.inputs.get(k) {
            Some(u) => u.iter().for_each(|v| {
                let _ = write!(out, ",{v}");
            }),
            None => model.inputs.iter().for_each(|_| out.push(',')),
        }
        out.push('\n');
    }
    out
}

/// A robustness value in a report: `undecided`, `±inf`, or the number.
pub fn number(v: Option<f64>) -> String {
    match v {
        None => "undecided".into(),
        Some(r) if r >= f64::MAX => "+inf".into(),
        Some(r) if r <= f64::MIN => "-inf".into(),
        Some(r) => format!("{r}"),
    }
}

/// A verdict in a report.
pub fn word(v: Verdict) -> &'static str {
    match v {
        Verdict::Satisfied => "satisfied",
        Verdict::Violated => "violated",
        Verdict::Undecided => "undecided",
    }
}

/// A time of a log in reports: seconds as logged, or for a timestamp column the
/// UTC date and time (RFC 3339, to the microsecond, trailing zeros after the
/// milliseconds dropped).
pub fn log_time(t: f64, clock: Clock) -> String {
    if clock == Clock::Seconds || !t.is_finite() || t.abs() > 1e14 {
        return format!("{t} s");
    }
    let micros = (t * 1e6).round() as i64;
    let (secs, frac) = (micros.div_euclid(1_000_000), micros.rem_euclid(1_000_000));
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Days since 1970-01-01 to a civil date (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    let mut fraction = format!("{frac:06}");
    while fraction.len() > 3 && fraction.ends_with('0') {
        fraction.pop();
    }
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{fraction}Z", rem / 3600, rem / 60 % 60, rem % 60)
}

/// What `stlc monitor` prints by default.
pub fn monitor_text(r: &Report, trace_name: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "spec {} on {trace_name}: {} samples, L = {}", r.spec, r.samples, r.length);
    if let Some(a) = &r.time {
        let method = match a.method {
            crate::monitor::align::Method::Hold => "zero-order hold",
            crate::monitor::align::Method::Linear => "linear",
        };
        let _ = writeln!(out, "  {} rows on a grid of {} s from t = {} ({method})", a.rows, a.dt, log_time(a.t0, a.clock));
        if let Some(s) = &a.streams {
            // A bag: its grid starts at the first message of any mapped topic.
            if s.skipped > 0 {
                let _ = writeln!(
                    out,
                    "  monitored from t = {}: the first step at which every mapped topic has had a message ({} grid step{} after the first message, at t = {})",
                    log_time(a.t0, a.clock),
                    s.skipped,
                    if s.skipped == 1 { "" } else { "s" },
                    log_time(s.first_message, a.clock)
                );
            }
        }
        if let Some(c) = &a.cut {
            let last = c.last_message.map_or(String::new(), |t| format!(", after its message at t = {}", log_time(t, a.clock)));
            let _ = writeln!(out, "  warning: the recording `{}` ends at byte {}{last}, inside {}: its recorder stopped without closing it; monitored up to there", c.file, c.byte, c.what);
        }
        if let Some(g) = &a.gap {
            let (from, to) = (log_time(g.from, a.clock), log_time(g.to, a.clock));
            match &g.topic {
                Some(topic) => {
                    let _ = writeln!(out, "  gap of {:.1} steps in topic {topic} between t = {from} and t = {to} (after its message {}): monitored up to t = {from}, later steps undecided", g.steps, g.after_row);
                }
                None => {
                    let _ = writeln!(out, "  gap of {:.1} steps between t = {from} and t = {to} (after row {}): monitored up to t = {from}, later steps undecided", g.steps, g.after_row + 1);
                }
            }
        }
    }
    let _ = writeln!(out, "  at step 0: {} (robustness {})", word(r.verdict), number(r.robustness));
    if r.verdict == Verdict::Undecided {
        let _ = writeln!(out, "  the trace needs {} samples to decide step 0 (--tail truncate cuts the windows instead)", r.length + 1);
    }
    let width = r.conjuncts.iter().map(|c| c.formula.chars().count()).max().unwrap_or(0);
    for c in &r.conjuncts {
        let _ = write!(out, "    {:<9} {:<width$}  {:<9} robustness {}", c.class, c.formula, word(c.verdict), number(c.robustness));
        if let Some(k) = c.first_violation {
            let _ = write!(out, "; first fails at step {k}");
            if let (Some(t), Some(a)) = (r.time_of(k), &r.time) {
                let _ = write!(out, " (t = {})", log_time(t, a.clock));
            }
        }
        out.push('\n');
    }
    if !r.segments.is_empty() {
        let _ = writeln!(out, "  complete split (Theorem 2: every segment and one target piece ⇒ the spec):");
        for s in &r.segments {
            let t: Vec<&str> = s.targets.iter().map(|v| word(*v)).collect();
            let _ = writeln!(out, "    segment {} [{}, {}]: {}{}", s.index, s.start, s.end, word(s.verdict), if t.is_empty() { String::new() } else { format!("; target piece {}", t.join(", ")) });
        }
        let verdict = match r.split_verdict {
            Some(Verdict::Satisfied) => "holds, so the spec holds",
            Some(Verdict::Violated) => "fails (the split is conservative: the spec itself may still hold)",
            _ => "undecided",
        };
        let _ = writeln!(out, "  split: {verdict}");
    }
    out
}

/// `stlc monitor --format json`: the report.
pub fn monitor_json(r: &Report) -> String {
    let v = serde_json::to_value(r).unwrap_or_default();
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

/// `stlc monitor --format csv` without `--signal`: step 0 only.
pub fn monitor_csv(r: &Report) -> String {
    format!("k,robustness,verdict\n0,{},{}\n", r.robustness.map_or(String::new(), |x| number(Some(x))), word(r.verdict))
}

/// How the streamed signal is laid out.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SignalLayout {
    /// `k robustness verdict`, space-separated, under a header line.
    Text,
    /// `k,robustness,verdict` under a header line.
    Csv,
    /// A JSON document whose `"signal"` array comes first, one step per line,
    /// and the report's fields after it (they are known only at the end).
    Json,
}

/// The streamed signal (`--signal`), written line by line into a buffer of its
/// own that goes to the writer in 64 KiB pieces (no string per sample: the
/// signal of a long trace is millions of lines), in bounded memory whatever
/// the layout. Give it an unbuffered writer; [`SignalWriter::flush`] passes on
/// what it holds.
pub struct SignalWriter {
    layout: SignalLayout,
    number: NumberText,
    buf: Vec<u8>,
    lines: usize,
}

/// The buffer's size: it is written out once it holds this much.
const SIGNAL_BUFFER: usize = 1 << 16;

impl SignalWriter {
    /// A writer of `layout`.
    pub fn new(layout: SignalLayout) -> Self {
        SignalWriter { layout, number: NumberText::default(), buf: Vec::with_capacity(SIGNAL_BUFFER + 512), lines: 0 }
    }

    /// What comes before the first step: a header naming the columns (`timed`:
    /// a timestamped log, whose lines carry the step's time after k), or the
    /// JSON document's opening.
    pub fn begin(&mut self, timed: bool) {
        let header: &[u8] = match (self.layout, timed) {
            (SignalLayout::Csv, true) => b"k,t,robustness,verdict\n",
            (SignalLayout::Csv, false) => b"k,robustness,verdict\n",
            (SignalLayout::Text, true) => b"k t robustness verdict\n",
            (SignalLayout::Text, false) => b"k robustness verdict\n",
            (SignalLayout::Json, _) => b"{\n  \"signal\": [",
        };
        self.buf.extend_from_slice(header);
    }

    /// The line of step `k`; with `time`, the step's log time. `None`: an
    /// undecided step.
    pub fn line(&mut self, w: &mut impl std::io::Write, k: usize, time: Option<f64>, step: Option<&Step>) -> std::io::Result<()> {
        let (layout, out, digits) = (self.layout, &mut self.buf, &mut self.number);
        let mut value = |out: &mut Vec<u8>, x: f64| {
            if x < f64::MAX && x > f64::MIN {
                out.extend_from_slice(digits.shortest(x));
            } else if layout == SignalLayout::Json {
                // JSON has no infinity: the largest finite double stands in,
                // as in the report's own fields.
                out.extend_from_slice(serde_json::to_string(&x.clamp(f64::MIN, f64::MAX)).unwrap_or_default().as_bytes());
            } else {
                // ±∞ (rare): [`number`]'s rule.
                out.extend_from_slice(number(Some(x)).as_bytes());
            }
        };
        if layout == SignalLayout::Json {
            out.extend_from_slice(if self.lines == 0 { b"\n    {\"k\": " } else { b",\n    {\"k\": " });
            out.extend_from_slice(itoa::Buffer::new().format(k).as_bytes());
            if let Some(t) = time {
                out.extend_from_slice(b", \"t\": ");
                value(out, t);
            }
            out.extend_from_slice(b", \"robustness\": ");
            match step {
                Some(s) => {
                    value(out, s.robustness);
                    out.extend_from_slice(if s.satisfied { b", \"verdict\": \"satisfied\"}" } else { b", \"verdict\": \"violated\"}" });
                }
                None => out.extend_from_slice(b"null, \"verdict\": \"undecided\"}"),
            }
        } else {
            let sep = if layout == SignalLayout::Csv { b',' } else { b' ' };
            out.extend_from_slice(itoa::Buffer::new().format(k).as_bytes());
            out.push(sep);
            if let Some(t) = time {
                value(out, t);
                out.push(sep);
            }
            match step {
                Some(s) => {
                    value(out, s.robustness);
                    out.push(sep);
                    out.extend_from_slice(if s.satisfied { b"satisfied\n" } else { b"violated\n" });
                }
                None => {
                    if layout == SignalLayout::Text {
                        out.extend_from_slice(b"undecided");
                    }
                    out.push(sep);
                    out.extend_from_slice(b"undecided\n");
                }
            }
        }
        self.lines += 1;
        if self.buf.len() >= SIGNAL_BUFFER {
            w.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Write out what the buffer holds and flush `w`.
    pub fn flush(&mut self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        if !self.buf.is_empty() {
            w.write_all(&self.buf)?;
            self.buf.clear();
        }
        w.flush()
    }

    /// What comes after the last step, then [`SignalWriter::flush`]: for
    /// JSON, the end of the array and the report's fields (`report` `None`,
    /// after an error: the document closed with the signal so far, so it
    /// still parses). Text and CSV have no trailer; their report, if any, is
    /// printed apart.
    pub fn end(&mut self, w: &mut impl std::io::Write, report: Option<&Report>) -> std::io::Result<()> {
        if self.layout == SignalLayout::Json {
            self.buf.extend_from_slice(if self.lines == 0 { b"]" } else { b"\n  ]" });
            match report.map(monitor_json) {
                // The report's own document without its opening brace.
                Some(fields) if fields.starts_with("{\n") => {
                    self.buf.extend_from_slice(b",\n");
                    self.buf.extend_from_slice(&fields.as_bytes()[2..]);
                }
                _ => self.buf.extend_from_slice(b"\n}\n"),
            }
        }
        self.flush(w)
    }
}

/// A finite f64 as Rust's `{}` writes it — the shortest digits that read back
/// to the same number, in positional notation (`0.0000001`, `1000`, `-0`) —
/// from zmij's shortest digits, without the formatting machinery or an
/// allocation: the signal of a long log is millions of numbers. A property
/// test compares it with `{}` (which it calls for numbers of 16 or 17 digits).
pub struct NumberText {
    digits: zmij::Buffer,
    /// The longest text is a negative subnormal's: `-0.`, 323 zeros, 1 digit.
    out: [u8; 352],
    len: usize,
}

impl Default for NumberText {
    fn default() -> Self {
        NumberText { digits: zmij::Buffer::new(), out: [0; 352], len: 0 }
    }
}

impl NumberText {
    fn push(&mut self, bytes: &[u8]) {
        self.out[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }

    fn zeros(&mut self, n: usize) {
        self.out[self.len..self.len + n].fill(b'0');
        self.len += n;
    }

    /// `{}`'s own text, for 16 or 17 digits at magnitudes from 10⁸ on. There
    /// several decimals of that length can read back to one f64 (16-digit
    /// ones are 0.1 apart at 6.6e14, where an ulp is 0.125), and zmij and `{}`
    /// sometimes pick differently among them in the last digit (2 479 of 2·10⁷
    /// random doubles, all between 10⁸ and 10¹⁶); with 15 digits or fewer at
    /// most one lies within an ulp. Below 10⁸ — where a log's robustness
    /// values are — the two agreed on all of 2.1·10⁸ doubles drawn at every
    /// binary exponent, and the test of this writer keeps checking it.
    fn display(&mut self, v: f64) -> &[u8] {
        use std::io::Write as _;
        let mut rest: &mut [u8] = &mut self.out;
        let _ = write!(rest, "{v}");
        let left = rest.len();
        &self.out[..self.out.len() - left]
    }

    /// The text of finite `v`.
    pub fn shortest(&mut self, v: f64) -> &[u8] {
        self.len = 0;
        let text = self.digits.format_finite(v).as_bytes();
        let (negative, text) = match text.split_first() {
            Some((b'-', rest)) => (true, rest),
            _ => (false, text),
        };
        let Some(e) = text.iter().position(|b| *b == b'e') else {
            // Positional already (`-4.4708`, `1000.0`): with 15 digits or fewer
            // it is `{}`'s text once a whole number's `.0` is gone.
            let plain = text.strip_suffix(b".0").unwrap_or(text);
            if plain.len() - usize::from(plain.contains(&b'.')) >= 16 && v.abs() >= 1e8 {
                return self.display(v);
            }
            let sign = usize::from(negative);
            self.out[0] = b'-';
            self.out[sign..sign + plain.len()].copy_from_slice(plain);
            return &self.out[..sign + plain.len()];
        };
        let mantissa = &text[..e];
        let exponent = std::str::from_utf8(&text[e + 1..]).ok().and_then(|x| x.parse::<i64>().ok()).unwrap_or(0);
        // At most 17 significant digits and a point.
        let mut digits = [0u8; 24];
        let mut count = 0;
        for b in mantissa.iter().filter(|b| **b != b'.') {
            digits[count] = *b;
            count += 1;
        }
        if count >= 16 && v.abs() >= 1e8 {
            return self.display(v);
        }
        let digits = &digits[..count];
        let point = mantissa.iter().position(|b| *b == b'.').unwrap_or(mantissa.len()) as i64 + exponent;
        let count = count as i64;
        if negative {
            self.push(b"-");
        }
        if point <= 0 {
            self.push(b"0.");
            self.zeros((-point) as usize);
            self.push(digits);
        } else if point >= count {
            self.push(digits);
            self.zeros((point - count) as usize);
        } else {
            self.push(&digits[..point as usize]);
            self.push(b".");
            self.push(&digits[point as usize..]);
        }
        &self.out[..self.len]
    }
}

/// `--explain` for an automatic split: the rule, the split chosen with its
/// segments' estimated MILP sizes, and the other splits priced for comparison.
pub fn autosplit_text(spec: &str, length: u32, auto: &crate::synth::autosplit::AutoSplit, alternatives: &[crate::synth::autosplit::Candidate]) -> String {
    use crate::synth::autosplit::{describe, Cost};
    let mut out = String::new();
    let size = |c: Cost| format!("{} binaries, {} rows", c.binaries, c.rows);
    let count = |n: usize| {
        if n == 1 {
            "1 segment".to_string()
        } else {
            format!("{n} segments")
        }
    };
    let _ = writeln!(out, "automatic split of `{spec}` (L = {length}): {} segments priced", auto.segments_priced);
    let _ = writeln!(out, "rule: fewest binaries in the largest segment's MILP, then fewest segments, then fewest rows in the largest");
    let _ = writeln!(out, "chosen: {}  ({}, largest {})", describe(&auto.plan), count(auto.segments.len()), size(auto.largest()));
    for s in &auto.segments {
        let _ = writeln!(out, "  segment [{},{}]: {}", s.start, s.end, size(s.cost));
    }
    if !alternatives.is_empty() {
        let _ = writeln!(out, "compared with:");
        let width = alternatives.iter().map(|c| c.label.chars().count()).max().unwrap_or(0);
        for c in alternatives {
            let points = c.points.iter().map(u32::to_string).collect::<Vec<_>>().join(",");
            let verdict = match (&c.priced, c.largest()) {
                (Ok(segs), Some(l)) => format!("{}, largest {}", count(segs.len()), size(l)),
                (Err(why), _) => format!("not a candidate: {why}"),
                (Ok(_), None) => "no segments".to_string(),
            };
            let _ = writeln!(out, "  {:<width$}  {points}  ({verdict})", c.label);
        }
    }
    out
}
