//! Mixed-integer linear programs: a solver-independent model ([`Model`]), writers
//! for the CPLEX LP and MPS file formats ([`write`]), and solving in-process through
//! good_lp ([`solve`]) with microlp (embedded, pure Rust) or HiGHS (cargo feature
//! `highs`).

pub mod solve;
pub mod write;

/// A variable: bounds and whether it is binary/integer.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
    pub integer: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    Le,
    Ge,
    Eq,
}

/// `Σ terms  sense  rhs`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub name: String,
    pub terms: Vec<(usize, f64)>,
    pub sense: Sense,
    pub rhs: f64,
}

/// Minimise `objective · vars` subject to the rows and bounds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Model {
    pub vars: Vec<Var>,
    pub rows: Vec<Row>,
    pub objective: Vec<(usize, f64)>,
}

/// Sizes reported for every problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Size {
    pub binaries: usize,
    pub continuous: usize,
    pub constraints: usize,
}

impl Model {
    pub fn var(&mut self, name: impl Into<String>, lo: f64, hi: f64) -> usize {
        self.vars.push(Var { name: name.into(), lo, hi, integer: false });
        self.vars.len() - 1
    }

    pub fn binary(&mut self, name: impl Into<String>) -> usize {
        self.vars.push(Var { name: name.into(), lo: 0.0, hi: 1.0, integer: true });
        self.vars.len() - 1
    }

    pub fn row(&mut self, name: impl Into<String>, terms: Vec<(usize, f64)>, sense: Sense, rhs: f64) {
        let mut merged: Vec<(usize, f64)> = Vec::with_capacity(terms.len());
        for (v, c) in terms {
            match merged.iter_mut().find(|(w, _)| *w == v) {
                Some(t) => t.1 += c,
                None => merged.push((v, c)),
            }
        }
        merged.retain(|(_, c)| *c != 0.0);
        self.rows.push(Row { name: name.into(), terms: merged, sense, rhs });
    }

    pub fn size(&self) -> Size {
        let binaries = self.vars.iter().filter(|v| v.integer).count();
        Size { binaries, continuous: self.vars.len() - binaries, constraints: self.rows.len() }
    }

    /// The objective value of an assignment.
    pub fn objective_value(&self, values: &[f64]) -> f64 {
        self.objective.iter().map(|(v, c)| c * values[*v]).sum()
    }
}
