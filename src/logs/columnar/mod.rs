//! Parquet and Arrow IPC logs: only the columns the fields name are decoded,
//! a batch of rows at a time, so memory is bounded by a batch, not by the
//! log. Each state is a numeric column of any width (integers, floats,
//! decimals, booleans as 0/1), found by name or by dotted path into struct
//! columns (`pose.x`, see `logs::path`); the time column may also be a
//! timestamp or duration of any unit, converted to the double nearest its
//! exact value. A null (at any level of the path) or a NaN is an error naming
//! the row and the column, never a skipped sample.
//!
//! Parquet is read by the `parquet` crate (the arrow-rs project's, the format's
//! reference implementation in Rust) without its Arrow layer: every writer's
//! encodings, codecs and layouts. Arrow IPC is read by stlc's own decoder: the
//! Arrow crates would cost more to build than all of stlc, and a log of numbers
//! uses a small part of the format; it checks every length against the bytes
//! there are before it allocates, and every limit is an error (see
//! [`crate::logs::MAX_PAGE`]).

use std::ops::ControlFlow;

use crate::logs::contract::{unlocated, Clock, Read as LogRead, Sample, Sink, TraceError};

mod arrow;
mod parquet;

pub use arrow::{arrow_columns, read_arrow};
pub use parquet::{parquet_columns, read_parquet};


thread_local! {
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread is inside a call into a format library whose panics
/// on malformed files are caught and reported as the file's error (a panic
/// hook stays quiet for those: the error is reported instead).
pub fn inside_guarded_call() -> bool {
    GUARDED.with(std::cell::Cell::get)
}

/// Run `f`, a call into the `parquet` crate: it asserts what a corrupt file
/// can break (a dictionary-encoded page without its dictionary page, a
/// negative offset), and such a panic is the file's error, not stlc's.
pub(crate) fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    let was = GUARDED.with(|g| g.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    GUARDED.with(|g| g.set(was));
    result.map_err(|payload| {
        let why = payload.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| payload.downcast_ref::<String>().cloned()).unwrap_or_default();
        format!("the file is malformed ({why})")
    })
}

/// Whether a path is read as a state or as the time.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    State,
    Time,
}

/// How a column's stored numbers become the f64 a state or time is.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Number {
    /// As they are (signed integers, floats, booleans as 0/1).
    Plain,
    /// Unsigned integers stored in a signed type.
    Unsigned,
    /// An unscaled decimal of this scale (the value is unscaled · 10^-scale).
    Decimal(i32),
    /// IEEE half precision, two bytes.
    Half,
    /// A timestamp in units of 10^-digits seconds since the epoch (time column only).
    Timestamp(i32),
    /// A duration in units of 10^-digits seconds (time column only).
    Duration(i32),
}

impl Number {
    /// An integer value as this number: decimals and times correctly rounded
    /// (a timestamp of v ms is the double nearest v / 1000, not v · 0.001).
    fn integer(self, v: i128) -> f64 {
        match self {
            Number::Decimal(scale) | Number::Timestamp(scale) | Number::Duration(scale) => decimal(v < 0, v.unsigned_abs(), scale, || v.to_string()),
            _ => v as f64,
        }
    }

    fn is_time_only(self) -> bool {
        matches!(self, Number::Timestamp(_) | Number::Duration(_))
    }
}

/// A column that is no number for `kind`: the error naming its type.
fn not_a_number(path: &str, type_name: &str, kind: Kind) -> TraceError {
    let wanted = if kind == Kind::Time { "a number of seconds or a timestamp" } else { "a number" };
    unlocated(format!("column `{path}` has type {type_name}, not {wanted}"))
}

fn null_at(path: &str, row: usize) -> TraceError {
    unlocated(format!("row {}, column `{path}`: null (a missing value is not a sample)", row + 1))
}

/// `values` (rows from `first_row`, 0-based) are all finite.
fn check_finite(path: &str, first_row: usize, values: &[f64]) -> Result<(), TraceError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(unlocated(format!("row {}, column `{path}`: {} is not a finite number", first_row + i + 1, values[i]))),
        None => Ok(()),
    }
}

/// The decimal ±`magnitude` · 10^-scale (`digits` its decimal text) as the
/// nearest f64: one division where both operands are exact in f64 (so the
/// quotient is correctly rounded), the standard library's correctly rounded
/// parser otherwise. Dividing a rounded integer would round twice.
fn decimal(negative: bool, magnitude: u128, scale: i32, digits: impl FnOnce() -> String) -> f64 {
    if magnitude < 1 << 53 && (0..=22).contains(&scale) {
        let v = if negative { -(magnitude as f64) } else { magnitude as f64 };
        return v / 10f64.powi(scale);
    }
    format!("{}e{}", digits(), -scale).parse().unwrap_or(f64::NAN)
}

/// A two's-complement integer of any length (most significant byte first) in
/// decimal digits, and its magnitude if it fits in 128 bits.
fn twos_complement_digits(be: &[u8]) -> (String, u128) {
    let negative = be.first().is_some_and(|b| b & 0x80 != 0);
    // The magnitude: for a negative number, the complement plus one.
    let mut mag: Vec<u8> = be.iter().map(|b| if negative { !b } else { *b }).collect();
    if negative {
        for b in mag.iter_mut().rev() {
            let (v, carry) = b.overflowing_add(1);
            *b = v;
            if !carry {
                break;
            }
        }
    }
    let first = mag.iter().position(|b| *b != 0).unwrap_or(mag.len());
    let mag = &mag[first..];
    let small = (mag.len() <= 16).then(|| mag.iter().fold(0u128, |v, b| (v << 8) | u128::from(*b)));
    // Base 10^9 limbs by repeated division (decimals have at most 77 digits).
    let mut limbs = vec![];
    let mut rest = mag.to_vec();
    while rest.iter().any(|b| *b != 0) {
        let mut rem = 0u64;
        for b in rest.iter_mut() {
            let cur = (rem << 8) | u64::from(*b);
            *b = (cur / 1_000_000_000) as u8;
            rem = cur % 1_000_000_000;
        }
        limbs.push(rem);
    }
    let mut digits = String::from(if negative { "-" } else { "" });
    match limbs.split_last() {
        None => digits.push('0'),
        Some((top, lower)) => {
            digits.push_str(&top.to_string());
            lower.iter().rev().for_each(|l| digits.push_str(&format!("{l:09}")));
        }
    }
    (digits, small.unwrap_or(u128::MAX))
}

/// A big-endian two's-complement integer of any length as `number`.
fn big_integer(be: &[u8], number: Number) -> f64 {
    match number {
        Number::Decimal(scale) => {
            let (digits, magnitude) = twos_complement_digits(be);
            decimal(digits.starts_with('-'), magnitude, scale, || digits)
        }
        _ => {
            let (digits, _) = twos_complement_digits(be);
            digits.parse().unwrap_or(f64::NAN)
        }
    }
}

/// IEEE 754 binary16 bits as f64.
fn half_to_f64(bits: u16) -> f64 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = i32::from((bits >> 10) & 0x1F);
    let frac = f64::from(bits & 0x3FF);
    sign * match exp {
        0 => frac * 2f64.powi(-24),
        31 if frac == 0.0 => f64::INFINITY,
        31 => f64::NAN,
        _ => (1.0 + frac / 1024.0) * 2f64.powi(exp - 15),
    }
}

/// Rows handed to the sink, a decoded batch at a time.
struct Rows<'s> {
    rows: usize,
    sample: Vec<f64>,
    sink: &'s mut Sink<'s>,
}

impl<'s> Rows<'s> {
    fn new(sink: &'s mut Sink<'s>) -> Self {
        Rows { rows: 0, sample: Vec::new(), sink }
    }

    /// One batch: `states[i][r]` is state i at row r, `time[r]` its time.
    fn batch(&mut self, states: &[Vec<f64>], time: Option<&[f64]>, n: usize) -> ControlFlow<()> {
        for i in 0..n {
            self.sample.clear();
            self.sample.extend(states.iter().map(|c| c[i]));
            // A batch is decoded whole: its last row is the one with nothing more at hand.
            let row = Sample { stream: 0, index: self.rows, time: time.map(|t| t[i]), values: &self.sample, more: i + 1 < n };
            self.rows += 1;
            (self.sink)(row)?;
        }
        ControlFlow::Continue(())
    }

    fn done(self, clock: Clock) -> Result<LogRead, TraceError> {
        if self.rows == 0 {
            return Err(unlocated("the log has no rows".into()));
        }
        Ok(LogRead { samples: self.rows, clock, cut: None })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_round_once_to_the_nearest_double() {
        let n = Number::Decimal(6);
        // (−10^31 + 3)·10^-6: dividing the rounded integer gives −9999999999999999e9.
        let v = -(10i128.pow(31)) + 3;
        assert_eq!(n.integer(v), -1e25);
        assert_eq!(n.integer(123_456), 0.123456);
        assert_eq!(Number::Decimal(2).integer(-5), -0.05);
        assert_eq!(Number::Decimal(-3).integer(7), 7000.0);
        let be = |v: i128, len: usize| {
            let mut b = vec![if v < 0 { 0xFF } else { 0 }; len - 16];
            b.extend(v.to_be_bytes());
            b
        };
        for len in [16, 20, 32] {
            assert_eq!(big_integer(&be(v, len), n), -1e25, "{len} bytes");
            assert_eq!(big_integer(&be(256, len), Number::Decimal(0)), 256.0);
        }
        assert_eq!(big_integer(&[0xFF, 0xFE], Number::Decimal(0)), -2.0);
        assert_eq!(twos_complement_digits(&[0x80, 0, 0, 0]).0, "-2147483648");
        assert_eq!(twos_complement_digits(&[]).0, "0");
    }

    #[test]
    fn half_precision_values_convert_exactly() {
        let h = half_to_f64;
        assert_eq!(h(0x3C00), 1.0);
        assert_eq!(h(0xC000), -2.0);
        assert_eq!(h(0x7BFF), 65504.0);
        assert_eq!(h(0x0001), 2f64.powi(-24));
        assert_eq!(h(0x3555), 0.333251953125);
        assert!(h(0x7E00).is_nan() && h(0x7C00).is_infinite());
    }
}
