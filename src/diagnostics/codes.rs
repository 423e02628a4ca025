//! The table of diagnostic codes. Codes are stable: a code once released keeps its
//! meaning, and `docs/language.md` has an example of each (a test checks both).

use serde::Serialize;

use super::Severity;

/// A stable diagnostic code such as `E0101`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, PartialOrd, Ord)]
#[serde(transparent)]
pub struct Code(pub &'static str);

/// One row of the table: code, rule id (kebab-case, used by SARIF), one-line summary.
pub struct CodeInfo {
    /// The code.
    pub code: Code,
    /// Its rule id.
    pub rule: &'static str,
    /// What it means, in one line.
    pub summary: &'static str,
}

macro_rules! codes {
    ($($name:ident = $code:literal, $rule:literal, $summary:literal;)*) => {
        $(#[doc = concat!("`", $code, "` (", $rule, ").")] pub const $name: Code = Code($code);)*
        /// Every code stlc can emit.
        pub const ALL: &[CodeInfo] = &[$(CodeInfo { code: $name, rule: $rule, summary: $summary }),*];
    };
}

codes! {
    // Reading and parsing.
    LEX_UNEXPECTED = "E0001", "unexpected-character", "a character that starts no token";
    LEX_UNTERMINATED_COMMENT = "E0002", "unterminated-comment", "a block comment without its closing `*/`";
    SYNTAX_UNEXPECTED = "E0003", "unexpected-token", "a token the grammar does not allow here";
    SYNTAX_EOF = "E0004", "unexpected-end", "the file ends in the middle of a declaration";
    SYNTAX_SORT = "E0005", "formula-or-arithmetic", "a formula where arithmetic is needed (`(x >= 1) + 2`)";
    SYNTAX_TOO_DEEP = "E0006", "nesting-too-deep", "nesting deeper than the limit";
    SYNTAX_BAD_NUMBER = "E0007", "bad-number", "a numeric literal out of range";
    FILE_TOO_LARGE = "E0008", "file-too-large", "a source file larger than the limit";
    FILE_NOT_UTF8 = "E0009", "not-utf8", "a source file that is not UTF-8 text";
    NO_SPEC = "E0010", "no-spec", "a file that declares no spec (an empty file, say)";
    SYNTAX_UNKNOWN_FUNCTION = "E0011", "unknown-function", "a call of a function terms do not have (they have `abs`), or with the wrong number of arguments";
    // Names.
    NAME_UNDEFINED = "E0101", "undefined-name", "a name that is not defined";
    NAME_DUPLICATE = "E0102", "duplicate-name", "a name defined twice";
    NAME_BEFORE_DEFINITION = "E0103", "used-before-definition", "a name used before (or inside) its own definition";
    NAME_WRONG_KIND = "E0104", "wrong-kind-of-name", "a name of the wrong kind here (a model or spec where a formula is needed, a region where a variable is, …)";
    VAR_UNKNOWN = "E0105", "unknown-variable", "a variable that is not a state of the spec's model";
    VAR_INPUT_IN_FORMULA = "E0106", "input-in-formula", "an input variable in a formula or region";
    SPEC_MODEL = "E0107", "spec-model", "a spec whose model is missing, unknown or ambiguous";
    REGION_TEMPORAL = "E0108", "temporal-in-region", "a temporal operator inside a region";
    // Models.
    MODEL_NOT_AFFINE = "E0201", "not-affine", "an expression that is not affine where one must be: a model equation (a product of variables, `abs`), a predicate synthesis is to encode, a division by a variable anywhere";
    MODEL_MISSING_EQUATION = "E0202", "missing-equation", "a state without a next-state equation";
    MODEL_MISSING_INIT = "E0203", "missing-initial-value", "a state without an initial value";
    MODEL_NO_DYNAMICS = "E0204", "no-dynamics", "synthesis on a model without inputs, equations or initial state";
    MODEL_BAD_DECL = "E0205", "bad-model-declaration", "an equation or initial value for something that is not a state, or given twice";
    MODEL_BAD_INPUT = "E0206", "bad-input-bounds", "input bounds that are empty or not finite";
    MODEL_UNKNOWN_VARIABLE = "E0207", "unknown-model-variable", "an equation or initial value that uses an unknown name";
    MODEL_BAD_STATE_BOUNDS = "E0208", "bad-state-bounds", "state bounds that are empty, or an initial value outside them";
    // Intervals and horizon.
    INTERVAL_REVERSED = "E0301", "reversed-interval", "an interval [a,b] with a > b";
    INTERVAL_NEGATIVE = "E0302", "negative-bound", "a negative time bound";
    INTERVAL_NOT_INTEGER = "E0303", "non-integer-bound", "a time bound that is not a whole number";
    HORIZON_LIMIT = "E0304", "horizon-limit", "a time bound or formula length beyond the horizon limit";
    SIZE_LIMIT = "E0305", "size-limit", "a spec that is too large once its names are inlined";
    JOB_LIMIT = "E0306", "job-limit", "a synthesis or monitoring job whose MILP or monitor memory, known from the formula, exceeds its limit";
    // Split declarations and the fragment.
    SPLIT_UNKNOWN_SPEC = "E0401", "split-unknown-spec", "a split for a spec that does not exist";
    SPLIT_NOT_FROM_ZERO = "E0402", "split-start", "split points that do not start at 0";
    SPLIT_NOT_INCREASING = "E0403", "split-order", "split points that are not strictly increasing";
    SPLIT_WRONG_END = "E0404", "split-end", "split points that do not end at the formula's length";
    SPLIT_SEGMENT_TOO_SHORT = "E0405", "split-segment-too-short", "a segment shorter than a progress conjunct's window c (Lemma 2)";
    SPLIT_BAD_TAU = "E0406", "split-tau", "a τ outside 0..c, or a τ list that does not match the progress conjuncts";
    SPLIT_DUPLICATE = "E0407", "split-duplicate", "two split declarations for one spec";
    SPLIT_OUTSIDE_FRAGMENT = "E0408", "outside-fragment", "an operation that needs the safety/progress/target fragment on a spec outside it";
    SPLIT_TOO_FEW_POINTS = "E0409", "split-too-few-points", "fewer than two split points";
    SPLIT_MISSING = "E0410", "no-split-points", "an operation that needs split points on a spec with no `split` declaration and no `--kappa`";
    SPEC_NOT_FOUND = "E0411", "no-such-spec", "`--spec` names no spec of the file, or the file has several and none is named";
    // Traces.
    BAD_TRACE = "E0501", "bad-trace", "a log that is not a CSV, JSON Lines, Parquet or Arrow trace of the model's states (missing column or field, non-numeric value, null or NaN, ragged row, truncated file, …)";
    BAD_TIME = "E0502", "bad-time", "a log whose time column cannot put its samples on the step grid: time going backwards, a time that is not a number or timestamp";
    // Running stlc: exit code 2.
    USAGE = "E0601", "usage", "a command line that is not valid: an unknown flag, a missing argument, a flag value that does not parse";
    IO = "E0602", "io", "a file that cannot be read or written";
    SOLVER = "E0603", "solver", "the MILP solver failed, or is not part of this build";
    INTERNAL = "E0604", "internal", "an internal error: a bug in stlc, to be reported with the input";
    // Lint warnings.
    UNUSED = "W0001", "unused-definition", "a region or formula that nothing uses";
    EMPTY_REGION = "W0002", "empty-region", "a region no state can be in (infeasible bounds)";
    VACUOUS = "W0003", "vacuous-conjunct", "a conjunct that always holds, so it constrains nothing";
    TRIVIALLY_FALSE = "W0004", "unsatisfiable-conjunct", "a conjunct that can never hold";
    NON_CANONICAL = "W0005", "non-canonical-spelling", "an alternative spelling where the canonical one reads the same everywhere";
    SPLIT_ON_GENERAL = "W0006", "split-outside-fragment", "a split declared for a spec outside the fragment";
    // Log warnings.
    RECORDING_CUT = "W0501", "recording-cut-short", "a recording that ends before its end (its recorder stopped without closing it): read up to its last complete record";
}

impl Code {
    /// Its row of the table.
    pub fn info(self) -> &'static CodeInfo {
        ALL.iter().find(|i| i.code == self).expect("every Code constant is in ALL")
    }

    /// About how stlc was run or what it could read, write or solve (exit code
    /// 2), rather than about the specification (exit code 1).
    pub fn is_usage_or_io(self) -> bool {
        self == FILE_TOO_LARGE || self == BAD_TRACE || self == BAD_TIME || self.0.starts_with("E06")
    }

    /// Error for `E…` codes, warning for `W…`.
    pub fn severity(self) -> Severity {
        if self.0.starts_with('W') {
            Severity::Warning
        } else {
            Severity::Error
        }
    }
}
