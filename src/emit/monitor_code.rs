//! Generated monitors: one dependency-free Rust module, or one C99 header/source
//! pair with no allocation at all, for a spec. Both stream samples through a network
//! of nodes, one per IR node, each emitting its value for step t − d (d = the node's
//! length L) once sample t is in; every buffer is sized from the intervals here, at
//! generation time:
//!
//! - predicate: η(x_t); negation: −v; `&`/`|`: min/max over children, each child
//!   delayed by a ring buffer to the node's delay;
//! - `G`/`F[a,b]`: sliding min/max over the child's stream by van Herk /
//!   Gil-Werman in blocks of w = b − a + 1 (a suffix extremum of the previous
//!   block and a running prefix of this one: about three comparisons per sample
//!   and none that branches on the data, where a monotone deque's loops
//!   mispredict on signals that turn often);
//! - `f U[a,b] g`: sliding-window aggregation of until summaries in a two-stack
//!   queue of capacity b − a + 2, and a sliding min of f over the a steps before it
//!   (O(1) amortised per sample, as in [`crate::monitor::stream`]);
//! - `O`/`H[a,b]` and `f S[a,b] g`: rings of the operands' last b + 1 values,
//!   scanned back from the latest step (O(b) per sample: past windows in
//!   monitored specs are short, and the scan has no state to get wrong).
//!
//! The network runs on robustness (leaf η). Where that is not 0 its sign is the
//! verdict; at a robustness of exactly 0 a second copy starts on truth values
//! (leaf ±1), replayed over the last L + 1 samples (kept in a fixed ring), and
//! runs alongside until L + 1 steps pass without another tie (with past
//! operators it runs from the first sample, as it cannot be replayed): the verdict is
//! always the exact boolean semantics, not `ρ ≥ 0` (as in
//! [`crate::monitor::stream::Stream`]), and a log that ties now and then pays
//! for the second network near its ties only.

use std::fmt::Write;

use crate::ir::{Formula, Term};

use crate::monitor::network::{plan, Op, Plan};

fn lit(v: f64, c: bool) -> String {
    if v == f64::INFINITY {
        if c { "INFINITY".into() } else { "f64::INFINITY".into() }
    } else if v == f64::NEG_INFINITY {
        if c { "(-INFINITY)".into() } else { "f64::NEG_INFINITY".into() }
    } else {
        let s = format!("{v:?}");
        if c || s.contains('.') || s.contains('e') { s } else { format!("{s}.0") }
    }
}

/// η as an expression over `x`, added in [`crate::ir::Affine::eval`]'s order —
/// every coefficient's term left to right (zeros too: they can decide the sign
/// of a zero), then the constant — so that a generated monitor gives the
/// interpreter's values to the bit (`c` chooses C's literals).
fn eta(coeffs: &[f64], constant: f64, c: bool) -> String {
    let terms: Vec<String> = coeffs.iter().enumerate().map(|(j, a)| format!("{} * x[{j}]", lit(*a, c))).collect();
    match terms.is_empty() {
        true => lit(constant, c),
        false => format!("{} + {}", terms.join(" + "), lit(constant, c)),
    }
}

/// A term as an expression over `x`, each operation parenthesised (but the
/// outermost) in [`crate::ir::Term::eval`]'s order, so that the values are the
/// interpreter's to the bit.
fn term(t: &Term, c: bool) -> String {
    fn go(t: &Term, c: bool, top: bool) -> String {
        let e = match t {
            Term::Affine(a) => eta(&a.coeffs, a.constant, c),
            Term::Sum(a, b) => format!("{} + {}", go(a, c, false), go(b, c, false)),
            Term::Scale(k, a) => format!("{} * {}", lit(*k, c), go(a, c, false)),
            Term::Product(a, b, _) => format!("{} * {}", go(a, c, false), go(b, c, false)),
            Term::Abs(a, _) if c => return format!("fabs({})", go(a, c, true)),
            Term::Abs(a, _) => return format!("({}).abs()", go(a, c, true)),
        };
        if top { e } else { format!("({e})") }
    }
    go(t, c, true)
}

/// Memory of the network in f64/index slots, for the documentation comment.
fn slots(p: &Plan) -> usize {
    p.nodes
        .iter()
        .map(|n| match &n.op {
            Op::Nary { children, .. } => children.iter().map(|(_, d)| d + 1).sum::<usize>(),
            Op::Window { a, b, .. } => 2 * (b - a + 1) as usize + 2,
            Op::Until { f, g, a, b } => f.1 + g.1 + 2 + 7 * (b - a + 2) as usize + 2 * (*a as usize + 1),
            Op::Past { b, .. } => *b as usize + 2,
            Op::Since { f, g, b, .. } => f.1 + g.1 + 2 + 2 * (*b as usize + 1) + 1,
            _ => 0,
        } + 2)
        .sum()
}

/// `var >= k`, or the constant `true` when k = 0 (no "always true" warnings).
fn ge_rs(var: &str, k: usize) -> String {
    if k == 0 { "true".into() } else { format!("{var} >= {k}") }
}

fn ge_c(var: &str, k: usize) -> String {
    if k == 0 { "1".into() } else { format!("{var} >= {k}u") }
}

/// Child `c` of node `i` delayed by `dl` steps: declares its delay line `k` (Rust
/// field and initialiser), writes the line's update into `step`, and returns the
/// expression for the delayed value.
fn delayed_rs(i: usize, k: usize, c: usize, dl: usize, fields: &mut String, init: &mut String, step: &mut String) -> String {
    if dl == 0 {
        return format!("self.v[{c}]");
    }
    let len = dl + 1;
    let _ = writeln!(fields, "    n{i}_line{k}: [f64; {len}],\n    n{i}_pos{k}: usize,");
    let _ = writeln!(init, "            n{i}_line{k}: [0.0; {len}], n{i}_pos{k}: 0,");
    let _ = writeln!(step, "        if self.ok[{c}] {{ self.n{i}_pos{k} = (self.n{i}_pos{k} + 1) % {len}; self.n{i}_line{k}[self.n{i}_pos{k}] = self.v[{c}]; }}");
    format!("self.n{i}_line{k}[(self.n{i}_pos{k} + 1) % {len}]")
}

/// [`delayed_rs`] for C (the struct is zeroed, so no initialiser).
fn delayed_c(i: usize, k: usize, c: usize, dl: usize, fields: &mut String, step: &mut String) -> String {
    if dl == 0 {
        return format!("net->v[{c}]");
    }
    let len = dl + 1;
    let _ = writeln!(fields, "    double n{i}_line{k}[{len}]; size_t n{i}_pos{k};");
    let _ = writeln!(step, "    if (net->ok[{c}]) {{ net->n{i}_pos{k} = (net->n{i}_pos{k} + 1) % {len}; net->n{i}_line{k}[net->n{i}_pos{k}] = net->v[{c}]; }}");
    format!("net->n{i}_line{k}[(net->n{i}_pos{k} + 1) % {len}]")
}

/// The Rust module. `states` names the sample's components in order.
pub fn rust(f: &Formula, spec: &str, states: &[String]) -> String {
    let p = plan(f);
    let n = p.nodes.len();
    let root = n - 1;
    let mut fields = String::new();
    let mut init = String::new();
    let mut step = String::new();
    for (i, node) in p.nodes.iter().enumerate() {
        let d = node.delay;
        match &node.op {
            Op::Const(v) => {
                let _ = writeln!(step, "        self.v[{i}] = if boolean {{ if {} > 0.0 {{ 1.0 }} else {{ -1.0 }} }} else {{ {} }}; self.ok[{i}] = true;", lit(*v, false), lit(*v, false));
            }
            Op::Pred { coeffs, constant } => {
                let e = eta(coeffs, *constant, false);
                let _ = writeln!(step, "        {{ let eta: f64 = {e}; self.v[{i}] = if boolean {{ if eta >= 0.0 {{ 1.0 }} else {{ -1.0 }} }} else {{ eta }}; self.ok[{i}] = true; }}");
            }
            Op::Term(t) => {
                let e = term(t, false);
                let _ = writeln!(step, "        {{ let eta: f64 = {e}; self.v[{i}] = if boolean {{ if eta >= 0.0 {{ 1.0 }} else {{ -1.0 }} }} else {{ eta }}; self.ok[{i}] = true; }}");
            }
            Op::Not(c) => {
                let _ = writeln!(step, "        self.v[{i}] = -self.v[{c}]; self.ok[{i}] = self.ok[{c}];");
            }
            Op::Nary { is_min, children } => {
                let (fold, start) = if *is_min { ("min", "f64::INFINITY") } else { ("max", "f64::NEG_INFINITY") };
                let _ = writeln!(step, "        {{ let mut acc = {start};");
                for (k, (c, dl)) in children.iter().enumerate() {
                    let val = delayed_rs(i, k, *c, *dl, &mut fields, &mut init, &mut step);
                    let _ = writeln!(step, "          acc = acc.{fold}({val});");
                }
                let _ = writeln!(step, "          self.v[{i}] = acc; self.ok[{i}] = {}; }}", ge_rs("t", d));
            }
            Op::Window { is_min, child, a, b } => {
                // Van Herk / Gil-Werman: the child's values in blocks of w; the
                // window ending at s is the suffix extremum of the previous block
                // from s − w + 1 on, then the prefix extremum of this block up to
                // s. Branch-free per sample, and ties go to the latest value, as
                // in the interpreter.
                let w = (b - a + 1) as usize;
                let (lt, inf) = if *is_min { ("<", "f64::INFINITY") } else { (">", "f64::NEG_INFINITY") };
                let _ = writeln!(fields, "    n{i}_buf: [f64; {w}],\n    n{i}_suf: [f64; {w1}],\n    n{i}_pre: f64,\n    n{i}_pos: usize,", w1 = w + 1);
                let _ = writeln!(init, "            n{i}_buf: [0.0; {w}], n{i}_suf: [{inf}; {w1}], n{i}_pre: 0.0, n{i}_pos: 0,", w1 = w + 1);
                let _ = writeln!(
                    step,
                    "        if self.ok[{child}] {{
            let s = t - {cd};
            let val = self.v[{child}];
            let pos = self.n{i}_pos;
            self.n{i}_buf[pos] = val;
            self.n{i}_pre = if pos == 0 || !(self.n{i}_pre {lt} val) {{ val }} else {{ self.n{i}_pre }};
            let older = self.n{i}_suf[pos + 1];
            self.v[{i}] = if older {lt} self.n{i}_pre {{ older }} else {{ self.n{i}_pre }};
            self.ok[{i}] = {full};
            if pos == {wm1} {{
                self.n{i}_suf[{wm1}] = self.n{i}_buf[{wm1}];
                for k in (0..{wm1}).rev() {{
                    let (v, later) = (self.n{i}_buf[k], self.n{i}_suf[k + 1]);
                    self.n{i}_suf[k] = if v {lt} later {{ v }} else {{ later }};
                }}
                self.n{i}_pos = 0;
            }} else {{ self.n{i}_pos = pos + 1; }}
        }} else {{ self.ok[{i}] = false; }}",
                    cd = p.nodes[*child].delay,
                    wm1 = w - 1,
                    full = ge_rs("s", *b as usize)
                );
            }
            Op::Until { f, g, a, b } => {
                // Sliding-window aggregation (see `monitor::stream`): a two-stack
                // queue of until summaries over [k+a, k+b], and the steps that left
                // it, [k, k+a−1], as a sliding min of f.
                let (a, b) = (*a as usize, *b as usize);
                let cap = b - a + 2;
                let h = a + 1;
                let _ = writeln!(
                    fields,
                    "    n{i}_fi: [u64; {cap}], n{i}_ff: [f64; {cap}], n{i}_fm: [f64; {cap}], n{i}_fu: [f64; {cap}], n{i}_fl: usize,\n    n{i}_bi: [u64; {cap}], n{i}_bf: [f64; {cap}], n{i}_bg: [f64; {cap}], n{i}_bl: usize, n{i}_bm: f64, n{i}_bu: f64,"
                );
                // The steps that left the window exist only when it starts after 0.
                if a > 0 {
                    let _ = writeln!(fields, "    n{i}_hi: [u64; {h}], n{i}_hv: [f64; {h}], n{i}_hh: usize, n{i}_hn: usize,");
                }
                let _ = writeln!(
                    init,
                    "            n{i}_fi: [0; {cap}], n{i}_ff: [0.0; {cap}], n{i}_fm: [0.0; {cap}], n{i}_fu: [0.0; {cap}], n{i}_fl: 0,\n            n{i}_bi: [0; {cap}], n{i}_bf: [0.0; {cap}], n{i}_bg: [0.0; {cap}], n{i}_bl: 0, n{i}_bm: f64::INFINITY, n{i}_bu: f64::NEG_INFINITY,"
                );
                if a > 0 {
                    let _ = writeln!(init, "            n{i}_hi: [0; {h}], n{i}_hv: [0.0; {h}], n{i}_hh: 0, n{i}_hn: 0,");
                }
                let aligned: Vec<String> = [f, g].iter().enumerate().map(|(k, (c, dl))| delayed_rs(i, k, *c, *dl, &mut fields, &mut init, &mut step)).collect();
                let dd = d - b;
                let keep = if a > 0 {
                    format!(
                        "while self.n{i}_hn > 0 && self.n{i}_hv[(self.n{i}_hh + self.n{i}_hn - 1) % {h}] >= pf {{ self.n{i}_hn -= 1; }}
                let back = (self.n{i}_hh + self.n{i}_hn) % {h}; self.n{i}_hi[back] = pi; self.n{i}_hv[back] = pf; self.n{i}_hn += 1;"
                    )
                } else {
                    "let _ = (pi, pf);".to_string()
                };
                let hold = if a > 0 {
                    format!(
                        "while self.n{i}_hn > 0 && self.n{i}_hi[self.n{i}_hh] < s - {b} {{ self.n{i}_hh = (self.n{i}_hh + 1) % {h}; self.n{i}_hn -= 1; }}
                let hold = if self.n{i}_hn > 0 {{ self.n{i}_hv[self.n{i}_hh] }} else {{ f64::INFINITY }};"
                    )
                } else {
                    "let hold = f64::INFINITY;".to_string()
                };
                let _ = writeln!(
                    step,
                    "        if {started} {{
            let s = t - {dd};
            let (fv, gv) = ({fa}, {ga});
            let bl = self.n{i}_bl;
            self.n{i}_bi[bl] = s; self.n{i}_bf[bl] = fv; self.n{i}_bg[bl] = gv; self.n{i}_bl = bl + 1;
            self.n{i}_bu = self.n{i}_bu.max(self.n{i}_bm.min(gv.min(fv)));
            self.n{i}_bm = self.n{i}_bm.min(fv);
            if self.n{i}_fl + self.n{i}_bl > {w1} {{
                if self.n{i}_fl == 0 {{
                    let (mut am, mut au) = (f64::INFINITY, f64::NEG_INFINITY);
                    while self.n{i}_bl > 0 {{
                        self.n{i}_bl -= 1;
                        let j = self.n{i}_bl;
                        let (ef, eg) = (self.n{i}_bf[j], self.n{i}_bg[j]);
                        au = eg.min(ef).max(ef.min(au));
                        am = ef.min(am);
                        let fl = self.n{i}_fl;
                        self.n{i}_fi[fl] = self.n{i}_bi[j]; self.n{i}_ff[fl] = ef; self.n{i}_fm[fl] = am; self.n{i}_fu[fl] = au; self.n{i}_fl = fl + 1;
                    }}
                    self.n{i}_bm = f64::INFINITY; self.n{i}_bu = f64::NEG_INFINITY;
                }}
                self.n{i}_fl -= 1;
                let (pi, pf) = (self.n{i}_fi[self.n{i}_fl], self.n{i}_ff[self.n{i}_fl]);
                {keep}
            }}
            if {full} {{
                {hold}
                let (fm, fu) = if self.n{i}_fl > 0 {{ (self.n{i}_fm[self.n{i}_fl - 1], self.n{i}_fu[self.n{i}_fl - 1]) }} else {{ (f64::INFINITY, f64::NEG_INFINITY) }};
                self.v[{i}] = hold.min(fu.max(fm.min(self.n{i}_bu))); self.ok[{i}] = true;
            }} else {{ self.ok[{i}] = false; }}
        }} else {{ self.ok[{i}] = false; }}",
                    fa = aligned[0],
                    ga = aligned[1],
                    started = ge_rs("t", dd),
                    full = ge_rs("s", b),
                    w1 = b - a + 1
                );
            }
            Op::Past { is_min, child, a, b } => {
                // The child's last b + 1 values in a ring; the window [s−b, s−a]
                // scanned from its latest step back (ties go to the earlier step,
                // as in the interpreter), cut at the first sample.
                let len = *b as usize + 1;
                let (pick, inf) = if *is_min { ("<", "f64::INFINITY") } else { (">", "f64::NEG_INFINITY") };
                let _ = writeln!(fields, "    n{i}_buf: [f64; {len}],\n    n{i}_cnt: u64,");
                let _ = writeln!(init, "            n{i}_buf: [0.0; {len}], n{i}_cnt: 0,");
                let _ = writeln!(
                    step,
                    "        if self.ok[{child}] {{
            self.n{i}_buf[(self.n{i}_cnt % {len}) as usize] = self.v[{child}];
            self.n{i}_cnt += 1;
            let mut acc = {inf};
            let mut j = {a}u64;
            while j < {len} && j < self.n{i}_cnt {{
                let v = self.n{i}_buf[((self.n{i}_cnt - 1 - j) % {len}) as usize];
                acc = if acc {pick} v {{ acc }} else {{ v }};
                j += 1;
            }}
            self.v[{i}] = acc; self.ok[{i}] = true;
        }} else {{ self.ok[{i}] = false; }}"
                );
            }
            Op::Since { f, g, a, b } => {
                // The operands' last b + 1 values in rings; from the latest step
                // back, f's running min and, from a steps back on, the best witness.
                let len = *b as usize + 1;
                let _ = writeln!(fields, "    n{i}_f: [f64; {len}],\n    n{i}_g: [f64; {len}],\n    n{i}_cnt: u64,");
                let _ = writeln!(init, "            n{i}_f: [0.0; {len}], n{i}_g: [0.0; {len}], n{i}_cnt: 0,");
                let aligned: Vec<String> = [f, g].iter().enumerate().map(|(k, (c, dl))| delayed_rs(i, k, *c, *dl, &mut fields, &mut init, &mut step)).collect();
                let _ = writeln!(
                    step,
                    "        if {started} {{
            let pos = (self.n{i}_cnt % {len}) as usize;
            self.n{i}_f[pos] = {fa}; self.n{i}_g[pos] = {ga};
            self.n{i}_cnt += 1;
            let (mut hold, mut acc) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut j = 0u64;
            while j < {len} && j < self.n{i}_cnt {{
                let k = ((self.n{i}_cnt - 1 - j) % {len}) as usize;
                hold = hold.min(self.n{i}_f[k]);
                if {from_a} {{ acc = acc.max(self.n{i}_g[k].min(hold)); }}
                j += 1;
            }}
            self.v[{i}] = acc; self.ok[{i}] = true;
        }} else {{ self.ok[{i}] = false; }}",
                    fa = aligned[0],
                    ga = aligned[1],
                    started = ge_rs("t", d),
                    from_a = ge_rs("j", *a as usize),
                );
            }
        }
    }
    let l = p.nodes[root].delay;
    let mut out = String::new();
    let _ = writeln!(out, "//! Monitor for spec `{spec}`, generated by stlc {}. Do not edit.", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(out, "//!");
    let _ = writeln!(out, "//! Samples are `[f64; STATES]` in the order {}. `Monitor::push` takes sample t", states.join(", "));
    let _ = writeln!(out, "//! and returns the verdict for step t − LENGTH once it is decidable (None before).");
    let _ = writeln!(out, "//! Memory is fixed: {} slots per network, two networks, the last LENGTH + 1 samples; no allocation.\n", slots(&p));
    let _ = writeln!(out, "/// Number of state variables in a sample.\npub const STATES: usize = {};", states.len());
    let _ = writeln!(out, "/// L(φ): a step's verdict needs the samples up to LENGTH steps after it.\npub const LENGTH: u64 = {l};");
    let _ = writeln!(out, "/// The formula has past operators: the truth network runs from the first sample on\n/// (a past window reads steps before the one decided, so it cannot start at a tie).\nconst PAST: bool = {};\n", f.has_past());
    out.push_str("/// The verdict for one step.\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct Verdict {\n    pub step: u64,\n    pub robustness: f64,\n    pub satisfied: bool,\n}\n\n");
    let _ = writeln!(out, "#[derive(Clone)]\nstruct Net {{\n    v: [f64; {n}],\n    ok: [bool; {n}],\n{fields}}}\n");
    let _ = writeln!(out, "impl Net {{\n    fn new() -> Self {{\n        Net {{\n            v: [0.0; {n}], ok: [false; {n}],\n{init}        }}\n    }}\n");
    let _ = writeln!(out, "    #[allow(unused_variables, clippy::all)]\n    fn step(&mut self, t: u64, x: &[f64; STATES], boolean: bool) -> Option<f64> {{\n{step}        if self.ok[{root}] {{ Some(self.v[{root}]) }} else {{ None }}\n    }}\n}}\n");
    out.push_str("/// The streaming monitor.\n#[derive(Clone)]\npub struct Monitor {\n    t: u64,\n    robustness: Net,\n    /// The truth network, once a robustness of exactly 0 needed it, and the step its own step 0 is.\n    truth: Net,\n    truth_base: Option<u64>,\n    /// The last step whose robustness was exactly 0: the truth network stops LENGTH + 1 steps after it.\n    last_tie: u64,\n    /// The last LENGTH + 1 samples, by t modulo LENGTH + 1.\n    recent: [[f64; STATES]; LENGTH as usize + 1],\n}\n\n");
    out.push_str("impl Default for Monitor {\n    fn default() -> Self {\n        Self::new()\n    }\n}\n\n");
    out.push_str("impl Monitor {\n    /// A monitor before its first sample.\n    pub fn new() -> Self {\n        Monitor { t: 0, robustness: Net::new(), truth: Net::new(), truth_base: if PAST { Some(0) } else { None }, last_tie: 0, recent: [[0.0; STATES]; LENGTH as usize + 1] }\n    }\n\n");
    out.push_str("    /// Take the next sample; the verdict of the step that became decidable, if any.\n    pub fn push(&mut self, x: &[f64; STATES]) -> Option<Verdict> {\n        let t = self.t;\n        self.t += 1;\n        self.recent[(t % (LENGTH + 1)) as usize] = *x;\n        let r = self.robustness.step(t, x, false);\n        let b = match self.truth_base {\n            Some(base) => self.truth.step(t - base, x, true),\n            None => None,\n        };\n        let robustness = r?;\n        let step = t - LENGTH;\n        if robustness == 0.0 {\n            self.last_tie = step;\n        }\n        let satisfied = match b {\n            Some(truth) => truth > 0.0,\n            None if robustness != 0.0 => robustness > 0.0,\n            None => self.start_truth(step),\n        };\n        // Long after the last tie the truth network is not needed: a later tie restarts it.\n        if !PAST && self.truth_base.is_some() && step - self.last_tie > LENGTH {\n            self.truth_base = None;\n        }\n        Some(Verdict { step, robustness, satisfied })\n    }\n\n");
    out.push_str("    /// Start the truth network at `step` on the samples since then; its verdict for `step`.\n    fn start_truth(&mut self, step: u64) -> bool {\n        self.truth = Net::new();\n        self.truth_base = Some(step);\n        let mut verdict = None;\n        for i in 0..=LENGTH {\n            let x = self.recent[((step + i) % (LENGTH + 1)) as usize];\n            verdict = self.truth.step(i, &x, true);\n        }\n        verdict.is_some_and(|v| v > 0.0)\n    }\n}\n");
    out
}

/// The C99 pair: (header, source). `name` prefixes every symbol (`NAME_init`,
/// `NAME_push`); `header_name` is what the source includes.
pub fn c(f: &Formula, spec: &str, states: &[String], name: &str, header_name: &str) -> (String, String) {
    let p = plan(f);
    let n = p.nodes.len();
    let root = n - 1;
    let l = p.nodes[root].delay;
    let mut fields = String::new();
    let mut step = String::new();
    // Fields whose start value is not zero.
    let mut net_init = String::new();
    for (i, node) in p.nodes.iter().enumerate() {
        let d = node.delay;
        match &node.op {
            Op::Const(v) => {
                let _ = writeln!(step, "    net->v[{i}] = boolean ? ({} > 0 ? 1.0 : -1.0) : {}; net->ok[{i}] = 1;", lit(*v, true), lit(*v, true));
            }
            Op::Pred { coeffs, constant } => {
                let e = eta(coeffs, *constant, true);
                let _ = writeln!(step, "    {{ double eta = {e}; net->v[{i}] = boolean ? (eta >= 0.0 ? 1.0 : -1.0) : eta; net->ok[{i}] = 1; }}");
            }
            Op::Term(t) => {
                let e = term(t, true);
                let _ = writeln!(step, "    {{ double eta = {e}; net->v[{i}] = boolean ? (eta >= 0.0 ? 1.0 : -1.0) : eta; net->ok[{i}] = 1; }}");
            }
            Op::Not(c) => {
                let _ = writeln!(step, "    net->v[{i}] = -net->v[{c}]; net->ok[{i}] = net->ok[{c}];");
            }
            Op::Nary { is_min, children } => {
                let (fold, start) = if *is_min { ("stl_min", "INFINITY") } else { ("stl_max", "(-INFINITY)") };
                let _ = writeln!(step, "    {{ double acc = {start};");
                for (k, (c, dl)) in children.iter().enumerate() {
                    let val = delayed_c(i, k, *c, *dl, &mut fields, &mut step);
                    let _ = writeln!(step, "      acc = {fold}(acc, {val});");
                }
                let _ = writeln!(step, "      net->v[{i}] = acc; net->ok[{i}] = {}; }}", ge_c("t", d));
            }
            Op::Window { is_min, child, a, b } => {
                // Van Herk / Gil-Werman, as in the Rust module. stl_min(a, b) is
                // `a < b ? a : b`: b, the later value, on ties.
                let w = (b - a + 1) as usize;
                let (pick, inf) = if *is_min { ("stl_min", "INFINITY") } else { ("stl_max", "(-INFINITY)") };
                let _ = writeln!(fields, "    double n{i}_buf[{w}], n{i}_suf[{w1}], n{i}_pre; size_t n{i}_pos;", w1 = w + 1);
                let _ = writeln!(net_init, "    net->n{i}_suf[{w}] = {inf};");
                let _ = writeln!(
                    step,
                    "    if (net->ok[{child}]) {{
        uint64_t s = t - {cd}u;
        double val = net->v[{child}], older;
        size_t pos = net->n{i}_pos;
        net->n{i}_buf[pos] = val;
        net->n{i}_pre = pos == 0 ? val : {pick}(net->n{i}_pre, val);
        older = net->n{i}_suf[pos + 1];
        net->v[{i}] = {pick}(older, net->n{i}_pre);
        net->ok[{i}] = {full};
        (void)s;
        if (pos == {wm1}u) {{
            size_t k = {wm1}u;
            net->n{i}_suf[k] = net->n{i}_buf[k];
            while (k-- > 0) net->n{i}_suf[k] = {pick}(net->n{i}_buf[k], net->n{i}_suf[k + 1]);
            net->n{i}_pos = 0;
        }} else net->n{i}_pos = pos + 1;
    }} else net->ok[{i}] = 0;",
                    cd = p.nodes[*child].delay,
                    wm1 = w - 1,
                    full = ge_c("s", *b as usize)
                );
            }
            Op::Until { f, g, a, b } => {
                // As in the Rust module: a two-stack queue of until summaries.
                let (a, b) = (*a as usize, *b as usize);
                let cap = b - a + 2;
                let h = a + 1;
                let _ = writeln!(
                    fields,
                    "    uint64_t n{i}_fi[{cap}]; double n{i}_ff[{cap}], n{i}_fm[{cap}], n{i}_fu[{cap}]; size_t n{i}_fl;\n    uint64_t n{i}_bi[{cap}]; double n{i}_bf[{cap}], n{i}_bg[{cap}]; size_t n{i}_bl; double n{i}_bm, n{i}_bu;\n    uint64_t n{i}_hi[{h}]; double n{i}_hv[{h}]; size_t n{i}_hh, n{i}_hn;"
                );
                let _ = writeln!(net_init, "    net->n{i}_bm = INFINITY; net->n{i}_bu = -INFINITY;");
                let aligned: Vec<String> = [f, g].iter().enumerate().map(|(k, (c, dl))| delayed_c(i, k, *c, *dl, &mut fields, &mut step)).collect();
                let dd = d - b;
                let keep = if a > 0 {
                    format!(
                        "while (net->n{i}_hn > 0 && net->n{i}_hv[(net->n{i}_hh + net->n{i}_hn - 1) % {h}] >= pf) net->n{i}_hn--;
                {{ size_t back = (net->n{i}_hh + net->n{i}_hn) % {h}; net->n{i}_hi[back] = pi; net->n{i}_hv[back] = pf; net->n{i}_hn++; }}"
                    )
                } else {
                    "(void)pi; (void)pf;".to_string()
                };
                let hold = if a > 0 {
                    format!(
                        "while (net->n{i}_hn > 0 && net->n{i}_hi[net->n{i}_hh] < s - {b}u) {{ net->n{i}_hh = (net->n{i}_hh + 1) % {h}; net->n{i}_hn--; }}
                hold = net->n{i}_hn > 0 ? net->n{i}_hv[net->n{i}_hh] : INFINITY;"
                    )
                } else {
                    "hold = INFINITY;".to_string()
                };
                let _ = writeln!(
                    step,
                    "    if ({started}) {{
        uint64_t s = t - {dd}u;
        double fv = {fa}, gv = {ga};
        size_t bl = net->n{i}_bl;
        net->n{i}_bi[bl] = s; net->n{i}_bf[bl] = fv; net->n{i}_bg[bl] = gv; net->n{i}_bl = bl + 1;
        net->n{i}_bu = stl_max(net->n{i}_bu, stl_min(net->n{i}_bm, stl_min(gv, fv)));
        net->n{i}_bm = stl_min(net->n{i}_bm, fv);
        if (net->n{i}_fl + net->n{i}_bl > {w1}u) {{
            uint64_t pi; double pf;
            if (net->n{i}_fl == 0) {{
                double am = INFINITY, au = -INFINITY;
                while (net->n{i}_bl > 0) {{
                    size_t j = --net->n{i}_bl, fl = net->n{i}_fl;
                    double ef = net->n{i}_bf[j], eg = net->n{i}_bg[j];
                    au = stl_max(stl_min(eg, ef), stl_min(ef, au));
                    am = stl_min(ef, am);
                    net->n{i}_fi[fl] = net->n{i}_bi[j]; net->n{i}_ff[fl] = ef; net->n{i}_fm[fl] = am; net->n{i}_fu[fl] = au; net->n{i}_fl = fl + 1;
                }}
                net->n{i}_bm = INFINITY; net->n{i}_bu = -INFINITY;
            }}
            net->n{i}_fl--;
            pi = net->n{i}_fi[net->n{i}_fl]; pf = net->n{i}_ff[net->n{i}_fl];
            {keep}
        }}
        if ({full}) {{
            double hold, fm = INFINITY, fu = -INFINITY;
            {hold}
            if (net->n{i}_fl > 0) {{ fm = net->n{i}_fm[net->n{i}_fl - 1]; fu = net->n{i}_fu[net->n{i}_fl - 1]; }}
            net->v[{i}] = stl_min(hold, stl_max(fu, stl_min(fm, net->n{i}_bu))); net->ok[{i}] = 1;
        }} else net->ok[{i}] = 0;
    }} else net->ok[{i}] = 0;",
                    fa = aligned[0],
                    ga = aligned[1],
                    started = ge_c("t", dd),
                    full = ge_c("s", b),
                    w1 = b - a + 1
                );
            }
            Op::Past { is_min, child, a, b } => {
                // As in the Rust module: a ring of the child's last b + 1 values.
                let len = *b as usize + 1;
                let (pick, inf) = if *is_min { ("stl_min", "INFINITY") } else { ("stl_max", "(-INFINITY)") };
                let _ = writeln!(fields, "    double n{i}_buf[{len}]; uint64_t n{i}_cnt;");
                let _ = writeln!(
                    step,
                    "    if (net->ok[{child}]) {{
        double acc = {inf};
        uint64_t j;
        net->n{i}_buf[net->n{i}_cnt % {len}u] = net->v[{child}];
        net->n{i}_cnt++;
        for (j = {a}u; j < {len}u && j < net->n{i}_cnt; j++) acc = {pick}(acc, net->n{i}_buf[(net->n{i}_cnt - 1 - j) % {len}u]);
        net->v[{i}] = acc; net->ok[{i}] = 1;
    }} else net->ok[{i}] = 0;"
                );
            }
            Op::Since { f, g, a, b } => {
                // As in the Rust module: rings of both operands' last b + 1 values.
                let len = *b as usize + 1;
                let _ = writeln!(fields, "    double n{i}_f[{len}], n{i}_g[{len}]; uint64_t n{i}_cnt;");
                let aligned: Vec<String> = [f, g].iter().enumerate().map(|(k, (c, dl))| delayed_c(i, k, *c, *dl, &mut fields, &mut step)).collect();
                let _ = writeln!(
                    step,
                    "    if ({started}) {{
        double hold = INFINITY, acc = -INFINITY;
        uint64_t j;
        size_t pos = (size_t)(net->n{i}_cnt % {len}u);
        net->n{i}_f[pos] = {fa}; net->n{i}_g[pos] = {ga};
        net->n{i}_cnt++;
        for (j = 0; j < {len}u && j < net->n{i}_cnt; j++) {{
            size_t k = (size_t)((net->n{i}_cnt - 1 - j) % {len}u);
            hold = stl_min(hold, net->n{i}_f[k]);
            if ({from_a}) acc = stl_max(acc, stl_min(net->n{i}_g[k], hold));
        }}
        net->v[{i}] = acc; net->ok[{i}] = 1;
    }} else net->ok[{i}] = 0;",
                    fa = aligned[0],
                    ga = aligned[1],
                    started = ge_c("t", d),
                    from_a = ge_c("j", *a as usize),
                );
            }
        }
    }
    let up = name.to_uppercase();
    let mut h = String::new();
    let _ = writeln!(h, "/* Monitor for spec `{spec}`, generated by stlc {}. Do not edit.", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(h, " *\n * Samples are double[{up}_STATES] in the order {}.", states.join(", "));
    let _ = writeln!(h, " * {name}_push takes sample t and, once step t - {up}_LENGTH is decidable, writes its");
    let _ = writeln!(h, " * verdict and returns 1 (0 before). Fixed memory ({} slots per network, two", slots(&p));
    let _ = writeln!(h, " * networks, the last {up}_LENGTH + 1 samples), no allocation: a {name}_monitor can live");
    let _ = writeln!(h, " * on the stack or in static storage. The truth network starts only at the first");
    let _ = writeln!(h, " * robustness of exactly 0 (from the first sample with past operators); elsewhere");
    let _ = writeln!(h, " * the verdict is the robustness's sign.");
    let _ = writeln!(h, " * Its values equal `stlc monitor`'s to the bit when the compiler keeps IEEE");
    let _ = writeln!(h, " * arithmetic as written: no -ffast-math, and no fused multiply-add contraction");
    let _ = writeln!(h, " * (GCC contracts by default where the target has FMA: use -ffp-contract=off). */");
    let _ = writeln!(h, "#ifndef {up}_H\n#define {up}_H\n\n#include <stddef.h>\n#include <stdint.h>\n");
    let _ = writeln!(h, "#define {up}_STATES {}\n#define {up}_LENGTH {l}u\n/* Past operators: the truth network runs from the first sample on. */\n#define {up}_PAST {}\n", states.len(), u8::from(f.has_past()));
    let _ = writeln!(h, "typedef struct {{\n    uint64_t step;\n    double robustness;\n    int satisfied;\n}} {name}_verdict;\n");
    let _ = writeln!(h, "typedef struct {{\n    double v[{n}];\n    unsigned char ok[{n}];\n{fields}}} {name}_net;\n");
    let _ = writeln!(h, "typedef struct {{\n    uint64_t t;\n    {name}_net robustness, truth;\n    int truth_on;\n    uint64_t truth_base, last_tie;\n    double recent[{up}_LENGTH + 1][{up}_STATES];\n}} {name}_monitor;\n");
    let _ = writeln!(h, "void {name}_init({name}_monitor *m);\nint {name}_push({name}_monitor *m, const double x[{up}_STATES], {name}_verdict *out);\n\n#endif");
    let mut c = String::new();
    let _ = writeln!(c, "/* Generated by stlc {}. Do not edit. */\n#include \"{header_name}\"\n#include <math.h>\n#include <string.h>\n\n/* Plain comparisons: samples are finite, so fmin/fmax's NaN rules are not needed. */\nstatic inline double stl_min(double a, double b) {{ return a < b ? a : b; }}\nstatic inline double stl_max(double a, double b) {{ return a > b ? a : b; }}\n", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(c, "static int {name}_step({name}_net *net, uint64_t t, const double *x, int boolean) {{\n    (void)t; (void)x; (void)boolean;\n{step}    return net->ok[{root}];\n}}\n");
    let _ = writeln!(c, "static void {name}_net_init({name}_net *net) {{\n    (void)net;\n{net_init}}}\n");
    let _ = writeln!(c, "void {name}_init({name}_monitor *m) {{\n    memset(m, 0, sizeof *m);\n    {name}_net_init(&m->robustness);\n    {name}_net_init(&m->truth);\n    m->truth_on = {up}_PAST;\n}}\n");
    let _ = writeln!(
        c,
        "int {name}_push({name}_monitor *m, const double x[{up}_STATES], {name}_verdict *out) {{\n    uint64_t t = m->t++;\n    memcpy(m->recent[t % ({up}_LENGTH + 1)], x, sizeof m->recent[0]);\n    int r = {name}_step(&m->robustness, t, x, 0);\n    int b = m->truth_on ? {name}_step(&m->truth, t - m->truth_base, x, 1) : 0;\n    if (!r) return 0;\n    out->step = t - {up}_LENGTH;\n    out->robustness = m->robustness.v[{root}];\n    if (out->robustness == 0) m->last_tie = out->step;\n    if (b) {{\n        out->satisfied = m->truth.v[{root}] > 0;\n    }} else if (out->robustness != 0) {{\n        out->satisfied = out->robustness > 0;\n    }} else {{\n        /* An exact tie with the truth network off: start it on the samples since this step. */\n        memset(&m->truth, 0, sizeof m->truth);\n        {name}_net_init(&m->truth);\n        m->truth_on = 1;\n        m->truth_base = out->step;\n        int decided = 0;\n        for (uint64_t i = 0; i <= {up}_LENGTH; i++) decided = {name}_step(&m->truth, i, m->recent[(out->step + i) % ({up}_LENGTH + 1)], 1);\n        out->satisfied = decided && m->truth.v[{root}] > 0;\n    }}\n    /* Long after the last tie the truth network is not needed: a later tie restarts it. */\n    if (!{up}_PAST && m->truth_on && out->step - m->last_tie > {up}_LENGTH) m->truth_on = 0;\n    return 1;\n}}"
    );
    (h, c)
}
