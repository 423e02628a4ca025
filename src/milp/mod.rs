//! Mixed-integer linear programs: a solver-independent model ([`Model`]), writers
//! for the CPLEX LP and MPS file formats ([`write`](mod@write)), and solving in-process through
//! good_lp ([`solve`]) with microlp (embedded, pure Rust) or HiGHS (cargo feature
//! `highs`).

pub mod presolve;
pub mod solve;
pub mod write;

/// A variable: bounds and whether it is binary/integer.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// Its name in LP/MPS files.
    pub name: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Integer (binary when the bounds are 0 and 1).
    pub integer: bool,
}

/// The sense of a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// `≤`
    Le,
    /// `≥`
    Ge,
    /// `=`
    Eq,
}

/// `Σ terms  sense  rhs`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Its name in LP/MPS files.
    pub name: String,
    /// (variable index, coefficient), each variable once.
    pub terms: Vec<(usize, f64)>,
    /// The sense.
    pub sense: Sense,
    /// The right-hand side.
    pub rhs: f64,
}

/// Minimise `objective · vars` subject to the rows and bounds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Model {
    /// The variables, indexed by position.
    pub vars: Vec<Var>,
    /// The constraints.
    pub rows: Vec<Row>,
    /// (variable index, coefficient) of the linear objective, minimised.
    pub objective: Vec<(usize, f64)>,
}

/// Sizes reported for every problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Size {
    /// Integer variables.
    pub binaries: usize,
    /// Continuous variables.
    pub continuous: usize,
    /// Rows.
    pub constraints: usize,
}

impl Model {
    /// A continuous variable in \[lo, hi\]; its index.
    pub fn var(&mut self, name: impl Into<String>, lo: f64, hi: f64) -> usize {
        self.vars.push(Var { name: name.into(), lo, hi, integer: false });
        self.vars.len() - 1
    }

    /// A binary variable; its index.
    pub fn binary(&mut self, name: impl Into<String>) -> usize {
        self.vars.push(Var { name: name.into(), lo: 0.0, hi: 1.0, integer: true });
        self.vars.len() - 1
    }

    /// The row `Σ terms sense rhs`, with repeated variables merged and zero coefficients dropped.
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

    /// How many binaries, continuous variables and rows.
    pub fn size(&self) -> Size {
        let binaries = self.vars.iter().filter(|v| v.integer).count();
        Size { binaries, continuous: self.vars.len() - binaries, constraints: self.rows.len() }
    }

    /// The model's numbers without its names — every bound, integrality, row and
    /// objective coefficient, in order, as bits: two models with equal
    /// fingerprints are the same MILP, whatever their variables are called.
    /// Modular synthesis solves such repeats (the same segment, shifted in time,
    /// from the same state) once.
    pub fn fingerprint(&self) -> Vec<u64> {
        let mut f = Vec::with_capacity(3 * self.vars.len() + 4 * self.rows.len() + 2 * self.objective.len() + 3);
        f.push(self.vars.len() as u64);
        for v in &self.vars {
            f.extend([v.lo.to_bits(), v.hi.to_bits(), u64::from(v.integer)]);
        }
        f.push(self.rows.len() as u64);
        for r in &self.rows {
            f.extend([r.terms.len() as u64, r.sense as u64, r.rhs.to_bits()]);
            for (v, c) in &r.terms {
                f.extend([*v as u64, c.to_bits()]);
            }
        }
        f.push(self.objective.len() as u64);
        for (v, c) in &self.objective {
            f.extend([*v as u64, c.to_bits()]);
        }
        f
    }

    /// The objective value of an assignment.
    pub fn objective_value(&self, values: &[f64]) -> f64 {
        self.objective.iter().map(|(v, c)| c * values[*v]).sum()
    }
}
