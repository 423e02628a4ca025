//! What an editor asks of a `.stl` file, answered in byte offsets: diagnostics,
//! hover, definitions, references, rename, the outline, formatting. The
//! language server (`stlc lsp`) converts positions and speaks the protocol; the
//! answers are here, with no I/O.
//!
//! Names: models, regions, formulas and specs share one namespace; a state or
//! input name belongs to the model that declares it (the first one, when several
//! models declare the same name).

pub mod features;
pub mod position;

use crate::check::{Class, Limits};
use crate::driver::{self, Analysis};
use crate::span::Span;
use crate::syntax::ast::{self, Item, ModelDecl};
use crate::syntax::lexer::{self, Tok};
use crate::syntax::printer;

/// Specs up to this length show their automatic split on hover (a few
/// milliseconds; longer ones take the `--explain` route).
const AUTO_SPLIT_IN_HOVER: u32 = 200;

/// What a name is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EntityKind {
    /// `model NAME { … }`
    Model,
    /// `region NAME = …;`
    Region,
    /// `formula NAME = …;`
    Formula,
    /// `spec NAME … = …;`
    Spec,
    /// A state of the model with this index among the file's models.
    State(usize),
    /// An input of the model with this index.
    Input(usize),
}

/// A named thing of the file.
#[derive(Debug, Clone)]
pub struct Entity {
    /// Its name.
    pub name: String,
    /// What it is.
    pub kind: EntityKind,
    /// Where the name is defined.
    pub definition: Span,
    /// The whole declaration.
    pub declaration: Span,
}

/// A place where a name is written, and what it names.
#[derive(Debug, Clone, Copy)]
pub struct Occurrence {
    /// The name's bytes (for `x'`, without the prime).
    pub span: Span,
    /// Index into [`Document::entities`].
    pub entity: usize,
}

/// One file as the editor sees it.
pub struct Document {
    /// The front end's result, lint warnings included.
    pub analysis: Analysis,
    /// Every named thing, when the file parsed.
    pub entities: Vec<Entity>,
    /// Every written name that resolves, in source order.
    pub occurrences: Vec<Occurrence>,
}

/// A symbol of the outline.
#[derive(Debug, Clone)]
pub struct Symbol {
    /// Its name.
    pub name: String,
    /// A short description (a spec's length, a region's text).
    pub detail: String,
    /// What it is.
    pub kind: EntityKind,
    /// The whole declaration.
    pub span: Span,
    /// The name.
    pub selection: Span,
    /// States and inputs of a model.
    pub children: Vec<Symbol>,
}

/// Analyse `text`: check, lint, and index its names.
pub fn analyse(text: &str, limits: &Limits) -> Document {
    let analysis = driver::analyse(text.as_bytes(), limits, true);
    let (entities, occurrences) = match &analysis.file {
        Some(file) => index(&analysis.source, file),
        None => (Vec::new(), Vec::new()),
    };
    Document { analysis, entities, occurrences }
}

fn index(source: &str, file: &ast::File) -> (Vec<Entity>, Vec<Occurrence>) {
    let mut entities: Vec<Entity> = Vec::new();
    let mut models: Vec<Span> = Vec::new();
    for item in &file.items {
        let (name, kind) = match item {
            Item::Model(m) => (&m.name, EntityKind::Model),
            Item::Region(d) => (&d.name, EntityKind::Region),
            Item::Formula(d) => (&d.name, EntityKind::Formula),
            Item::Spec(s) => (&s.name, EntityKind::Spec),
            Item::Split(_) => continue,
        };
        if entities.iter().any(|e| e.name == name.node && !matches!(e.kind, EntityKind::State(_) | EntityKind::Input(_))) {
            continue;
        }
        entities.push(Entity { name: name.node.clone(), kind, definition: name.span, declaration: item.span() });
        if let Item::Model(m) = item {
            let at = models.len();
            models.push(m.span);
            for d in &m.decls {
                match d {
                    ModelDecl::State(names, span) => {
                        for n in names.iter().map(|s| &s.name) {
                            entities.push(Entity { name: n.node.clone(), kind: EntityKind::State(at), definition: n.span, declaration: *span });
                        }
                    }
                    ModelDecl::Input { name, span, .. } => entities.push(Entity { name: name.node.clone(), kind: EntityKind::Input(at), definition: name.span, declaration: *span }),
                    _ => {}
                }
            }
        }
    }
    let global = |name: &str| entities.iter().position(|e| e.name == name && !matches!(e.kind, EntityKind::State(_) | EntityKind::Input(_)));
    // A state or input name: of the model it is written in, else the first
    // model that declares it.
    let local = |name: &str, at: usize| {
        let inside = models.iter().position(|m| m.start <= at && at < m.end);
        let matches = |e: &Entity, m: usize| e.name == name && matches!(e.kind, EntityKind::State(x) | EntityKind::Input(x) if x == m);
        inside
            .and_then(|m| entities.iter().position(|e| matches(e, m)))
            .or_else(|| entities.iter().position(|e| e.name == name && matches!(e.kind, EntityKind::State(_) | EntityKind::Input(_))))
    };
    let mut occurrences = Vec::new();
    for (start, tok, end) in lexer::lex(source).flatten() {
        let (name, span) = match tok {
            Tok::Ident(n) => (n, Span::new(start, end)),
            Tok::Primed(n) => (n, Span::new(start, end - 1)),
            _ => continue,
        };
        if let Some(entity) = global(name).or_else(|| local(name, start)) {
            occurrences.push(Occurrence { span, entity });
        }
    }
    (entities, occurrences)
}

impl Document {
    /// The occurrence of a name at byte `offset` (at its start, inside, or just after it).
    pub fn occurrence_at(&self, offset: usize) -> Option<Occurrence> {
        self.occurrences.iter().copied().find(|o| o.span.start <= offset && offset <= o.span.end)
    }

    /// Where the name at `offset` is defined.
    pub fn definition(&self, offset: usize) -> Option<Span> {
        self.occurrence_at(offset).map(|o| self.entities[o.entity].definition)
    }

    /// Every place the name at `offset` is written, its definition included.
    pub fn references(&self, offset: usize) -> Vec<Span> {
        let Some(o) = self.occurrence_at(offset) else { return Vec::new() };
        self.occurrences.iter().filter(|x| x.entity == o.entity).map(|x| x.span).collect()
    }

    /// The edits that rename the name at `offset` to `new_name`, or why not.
    pub fn rename(&self, offset: usize, new_name: &str) -> Result<Vec<Span>, String> {
        let Some(o) = self.occurrence_at(offset) else { return Err("there is no name here to rename".into()) };
        let valid = new_name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && new_name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !valid {
            return Err(format!("`{new_name}` is not a name: names are letters, digits and `_`, not starting with a digit"));
        }
        if lexer::KEYWORDS.contains(&new_name) || lexer::OPERATOR_LETTERS.contains(&new_name) {
            return Err(format!("`{new_name}` is a keyword of the language"));
        }
        let entity = &self.entities[o.entity];
        let clash = self.entities.iter().enumerate().find(|(i, e)| {
            *i != o.entity
                && e.name == new_name
                && match (&entity.kind, &e.kind) {
                    // States and inputs clash within their model, and with every global name.
                    (EntityKind::State(m) | EntityKind::Input(m), EntityKind::State(n) | EntityKind::Input(n)) => m == n,
                    _ => true,
                }
        });
        if let Some((_, e)) = clash {
            return Err(format!("`{new_name}` is already the name of a {}", kind_word(&e.kind)));
        }
        Ok(self.references(offset))
    }

    /// Markdown for the thing at `offset`: a name, or a spec's conjunct.
    pub fn hover(&self, offset: usize) -> Option<(Span, String)> {
        if let Some(o) = self.occurrence_at(offset) {
            return Some((o.span, self.describe(o.entity)));
        }
        self.conjunct_at(offset)
    }

    fn describe(&self, entity: usize) -> String {
        let e = &self.entities[entity];
        let file = self.analysis.file.as_ref();
        let program = self.analysis.checked.as_ref().map(|c| &c.program);
        let item = file.and_then(|f| f.items.iter().find(|i| i.span() == e.declaration));
        match (&e.kind, item) {
            (EntityKind::Model, _) => {
                let model = program.and_then(|p| p.models.iter().find(|m| m.name == e.name));
                match model {
                    Some(m) => {
                        let inputs: Vec<String> = m.inputs.iter().map(|i| format!("`{}` ∈ [{}, {}]", i.name, i.lo, i.hi)).collect();
                        let dynamics = if m.dynamics.is_some() { "with next-state equations" } else { "without dynamics (monitoring only)" };
                        let step = m.step.map_or(String::new(), |dt| format!("\n\nstep: {dt} s (the grid of timestamped logs)"));
                        format!("**model** `{}`\n\nstates: {}\n\ninputs: {}\n\n{dynamics}{step}", m.name, m.states.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", "), if inputs.is_empty() { "none".into() } else { inputs.join(", ") })
                    }
                    None => format!("**model** `{}`", e.name),
                }
            }
            (EntityKind::Region, Some(Item::Region(d))) => format!("**region** `{}`\n\n```stl\n{}\n```", e.name, printer::formula(&d.body)),
            (EntityKind::Formula, Some(Item::Formula(d))) => {
                let mut text = format!("**formula** `{}`\n\n```stl\n{}\n```", e.name, printer::formula(&d.body));
                // Used as a conjunct of a spec: the inlined body keeps the name.
                let used = program.into_iter().flat_map(|p| p.specs.iter().flat_map(|s| s.conjuncts.iter().map(move |c| (s, c))));
                if let Some((spec, c)) = used.into_iter().find(|(_, c)| c.formula.name.as_deref() == Some(e.name.as_str())) {
                    let i = c.complete_interval();
                    let why = match &c.class {
                        Class::General { reason } => format!(" ({reason})"),
                        _ => String::new(),
                    };
                    text.push_str(&format!("\n\nas a conjunct of `{}`: **{}**{why}, complete interval [{}, {}], length {}", spec.name, c.kind_name(), i.a, i.b, i.b - i.a));
                }
                text
            }
            (EntityKind::Spec, _) => self.describe_spec(&e.name),
            (EntityKind::State(m), _) | (EntityKind::Input(m), _) => {
                let model = self.entities.iter().filter(|x| x.kind == EntityKind::Model).nth(*m).map_or("?".to_string(), |x| x.name.clone());
                let bounds = program
                    .and_then(|p| p.models.iter().find(|x| x.name == model))
                    .and_then(|x| x.inputs.iter().find(|i| i.name == e.name))
                    .map(|i| format!(" ∈ [{}, {}]", i.lo, i.hi))
                    .unwrap_or_default();
                format!("**{}** `{}`{bounds} of model `{model}`", kind_word(&e.kind), e.name)
            }
            _ => format!("**{}** `{}`", kind_word(&e.kind), e.name),
        }
    }

    fn describe_spec(&self, name: &str) -> String {
        let Some(program) = self.analysis.checked.as_ref().map(|c| &c.program) else { return format!("**spec** `{name}`") };
        let Some(spec) = program.spec(name) else { return format!("**spec** `{name}` (has errors)") };
        let model = program.model_of(spec);
        let class = match spec.fragment("hover") {
            Ok(_) => format!("in the fragment: {}", spec.class_counts()),
            Err(d) => format!("outside the fragment: {}", d.primary.map_or(d.message.clone(), |l| l.message)),
        };
        let split = match (&spec.split, spec.fragment("hover")) {
            (Some(plan), _) => format!("split: {} (declared)", crate::synth::autosplit::describe(plan)),
            // The automatic split, while it is cheap to find.
            (None, Ok(fragment)) if spec.length <= AUTO_SPLIT_IN_HOVER => {
                match crate::synth::autosplit::choose(&fragment, model, None, crate::synth::Objective::Effort { weight: 1.0 }, &Limits::default()) {
                    Ok(auto) => format!("no `split` declaration; the automatic split is {}", auto.describe()),
                    Err(_) => "no `split` declaration".into(),
                }
            }
            _ => "no `split` declaration".into(),
        };
        format!("**spec** `{}` for `{}`\n\nL = {} · {} conjuncts, {class}\n\n{split}", spec.name, model.name, model.steps_in_time(spec.length), spec.conjuncts.len())
    }

    /// A top-level conjunct of a spec at `offset`: its class, complete interval
    /// and length.
    fn conjunct_at(&self, offset: usize) -> Option<(Span, String)> {
        let file = self.analysis.file.as_ref()?;
        let program = &self.analysis.checked.as_ref()?.program;
        let s = file.items.iter().find_map(|i| match i {
            Item::Spec(s) if s.span.start <= offset && offset < s.span.end => Some(s),
            _ => None,
        })?;
        let spec = program.spec(&s.name.node)?;
        let children: Vec<&ast::Formula> = match &s.body.kind {
            ast::FormulaKind::And(cs) => cs.iter().collect(),
            _ => vec![&s.body],
        };
        let (k, child) = children.iter().enumerate().find(|(_, c)| c.span.start <= offset && offset <= c.span.end)?;
        // The IR's conjuncts follow the written ones unless a name inlined a
        // conjunction; then only the position is known.
        let conjunct = if children.len() == spec.conjuncts.len() { spec.conjuncts.get(k)? } else { return None };
        let i = conjunct.complete_interval();
        let why = match &conjunct.class {
            Class::General { reason } => format!(" ({reason})"),
            _ => String::new(),
        };
        let names = &program.model_of(spec).states;
        Some((child.span, format!("**{}** conjunct{why}\n\n```stl\n{}\n```\n\ncomplete interval [{}, {}], length {}", conjunct.kind_name(), crate::ir::print::body(&conjunct.formula, names), i.a, i.b, i.b - i.a)))
    }

    /// The outline: every declaration, models with their states and inputs.
    pub fn symbols(&self) -> Vec<Symbol> {
        let mut out: Vec<Symbol> = Vec::new();
        for (i, e) in self.entities.iter().enumerate() {
            let symbol = Symbol { name: e.name.clone(), detail: self.detail(i), kind: e.kind.clone(), span: e.declaration, selection: e.definition, children: Vec::new() };
            match e.kind {
                EntityKind::State(_) | EntityKind::Input(_) => {
                    if let Some(model) = out.iter_mut().rev().find(|s| s.kind == EntityKind::Model) {
                        model.children.push(symbol);
                    }
                }
                _ => out.push(symbol),
            }
        }
        out
    }

    fn detail(&self, entity: usize) -> String {
        let e = &self.entities[entity];
        match e.kind {
            EntityKind::Spec => self.analysis.checked.as_ref().and_then(|c| c.program.spec(&e.name)).map_or(String::new(), |s| format!("L = {}", s.length)),
            _ => kind_word(&e.kind).to_string(),
        }
    }

    /// The whole file formatted by `stlc fmt`, when it parses.
    pub fn formatted(&self) -> Option<String> {
        crate::syntax::format::format(&self.analysis.source, self.analysis.file.as_ref()?)
    }
}

fn kind_word(k: &EntityKind) -> &'static str {
    match k {
        EntityKind::Model => "model",
        EntityKind::Region => "region",
        EntityKind::Formula => "formula",
        EntityKind::Spec => "spec",
        EntityKind::State(_) => "state",
        EntityKind::Input(_) => "input",
    }
}
