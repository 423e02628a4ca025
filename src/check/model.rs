//! Models: state and input declarations, affine next-state equations, initial state.

use std::collections::HashMap;

use super::affine::{linearize, VarResolution};
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::Affine;
use crate::syntax::ast;
use crate::span::Span;

/// A bounded input of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Its name.
    pub name: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Where it is declared.
    pub span: Span,
}

/// x_{k+1} = A x_k + B u_k + c, one affine row per state.
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    /// Row i: x_i' as an affine form over (states ++ inputs).
    pub rows: Vec<Affine>,
}

/// A checked model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Its name.
    pub name: String,
    /// The whole declaration.
    pub span: Span,
    /// State names, in declaration order (the order of every state vector).
    pub states: Vec<String>,
    /// Where each state is declared.
    pub state_spans: Vec<Span>,
    /// The declared bounds of each state (`state x in [lo, hi]`; −∞, ∞ where
    /// none is declared): synthesis keeps every trajectory within them.
    pub state_bounds: Vec<(f64, f64)>,
    /// Inputs, in declaration order.
    pub inputs: Vec<Input>,
    /// `None` for a monitoring-only model (no equations at all).
    pub dynamics: Option<Dynamics>,
    /// `None` when the model gives no `init`.
    pub init: Option<Vec<f64>>,
    /// The time between two steps in seconds (`step 0.1;`): the default `--dt`
    /// for timestamped logs.
    pub step: Option<f64>,
}

impl Model {
    /// A horizon of `steps` steps in words: `45`, or with a declared step
    /// `620 (62 s at 0.1 s per step)`.
    pub fn steps_in_time(&self, steps: u32) -> String {
        match self.step {
            // Rounded to 12 digits: 620 × 0.1 is 62.000000000000007.
            Some(dt) => format!("{steps} ({} s at {dt} s per step)", (f64::from(steps) * dt * 1e12).round() / 1e12),
            None => steps.to_string(),
        }
    }

    /// The position of state `name`.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s == name)
    }

    /// The position of input `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|s| s.name == name)
    }

    /// The model as a plant for synthesis, or a diagnostic saying what synthesis
    /// needs that it lacks (inputs, equations, an initial state).
    pub fn plant(&self) -> Result<Plant<'_>, Diagnostic> {
        if let (false, Some(dynamics), Some(init)) = (self.inputs.is_empty(), &self.dynamics, &self.init) {
            return Ok(Plant { model: self, dynamics, init });
        }
        let mut missing = Vec::new();
        if self.inputs.is_empty() {
            missing.push("inputs (`input u in [lo, hi];`)");
        }
        if self.dynamics.is_none() {
            missing.push("next-state equations (`x' = ...;`)");
        }
        if self.init.is_none() {
            missing.push("an initial state (`init x = ...;`)");
        }
        Err(Diagnostic::new(codes::MODEL_NO_DYNAMICS, self.span, format!("model `{}` cannot be used for synthesis", self.name))
            .label(format!("this model has no {}", missing.join(", no ")))
            .help("monitoring needs only the states; synthesis needs inputs, an equation for every state and its initial value"))
    }
}

/// A model proven ready for synthesis: it has inputs, an equation for every state
/// and an initial state (made by [`Model::plant`]).
#[derive(Debug, Clone, Copy)]
pub struct Plant<'m> {
    /// The checked model.
    pub model: &'m Model,
    /// Its next-state equations.
    pub dynamics: &'m Dynamics,
    /// Its initial state, one value per state.
    pub init: &'m [f64],
}

impl Plant<'_> {
    /// Number of states.
    pub fn states(&self) -> usize {
        self.model.states.len()
    }

    /// x_{k+1} from x_k and u_k.
    pub fn next(&self, x: &[f64], u: &[f64]) -> Vec<f64> {
        let xu: Vec<f64> = x.iter().chain(u).copied().collect();
        self.dynamics.rows.iter().map(|r| r.eval(&xu)).collect()
    }
}

fn const_value(e: &ast::Arith, diags: &mut Vec<Diagnostic>, what: &str) -> Option<f64> {
    match linearize(e, &|_, _| VarResolution::Unknown) {
        Ok(a) => Some(a.constant),
        Err(mut d) => {
            if d.code == codes::VAR_UNKNOWN {
                d = d.recode(codes::MODEL_UNKNOWN_VARIABLE, format!("{what} must be a constant")).label("a variable is not allowed here");
            }
            diags.push(d);
            None
        }
    }
}

/// Check one model declaration.
pub fn check_model(m: &ast::Model, diags: &mut Vec<Diagnostic>) -> Model {
    let mut states: Vec<String> = Vec::new();
    let mut state_spans = Vec::new();
    let mut state_bounds = Vec::new();
    let mut bound_spans = Vec::new();
    let mut inputs: Vec<Input> = Vec::new();
    let mut seen: HashMap<String, Span> = HashMap::new();
    let mut declare = |name: &ast::Ident, diags: &mut Vec<Diagnostic>| -> bool {
        if let Some(first) = seen.get(&name.node) {
            diags.push(
                Diagnostic::new(codes::NAME_DUPLICATE, name.span, format!("`{}` is declared twice in model `{}`", name.node, m.name.node))
                    .label("declared again here")
                    .with_secondary(*first, "first declared here"),
            );
            false
        } else {
            seen.insert(name.node.clone(), name.span);
            true
        }
    };
    for d in &m.decls {
        match d {
            ast::ModelDecl::State(names, _) => {
                for s in names {
                    if declare(&s.name, diags) {
                        states.push(s.name.node.clone());
                        state_spans.push(s.name.span);
                        state_bounds.push(state_range(s, diags));
                        bound_spans.push(s.range.as_ref().map_or(s.name.span, |(lo, hi)| s.name.span.to(hi.span).to(lo.span)));
                    }
                }
            }
            ast::ModelDecl::Input { name, lo, hi, span } if declare(name, diags) => {
                if lo.value > hi.value {
                    diags.push(
                        Diagnostic::new(codes::MODEL_BAD_INPUT, lo.span.to(hi.span), format!("input `{}` has an empty range", name.node))
                            .label(format!("{} is greater than {}", lo.value, hi.value))
                            .help(format!("write `input {} in [{}, {}];`", name.node, hi.value, lo.value)),
                    );
                }
                inputs.push(Input { name: name.node.clone(), lo: lo.value, hi: hi.value, span: *span });
            }
            _ => {}
        }
    }
    let n = states.len();
    let resolve = |name: &str, _: Span| -> VarResolution {
        if let Some(i) = states.iter().position(|s| s == name) {
            VarResolution::Index(i)
        } else if let Some(j) = inputs.iter().position(|u| u.name == name) {
            VarResolution::Index(n + j)
        } else {
            VarResolution::Unknown
        }
    };
    let mut rows: Vec<Option<Affine>> = vec![None; n];
    let mut row_spans: Vec<Option<Span>> = vec![None; n];
    let mut init: Vec<Option<f64>> = vec![None; n];
    let mut init_spans: Vec<Option<Span>> = vec![None; n];
    let mut any_equation = false;
    let mut any_init = false;
    let (mut step, mut step_span) = (None, None);
    for d in &m.decls {
        match d {
            ast::ModelDecl::Equation { state, rhs, span } => {
                any_equation = true;
                let Some(i) = states.iter().position(|s| *s == state.node) else {
                    let what = if inputs.iter().any(|u| u.name == state.node) { "an input" } else { "not declared" };
                    diags.push(
                        Diagnostic::new(codes::MODEL_BAD_DECL, state.span, format!("`{}'` has an equation, but `{}` is {what}", state.node, state.node))
                            .label("only states have next-state equations")
                            .help(format!("declare it with `state {};`", state.node)),
                    );
                    continue;
                };
                if let Some(first) = row_spans[i] {
                    diags.push(
                        Diagnostic::new(codes::MODEL_BAD_DECL, *span, format!("state `{}` has two equations", state.node))
                            .label("second equation")
                            .with_secondary(first, "first equation"),
                    );
                    continue;
                }
                row_spans[i] = Some(*span);
                match linearize(rhs, &resolve) {
                    Ok(a) => rows[i] = Some(Affine { coeffs: extend(a.coeffs, n + inputs.len()), constant: a.constant }),
                    Err(mut e) => {
                        if e.code == codes::VAR_UNKNOWN {
                            let message = e.message.clone();
                            e = e.recode(codes::MODEL_UNKNOWN_VARIABLE, message).label("not a state or input of this model");
                        }
                        diags.push(e);
                    }
                }
            }
            ast::ModelDecl::Step(dt, span) => {
                if let Some(first) = step_span {
                    diags.push(Diagnostic::new(codes::MODEL_BAD_DECL, *span, format!("model `{}` has two steps", m.name.node)).label("given again here").with_secondary(first, "first given here"));
                } else if !(dt.value.is_finite() && dt.value > 0.0) {
                    diags.push(Diagnostic::new(codes::MODEL_BAD_DECL, dt.span, format!("a step of {} s", dt.value)).label("the time between two steps must be a positive number of seconds"));
                } else {
                    step = Some(dt.value);
                }
                step_span = Some(*span);
            }
            ast::ModelDecl::Init(values, _) => {
                any_init = true;
                for (name, e) in values {
                    let Some(i) = states.iter().position(|s| *s == name.node) else {
                        diags.push(
                            Diagnostic::new(codes::MODEL_BAD_DECL, name.span, format!("`{}` is not a state of model `{}`", name.node, m.name.node))
                                .label("initial values are given for states only"),
                        );
                        continue;
                    };
                    if let Some(first) = init_spans[i] {
                        diags.push(
                            Diagnostic::new(codes::MODEL_BAD_DECL, name.span, format!("state `{}` has two initial values", name.node))
                                .label("given again here")
                                .with_secondary(first, "first given here"),
                        );
                        continue;
                    }
                    init_spans[i] = Some(name.span);
                    init[i] = const_value(e, diags, "an initial value");
                }
            }
            _ => {}
        }
    }
    if any_equation {
        for (i, s) in states.iter().enumerate() {
            if row_spans[i].is_none() {
                diags.push(
                    Diagnostic::new(codes::MODEL_MISSING_EQUATION, state_spans[i], format!("state `{s}` has no next-state equation"))
                        .label("declared here")
                        .with_secondary(m.name.span, "in this model")
                        .help(format!("add `{s}' = {s};` to keep it constant")),
                );
            }
        }
    }
    if any_init {
        for (i, s) in states.iter().enumerate() {
            if init_spans[i].is_none() {
                diags.push(
                    Diagnostic::new(codes::MODEL_MISSING_INIT, state_spans[i], format!("state `{s}` has no initial value"))
                        .label("declared here")
                        .help(format!("add `{s} = 0` to the model's `init`")),
                );
            }
        }
    }
    // `collect` into Option: every row (every value) present, or none.
    let dynamics = if any_equation { rows.into_iter().collect::<Option<Vec<_>>>().map(|rows| Dynamics { rows }) } else { None };
    let init = if any_init { init.into_iter().collect::<Option<Vec<f64>>>() } else { None };
    for (i, v) in init.iter().flatten().enumerate() {
        let (lo, hi) = state_bounds[i];
        if !(lo..=hi).contains(v) && lo <= hi {
            let at = init_spans[i].unwrap_or(state_spans[i]);
            diags.push(
                Diagnostic::new(codes::MODEL_BAD_STATE_BOUNDS, at, format!("the initial value of `{}` is outside its bounds", states[i]))
                    .label(format!("{} is not in [{}, {}]", v, lo, hi))
                    .with_secondary(bound_spans[i], "bounds declared here"),
            );
        }
    }
    Model { name: m.name.node.clone(), span: m.span, states, state_spans, state_bounds, inputs, dynamics, init, step }
}

/// The bounds of a declared state: (−∞, ∞) unless `x in [lo, hi]` gives them.
fn state_range(s: &ast::StateName, diags: &mut Vec<Diagnostic>) -> (f64, f64) {
    let Some((lo, hi)) = &s.range else {
        return (f64::NEG_INFINITY, f64::INFINITY);
    };
    if lo.value > hi.value {
        diags.push(
            Diagnostic::new(codes::MODEL_BAD_STATE_BOUNDS, lo.span.to(hi.span), format!("state `{}` has an empty range", s.name.node))
                .label(format!("{} is greater than {}", lo.value, hi.value))
                .help(format!("write `{} in [{}, {}]`", s.name.node, hi.value, lo.value)),
        );
    }
    (lo.value, hi.value)
}

fn extend(mut v: Vec<f64>, n: usize) -> Vec<f64> {
    v.resize(n, 0.0);
    v
}
