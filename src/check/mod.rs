//! The checker: AST → [`Program`] of checked models and specs in IR form.
//!
//! Name resolution (one namespace for models, regions, formulas and specs; a name
//! must be defined before it is used), models ([`model`]), formulas to IR with
//! names inlined ([`lower`]), the formula length and horizon limit, fragment
//! classification ([`fragment`]) and `split` declarations ([`split`]).

pub mod affine;
pub mod fragment;
pub mod lower;
pub mod model;
pub mod split;

use std::collections::HashMap;

use crate::diagnostics::{codes, Diagnostic};
use crate::ir;
use crate::syntax::ast;
use crate::span::Span;
pub use fragment::{Class, Conjunct, FragmentConjunct, FragmentSpec, Shape};
pub use model::{Model, Plant};
pub use split::{SplitPlan, SplitRequest};

/// Explicit limits, so that a huge horizon is an error rather than an
/// out-of-memory later in the pipeline.
#[derive(Debug, Clone)]
pub struct Limits {
    /// Largest time bound and formula length, in steps.
    pub max_horizon: u32,
    /// Largest formula, in IR nodes, once names are inlined.
    pub max_nodes: usize,
    /// Largest MILP a synthesis job may build, in constraint entries (an upper
    /// bound computed from the formula before anything is allocated).
    pub max_milp_entries: u64,
    /// Largest memory a monitor may hold, in buffered values (window blocks,
    /// delay lines and the last L samples).
    pub max_monitor_values: u64,
}

impl Limits {
    /// The default horizon limit, in steps.
    pub const DEFAULT_HORIZON: u32 = 100_000;
    /// The default MILP limit: 2·10⁷ entries, about 320 MB.
    pub const DEFAULT_MILP_ENTRIES: u64 = 20_000_000;
    /// The default monitor limit: 10⁷ values, about 160 MB.
    pub const DEFAULT_MONITOR_VALUES: u64 = 10_000_000;
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_horizon: Limits::DEFAULT_HORIZON,
            max_nodes: 1_000_000,
            max_milp_entries: Limits::DEFAULT_MILP_ENTRIES,
            max_monitor_values: Limits::DEFAULT_MONITOR_VALUES,
        }
    }
}

/// What a top-level name refers to.
#[derive(Debug, Clone, Copy)]
pub enum NameKind<'a> {
    /// A model.
    Model(&'a ast::Model),
    /// A region.
    Region(&'a ast::Definition),
    /// A named formula.
    Formula(&'a ast::Definition),
    /// A spec.
    Spec(&'a ast::SpecDef),
}

impl NameKind<'_> {
    /// `model`, `region`, `formula` or `spec`, for messages.
    pub fn describe(&self) -> &'static str {
        match self {
            NameKind::Model(_) => "model",
            NameKind::Region(_) => "region",
            NameKind::Formula(_) => "formula",
            NameKind::Spec(_) => "spec",
        }
    }
}

/// One entry of the namespace.
#[derive(Debug, Clone, Copy)]
pub struct NameEntry<'a> {
    /// What the name refers to.
    pub kind: NameKind<'a>,
    /// Index of the declaring item in the file.
    pub position: usize,
    /// Where it is defined.
    pub span: Span,
}

/// The file's top-level names.
/// The file's one namespace of models, regions, formulas and specs.
pub struct Names<'a> {
    map: HashMap<&'a str, NameEntry<'a>>,
}

impl<'a> Names<'a> {
    /// Every top-level name of `file`; a name defined twice is reported in `diags`.
    pub fn collect(file: &'a ast::File, diags: &mut Vec<Diagnostic>) -> Self {
        let mut map: HashMap<&'a str, NameEntry<'a>> = HashMap::new();
        for (position, item) in file.items.iter().enumerate() {
            let (name, kind) = match item {
                ast::Item::Model(m) => (&m.name, NameKind::Model(m)),
                ast::Item::Region(d) => (&d.name, NameKind::Region(d)),
                ast::Item::Formula(d) => (&d.name, NameKind::Formula(d)),
                ast::Item::Spec(s) => (&s.name, NameKind::Spec(s)),
                ast::Item::Split(_) => continue,
            };
            if let Some(first) = map.get(name.node.as_str()) {
                diags.push(
                    Diagnostic::new(codes::NAME_DUPLICATE, name.span, format!("`{}` is defined twice", name.node))
                        .label(format!("{} `{}` defined again here", kind.describe(), name.node))
                        .with_secondary(first.span, format!("first defined here as a {}", first.kind.describe()))
                        .help("rename one of them"),
                );
                continue;
            }
            map.insert(name.node.as_str(), NameEntry { kind, position, span: name.span });
        }
        Names { map }
    }

    /// The entry for `name`.
    pub fn get(&self, name: &str) -> Option<&NameEntry<'a>> {
        self.map.get(name)
    }

    /// The defined name closest to a misspelt one, if any is close.
    pub fn suggest(&self, name: &str) -> Option<&'a str> {
        let mut best: Option<(usize, &str)> = None;
        for (k, e) in &self.map {
            if !matches!(e.kind, NameKind::Region(_) | NameKind::Formula(_)) {
                continue;
            }
            let d = edit_distance(&name.to_lowercase(), &k.to_lowercase());
            if d <= (name.len().max(2) / 3).max(1) && best.is_none_or(|(bd, bk)| (d, *k) < (bd, bk)) {
                best = Some((d, k));
            }
        }
        best.map(|(_, k)| k)
    }
}

/// Optimal-string-alignment distance: edits, with a swap of neighbours counting one.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

/// At most this many alternatives (see [`Spec::alternatives`]): each is a
/// modular synthesis of its own.
pub const MAX_ALTERNATIVES: usize = 16;

/// A checked spec.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The spec's name.
    pub name: String,
    /// Where the name is written.
    pub name_span: Span,
    /// The whole spec declaration.
    pub span: Span,
    /// Index into [`Program::models`].
    pub model: usize,
    /// The formula with names inlined.
    pub formula: ir::Formula,
    /// L(φ).
    pub length: u32,
    /// Its top-level conjuncts, classified.
    pub conjuncts: Vec<Conjunct>,
    /// The file's `split` declaration for this spec, validated (fragment specs only).
    pub split: Option<SplitPlan>,
    /// The `split` declaration as written, validated or not.
    pub split_request: Option<SplitRequest>,
}

impl Spec {
    /// In the safety/progress/target fragment: every conjunct has a class.
    pub fn in_fragment(&self) -> bool {
        self.conjuncts.iter().all(|c| !matches!(c.class, Class::General { .. }))
    }

    /// How many conjuncts of each class: `2 safety, 1 progress, 1 target`
    /// (and `, 1 until`, `, 1 response` when there are such).
    pub fn class_counts(&self) -> String {
        let count = |k: &str| self.conjuncts.iter().filter(|c| c.kind_name() == k).count();
        let extra: String = ["until", "response"].iter().map(|k| (k, count(k))).filter(|(_, n)| *n > 0).map(|(k, n)| format!(", {n} {k}")).collect();
        format!("{} safety, {} progress, {} target{extra}", count("safety"), count("progress"), count("target"))
    }

    /// The typed view of a spec in the fragment, for an operation that needs it
    /// (`operation` names it in the diagnostic); otherwise a diagnostic naming the
    /// first conjunct outside the fragment and why.
    pub fn fragment(&self, operation: &str) -> Result<FragmentSpec<'_>, Diagnostic> {
        FragmentSpec::new(self).map_err(|(c, reason)| {
            Diagnostic::new(
                codes::SPLIT_OUTSIDE_FRAGMENT,
                c.formula.span,
                format!("{operation} needs a spec in the safety/progress/target fragment; `{}` is outside it", self.name),
            )
            .label(format!("this conjunct is not safety, progress or target: {reason}"))
            .help("conjuncts must read G[a,b] γ, G[a,b] F[0,c] γ or F[a,b] G[0,c] γ with γ free of temporal operators; monitoring and monolithic synthesis accept any formula")
        })
    }

    /// A spec outside the fragment whose top-level disjunctions, distributed
    /// over the other conjuncts, make specs in it: `G SAFE & (A | B)` is
    /// `(G SAFE & A) | (G SAFE & B)`. Each alternative implies the spec, keeps its
    /// length (so a trajectory of one is a trajectory of the spec) and has no
    /// split of its own; those outside the fragment, and more than
    /// [`MAX_ALTERNATIVES`] in all, are left out. Empty for a spec in the
    /// fragment or without such disjunctions.
    pub fn alternatives(&self) -> Vec<Spec> {
        if self.in_fragment() {
            return Vec::new();
        }
        let mut options: Vec<Vec<ir::Formula>> = vec![Vec::new()];
        for c in self.formula.conjuncts() {
            // A temporal-free disjunction is a safety γ already: not split.
            fn disjuncts(f: &ir::Formula) -> Vec<&ir::Formula> {
                match &f.kind {
                    ir::Kind::Or(items) => items.iter().flat_map(disjuncts).collect(),
                    _ => vec![f],
                }
            }
            let choices = if c.is_boolean() { vec![c] } else { disjuncts(c) };
            if options.len() * choices.len() > MAX_ALTERNATIVES {
                return Vec::new();
            }
            options = options.iter().flat_map(|o| choices.iter().map(move |f| [o.clone(), vec![(*f).clone()]].concat())).collect();
        }
        if options.len() < 2 {
            return Vec::new();
        }
        options
            .into_iter()
            .enumerate()
            .map(|(i, items)| {
                let formula = ir::Formula::and(items.iter().flat_map(|f| f.conjuncts()).cloned().collect(), self.formula.span);
                let conjuncts = fragment::classify(&formula);
                Spec { name: format!("{}#{}", self.name, i + 1), name_span: self.name_span, span: self.span, model: self.model, formula, length: self.length, conjuncts, split: None, split_request: None }
            })
            .filter(Spec::in_fragment)
            .collect()
    }

    /// Span of the `split` declaration, if the file has one for this spec.
    pub fn split_span(&self) -> Option<Span> {
        self.split_request.as_ref().map(|r| r.at)
    }
}

/// Everything the checker produced, with the diagnostics. Items with errors are
/// left out, so later stages only see checked data.
#[derive(Debug, Clone, Default)]
pub struct Program {
    /// The checked models.
    pub models: Vec<Model>,
    /// The checked specs.
    pub specs: Vec<Spec>,
    /// Regions lowered for a model (by a spec that uses them, or for the only model).
    pub regions: Vec<Region>,
}

/// A region's set of states, for a model.
#[derive(Debug, Clone)]
pub struct Region {
    /// The region's name.
    pub name: String,
    /// Index of the model it was lowered for, into [`Program::models`].
    pub model: usize,
    /// The region as a formula over that model's states.
    pub formula: ir::Formula,
}

impl Program {
    /// The spec called `name`.
    pub fn spec(&self, name: &str) -> Option<&Spec> {
        self.specs.iter().find(|s| s.name == name)
    }

    /// The spec `--spec` names (`wanted`), or the only one.
    pub fn select_spec(&self, wanted: Option<&str>) -> Result<&Spec, Diagnostic> {
        let names: Vec<&str> = self.specs.iter().map(|s| s.name.as_str()).collect();
        match wanted {
            Some(n) => self.spec(n).ok_or_else(|| {
                Diagnostic::unlocated(codes::SPEC_NOT_FOUND, format!("no spec `{n}` in the file")).help(format!("its specs are: {}", names.join(", ")))
            }),
            None if self.specs.len() == 1 => Ok(&self.specs[0]),
            None => Err(Diagnostic::unlocated(codes::SPEC_NOT_FOUND, format!("the file has several specs ({})", names.join(", "))).help_asking("choose one", crate::diagnostics::Setting::Spec)),
        }
    }

    /// The model `spec` is for.
    pub fn model_of(&self, spec: &Spec) -> &Model {
        &self.models[spec.model]
    }
}

/// The checker's result: the program and every diagnostic.
pub struct Checked {
    /// What checked without errors.
    pub program: Program,
    /// Errors, in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    /// Any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Check a parsed file.
pub fn check(file: &ast::File, limits: &Limits) -> Checked {
    let mut diags = Vec::new();
    let names = Names::collect(file, &mut diags);
    let mut program = Program::default();
    let mut model_index: HashMap<&str, usize> = HashMap::new();
    for item in &file.items {
        if let ast::Item::Model(m) = item {
            if names.get(&m.name.node).is_some_and(|e| e.span == m.name.span) {
                model_index.insert(m.name.node.as_str(), program.models.len());
                program.models.push(model::check_model(m, &mut diags));
            }
        }
    }
    let mut lowerers: Vec<lower::Lowerer<'_>> = program.models.iter().map(|m| lower::Lowerer::new(&names, m, limits)).collect();
    // With exactly one model, definitions that no spec uses are still checked.
    if lowerers.len() == 1 {
        for item in &file.items {
            if let ast::Item::Region(d) | ast::Item::Formula(d) = item {
                if names.get(&d.name.node).is_some_and(|e| e.span == d.name.span) {
                    lowerers[0].definition(&d.name.node);
                }
            }
        }
    } else {
        for item in &file.items {
            if let ast::Item::Region(d) = item {
                if !lower::is_temporal_free(&d.body) {
                    diags.push(lower::temporal_in_region(&d.body, &d.name.node));
                }
            }
        }
    }
    if !file.items.iter().any(|i| matches!(i, ast::Item::Spec(_))) {
        let end = file.items.last().map_or(0, |i| i.span().end);
        diags.push(
            Diagnostic::new(codes::NO_SPEC, Span::new(end, end), "the file declares no spec")
                .label("nothing to check or compile")
                .help("declare one: `spec NAME = G[0,10] x >= 0;`"),
        );
    }
    let mut specs = Vec::new();
    for (position, item) in file.items.iter().enumerate() {
        let ast::Item::Spec(s) = item else { continue };
        if names.get(&s.name.node).is_none_or(|e| e.span != s.name.span) {
            continue;
        }
        let Some(mi) = resolve_model(s, &names, &model_index, &mut diags) else { continue };
        let Some(formula) = lowerers[mi].spec_body(&s.body, position) else { continue };
        let length = formula.length();
        if length > limits.max_horizon as u64 {
            diags.push(
                Diagnostic::new(codes::HORIZON_LIMIT, s.body.span, format!("spec `{}` has length {length}, beyond the horizon limit of {} steps", s.name.node, limits.max_horizon))
                    .label("L(φ) of this formula is too large")
                    .help("nested temporal operators add their bounds: shorten the intervals"),
            );
            continue;
        }
        let conjuncts = fragment::classify(&formula);
        specs.push(Spec {
            name: s.name.node.clone(),
            name_span: s.name.span,
            span: s.span,
            model: mi,
            formula,
            length: length as u32,
            conjuncts,
            split: None,
            split_request: None,
        });
    }
    for (mi, l) in lowerers.iter().enumerate() {
        for item in &file.items {
            if let ast::Item::Region(d) = item {
                if let Some(f) = l.lowered(&d.name.node) {
                    program.regions.push(Region { name: d.name.node.clone(), model: mi, formula: f.clone() });
                }
            }
        }
    }
    for l in lowerers {
        // Errors reported with an empty message only stop a use of a broken
        // definition; the definition's own error is already in the list.
        diags.extend(l.diags.into_iter().filter(|d| !d.message.is_empty()));
    }
    let mut seen_split: HashMap<String, Span> = HashMap::new();
    for item in &file.items {
        let ast::Item::Split(decl) = item else { continue };
        let Some(spec) = specs.iter_mut().find(|s| s.name == decl.spec.node) else {
            if names.get(&decl.spec.node).is_none_or(|e| !matches!(e.kind, NameKind::Spec(_))) {
                diags.push(
                    Diagnostic::new(codes::SPLIT_UNKNOWN_SPEC, decl.spec.span, format!("split for `{}`, which is not a spec", decl.spec.node))
                        .label("no spec of this name")
                        .help("a split declaration names a spec defined with `spec NAME = ...;`"),
                );
            }
            continue;
        };
        if let Some(first) = seen_split.get(&spec.name) {
            diags.push(
                Diagnostic::new(codes::SPLIT_DUPLICATE, decl.span, format!("spec `{}` has two split declarations", spec.name))
                    .label("second split")
                    .with_secondary(*first, "first split"),
            );
            continue;
        }
        seen_split.insert(spec.name.clone(), decl.span);
        let given = |ns: &[ast::Number]| ns.iter().map(|n| split::Given { value: n.value, span: n.span }).collect();
        let request = SplitRequest { points: given(&decl.points), tau: given(&decl.tau), at: decl.span };
        // The points must fit the spec whatever its class; τ and Lemma 2 only mean
        // something in the fragment. Outside it, lint says the split cannot apply
        // (W0006) and the operations that need one refuse the spec (E0408).
        let validated = match FragmentSpec::new(spec) {
            Ok(fragment) => split::validate(&fragment, &request, limits).map(Some),
            Err(_) => split::check_points(spec.length, &spec.name, spec.name_span, &request.points, request.at, limits).map(|_| None),
        };
        match validated {
            Ok(plan) => spec.split = plan,
            Err(errs) => diags.extend(errs),
        }
        spec.split_request = Some(request);
    }
    program.specs = specs;
    dedup(&mut diags);
    crate::diagnostics::sort(&mut diags);
    Checked { program, diagnostics: diags }
}

fn dedup(diags: &mut Vec<Diagnostic>) {
    let mut seen = std::collections::HashSet::new();
    diags.retain(|d| seen.insert((d.code, d.span(), d.message.clone())));
}

fn resolve_model(s: &ast::SpecDef, names: &Names<'_>, models: &HashMap<&str, usize>, diags: &mut Vec<Diagnostic>) -> Option<usize> {
    match &s.model {
        Some(m) => match models.get(m.node.as_str()) {
            Some(i) => Some(*i),
            None => {
                let mut d = Diagnostic::new(codes::SPEC_MODEL, m.span, format!("`{}` is not a model", m.node));
                d = match names.get(&m.node) {
                    Some(e) => d.label(format!("this is a {}", e.kind.describe())).with_secondary(e.span, "defined here"),
                    None => d.label("no model of this name"),
                };
                diags.push(d.help("declare the model first: `model NAME { state x; }`"));
                None
            }
        },
        None => match models.len() {
            1 => Some(0),
            0 => {
                diags.push(
                    Diagnostic::new(codes::SPEC_MODEL, s.name.span, format!("spec `{}` has no model", s.name.node))
                        .label("the file declares no model")
                        .help("declare the state variables: `model robot { state x, y; }`"),
                );
                None
            }
            _ => {
                let mut names: Vec<&str> = models.keys().copied().collect();
                names.sort();
                diags.push(
                    Diagnostic::new(codes::SPEC_MODEL, s.name.span, format!("spec `{}` does not say which model it is for", s.name.node))
                        .label("the file declares several models")
                        .help(format!("write `spec {} for MODEL = ...;` with one of: {}", s.name.node, names.join(", "))),
                );
                None
            }
        },
    }
}
