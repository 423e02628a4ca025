//! AST formulas to IR: names resolved and inlined, sugar removed, intervals checked.

use std::collections::HashMap;

use super::affine::{self, VarResolution};
use super::model::Model;
use super::{Limits, NameKind, Names};
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::{self, Affine, Kind, Term};
use crate::syntax::ast::{self, CmpOp, FormulaKind};
use crate::span::Span;

/// Check an interval's bounds: whole, non-negative, ordered, within the horizon.
pub fn interval(i: &ast::Interval, limits: &Limits) -> Result<ir::Interval, Diagnostic> {
    let lo = time_bound(&i.lo, limits)?;
    let hi = time_bound(&i.hi, limits)?;
    if lo > hi {
        return Err(Diagnostic::new(codes::INTERVAL_REVERSED, i.span, format!("interval [{lo},{hi}] is empty: {lo} > {hi}"))
            .label("the lower bound is greater than the upper bound")
            .help(format!("write [{hi},{lo}]")));
    }
    Ok(ir::Interval::new(lo, hi))
}

/// A time bound (interval end, split point, τ): a whole number in 0..=max_horizon.
pub fn time_bound(n: &ast::Number, limits: &Limits) -> Result<u32, Diagnostic> {
    let v = n.value;
    if v < 0.0 {
        return Err(Diagnostic::new(codes::INTERVAL_NEGATIVE, n.span, format!("time bound {v} is negative"))
            .label("time runs forward from 0")
            .help("time bounds are whole numbers of steps, 0 or more"));
    }
    if v.fract() != 0.0 {
        return Err(Diagnostic::new(codes::INTERVAL_NOT_INTEGER, n.span, format!("time bound {v} is not a whole number"))
            .label("discrete time counts whole steps")
            .help(format!("write {} or {}", v.floor(), v.ceil())));
    }
    if v > limits.max_horizon as f64 {
        return Err(Diagnostic::new(codes::HORIZON_LIMIT, n.span, format!("time bound {v} exceeds the horizon limit of {} steps", limits.max_horizon))
            .label("too far in the future")
            .help_asking("rescale time (fewer, longer steps), or raise the limit", crate::diagnostics::Setting::MaxHorizon));
    }
    Ok(v as u32)
}

/// Lowers formulas for one model, caching inlined definitions.
pub struct Lowerer<'a> {
    /// The file's names.
    pub names: &'a Names<'a>,
    /// The model whose states predicates range over.
    pub model: &'a Model,
    /// The size limits.
    pub limits: &'a Limits,
    /// Lowered definitions (`None`: it had errors, already reported).
    cache: HashMap<String, Option<ir::Formula>>,
    /// Diagnostics found so far.
    pub diags: Vec<Diagnostic>,
}

struct Ctx {
    /// Item index of the declaration being lowered: names must be defined before it.
    position: usize,
    /// The definition being lowered, if any (for self-reference errors).
    current: Option<String>,
    /// Nodes produced so far, for the size limit.
    size: usize,
}

impl<'a> Lowerer<'a> {
    /// A lowerer for formulas over `model`.
    pub fn new(names: &'a Names<'a>, model: &'a Model, limits: &'a Limits) -> Self {
        Lowerer { names, model, limits, cache: HashMap::new(), diags: Vec::new() }
    }

    /// A definition lowered earlier, if it was lowered without errors.
    pub fn lowered(&self, name: &str) -> Option<&ir::Formula> {
        self.cache.get(name).and_then(Option::as_ref)
    }

    /// Lower the body of a definition (region or formula), memoised.
    pub fn definition(&mut self, name: &str) -> Option<ir::Formula> {
        if let Some(done) = self.cache.get(name) {
            return done.clone();
        }
        let entry = self.names.get(name)?;
        let def = match entry.kind {
            NameKind::Region(d) | NameKind::Formula(d) => d,
            _ => return None,
        };
        // Mark as in progress: a cycle cannot form (names must be defined earlier),
        // but this keeps a repeated error from being reported twice.
        self.cache.insert(name.to_string(), None);
        let mut ctx = Ctx { position: entry.position, current: Some(name.to_string()), size: 0 };
        let lowered = match self.formula(&def.body, &mut ctx) {
            Ok(f) => {
                if matches!(entry.kind, NameKind::Region(_)) && !f.is_boolean() {
                    self.diags.push(temporal_in_region(&def.body, name));
                    None
                } else {
                    Some(f)
                }
            }
            Err(d) => {
                self.diags.push(d);
                None
            }
        };
        self.cache.insert(name.to_string(), lowered.clone());
        lowered
    }

    /// Lower a spec body declared at item `position`.
    pub fn spec_body(&mut self, body: &ast::Formula, position: usize) -> Option<ir::Formula> {
        let mut ctx = Ctx { position, current: None, size: 0 };
        match self.formula(body, &mut ctx) {
            Ok(f) => Some(f),
            Err(d) => {
                self.diags.push(d);
                None
            }
        }
    }

    fn grow(&self, ctx: &mut Ctx, by: usize, span: Span) -> Result<(), Diagnostic> {
        ctx.size += by;
        if ctx.size > self.limits.max_nodes {
            return Err(Diagnostic::new(codes::SIZE_LIMIT, span, format!("the formula has more than {} nodes once its names are inlined", self.limits.max_nodes))
                .label("the limit is reached while inlining this")
                .help("a definition used many times inside other definitions grows exponentially; restructure the spec"));
        }
        Ok(())
    }

    fn formula(&mut self, f: &ast::Formula, ctx: &mut Ctx) -> Result<ir::Formula, Diagnostic> {
        self.grow(ctx, 1, f.span)?;
        let span = f.span;
        let node = |kind| ir::Formula::new(kind, span);
        Ok(match &f.kind {
            FormulaKind::True => node(Kind::True),
            FormulaKind::False => node(Kind::False),
            FormulaKind::Name(name) => return self.name(name, span, ctx),
            FormulaKind::Cmp(l, op, r) => {
                let (l, r) = (self.term(l)?, self.term(r)?);
                // l <= r  ⇔  r - l >= 0
                node(predicate(match op {
                    CmpOp::Le | CmpOp::Lt => Term::sum(r, Term::scale(-1.0, l)),
                    CmpOp::Ge | CmpOp::Gt => Term::sum(l, Term::scale(-1.0, r)),
                }))
            }
            FormulaKind::Term(e) => node(predicate(self.term(e)?)),
            FormulaKind::Box(bounds) => {
                let mut preds = Vec::new();
                for b in bounds {
                    let i = self.state_var(&b.var.node, b.var.span)?;
                    let n = self.model.states.len();
                    let mut lo = Affine::constant(n, -b.lo.value);
                    lo.coeffs[i] = 1.0;
                    let mut hi = Affine::constant(n, b.hi.value);
                    hi.coeffs[i] = -1.0;
                    preds.push(ir::Formula::new(Kind::Pred(lo), b.span));
                    preds.push(ir::Formula::new(Kind::Pred(hi), b.span));
                }
                self.grow(ctx, preds.len(), span)?;
                ir::Formula::and(preds, span)
            }
            FormulaKind::Not(g) => node(Kind::Not(Box::new(self.formula(g, ctx)?))),
            FormulaKind::And(items) => node(Kind::And(self.all(items, ctx)?)),
            FormulaKind::Or(items) => node(Kind::Or(self.all(items, ctx)?)),
            FormulaKind::Implies(a, b) => {
                let a = self.formula(a, ctx)?;
                let not_a = ir::Formula::new(Kind::Not(Box::new(a)), span);
                node(Kind::Or(vec![not_a, self.formula(b, ctx)?]))
            }
            FormulaKind::Always(i, g) => {
                let i = interval(i, self.limits)?;
                node(Kind::Always(i, Box::new(self.formula(g, ctx)?)))
            }
            FormulaKind::Eventually(i, g) => {
                let i = interval(i, self.limits)?;
                node(Kind::Eventually(i, Box::new(self.formula(g, ctx)?)))
            }
            FormulaKind::Until(a, i, b) => {
                let i = interval(i, self.limits)?;
                let a = self.formula(a, ctx)?;
                node(Kind::Until(Box::new(a), i, Box::new(self.formula(b, ctx)?)))
            }
            FormulaKind::Once(i, g) => {
                let i = interval(i, self.limits)?;
                node(Kind::Once(i, Box::new(self.formula(g, ctx)?)))
            }
            FormulaKind::Historically(i, g) => {
                let i = interval(i, self.limits)?;
                node(Kind::Historically(i, Box::new(self.formula(g, ctx)?)))
            }
            FormulaKind::Since(a, i, b) => {
                let i = interval(i, self.limits)?;
                let a = self.formula(a, ctx)?;
                node(Kind::Since(Box::new(a), i, Box::new(self.formula(b, ctx)?)))
            }
        })
    }

    fn all(&mut self, items: &[ast::Formula], ctx: &mut Ctx) -> Result<Vec<ir::Formula>, Diagnostic> {
        items.iter().map(|g| self.formula(g, ctx)).collect()
    }

    fn name(&mut self, name: &str, span: Span, ctx: &mut Ctx) -> Result<ir::Formula, Diagnostic> {
        let Some(entry) = self.names.get(name) else {
            if let Some(i) = self.model.state_index(name) {
                // A state as a formula is the term `name`: it holds where the state is ≥ 0.
                let mut eta = Affine::constant(self.model.states.len(), 0.0);
                eta.coeffs[i] = 1.0;
                return Ok(ir::Formula::new(Kind::Pred(eta), span));
            }
            if self.model.input_index(name).is_some() {
                return Err(input_in_formula(name, span));
            }
            let mut d = Diagnostic::new(codes::NAME_UNDEFINED, span, format!("`{name}` is not defined")).label("no region or formula of this name");
            if let Some(s) = self.names.suggest(name) {
                d = d.help(format!("did you mean `{s}`?"));
            } else {
                d = d.help(format!("define it first: `region {name} = box {{ ... }};`"));
            }
            return Err(d);
        };
        match entry.kind {
            NameKind::Region(_) | NameKind::Formula(_) => {}
            NameKind::Model(_) | NameKind::Spec(_) => {
                let what = if matches!(entry.kind, NameKind::Model(_)) { "a model" } else { "a spec" };
                return Err(Diagnostic::new(codes::NAME_WRONG_KIND, span, format!("`{name}` is {what}, not a formula"))
                    .label("a region or formula is needed here")
                    .with_secondary(entry.span, format!("`{name}` is defined here")));
            }
        }
        if ctx.current.as_deref() == Some(name) {
            return Err(Diagnostic::new(codes::NAME_BEFORE_DEFINITION, span, format!("`{name}` refers to itself"))
                .label("used inside its own definition")
                .help("formulas cannot be recursive; write the repetition out with temporal operators"));
        }
        if entry.position >= ctx.position {
            return Err(Diagnostic::new(codes::NAME_BEFORE_DEFINITION, span, format!("`{name}` is used before its definition"))
                .label("used here")
                .with_secondary(entry.span, "defined later here")
                .help(format!("move the definition of `{name}` above this line")));
        }
        let Some(mut body) = self.definition(name) else {
            // The definition's own errors were reported; stop here quietly.
            return Err(Diagnostic::new(codes::NAME_UNDEFINED, span, String::new()));
        };
        self.grow(ctx, body.size(), span)?;
        body.name = Some(name.to_string());
        body.span = span;
        Ok(body)
    }

    fn state_var(&self, name: &str, span: Span) -> Result<usize, Diagnostic> {
        match self.resolve_var(name, span) {
            VarResolution::Index(i) => Ok(i),
            VarResolution::Forbidden(d) => Err(d),
            VarResolution::Unknown => Err(self.unknown_var(name, span)),
        }
    }

    fn unknown_var(&self, name: &str, span: Span) -> Diagnostic {
        Diagnostic::new(codes::VAR_UNKNOWN, span, format!("unknown variable `{name}`"))
            .label(format!("not a state of model `{}`", self.model.name))
            .help(if self.model.states.is_empty() {
                format!("model `{}` declares no states", self.model.name)
            } else {
                format!("the states of `{}` are: {}", self.model.name, self.model.states.join(", "))
            })
    }

    fn resolve_var(&self, name: &str, span: Span) -> VarResolution {
        if let Some(i) = self.model.state_index(name) {
            VarResolution::Index(i)
        } else if self.model.input_index(name).is_some() {
            VarResolution::Forbidden(input_in_formula(name, span))
        } else if let Some(e) = self.names.get(name) {
            VarResolution::Forbidden(
                Diagnostic::new(codes::NAME_WRONG_KIND, span, format!("`{name}` is a {}, not a variable", e.kind.describe()))
                    .label("a state variable is needed here")
                    .with_secondary(e.span, "defined here"),
            )
        } else {
            VarResolution::Unknown
        }
    }

    fn term(&self, e: &ast::Arith) -> Result<Term, Diagnostic> {
        let resolve = |name: &str, span: Span| match self.resolve_var(name, span) {
            VarResolution::Unknown => VarResolution::Forbidden(self.unknown_var(name, span)),
            other => other,
        };
        affine::term(e, self.model.states.len(), &resolve)
    }
}

/// `t ≥ 0` as the IR's affine predicate where `t` is affine, as a term otherwise.
fn predicate(t: Term) -> Kind {
    match t {
        Term::Affine(a) => Kind::Pred(a),
        t => Kind::Term(t),
    }
}

fn input_in_formula(name: &str, span: Span) -> Diagnostic {
    Diagnostic::new(codes::VAR_INPUT_IN_FORMULA, span, format!("`{name}` is an input; formulas constrain states only"))
        .label("input used in a formula")
        .help("inputs are bounded in the model (`input u in [lo, hi];`); to constrain what an input does, add a state that records it")
}

fn first_temporal(f: &ast::Formula) -> Option<Span> {
    match &f.kind {
        FormulaKind::Always(..)
        | FormulaKind::Eventually(..)
        | FormulaKind::Until(..)
        | FormulaKind::Once(..)
        | FormulaKind::Historically(..)
        | FormulaKind::Since(..) => Some(f.span),
        _ => f.children().into_iter().find_map(first_temporal),
    }
}

/// No temporal operator (future or past) anywhere in the (unresolved) formula.
pub fn is_temporal_free(f: &ast::Formula) -> bool {
    first_temporal(f).is_none()
}

/// The error for a temporal operator inside a region's body (`body`, region `name`).
pub fn temporal_in_region(body: &ast::Formula, name: &str) -> Diagnostic {
    let span = first_temporal(body).unwrap_or(body.span);
    Diagnostic::new(codes::REGION_TEMPORAL, span, format!("region `{name}` contains a temporal operator"))
        .label("a region is a set of states: no temporal operator inside")
        .help(format!("declare it as `formula {name} = ...;` instead"))
}
