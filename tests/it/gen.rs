//! Generators shared by the monitor tests: formulas over states x, y in the
//! surface syntax (every operator, future and past, nested; predicates affine
//! and not, terms as formulas) and traces of half-integer samples.

use proptest::prelude::*;

/// Formulas whose predicates are affine: what synthesis encodes.
pub fn affine_formula_text() -> impl Strategy<Value = String> {
    formula_over(affine_leaf().boxed())
}

fn affine_leaf() -> impl Strategy<Value = String> {
    prop_oneof![
        (-3i32..4).prop_map(|c| format!("x >= {c}")),
        (-3i32..4).prop_map(|c| format!("y <= {c}")),
        (-2i32..3, -2i32..3).prop_map(|(a, b)| format!("{a}*x + {b}*y >= 1")),
        Just("true".to_string()),
        Just("false".to_string()),
    ]
}

/// Formulas with every kind of predicate: affine ones, products of states,
/// `abs`, and terms written as formulas (`x - 1`, `y`).
pub fn formula_text() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        3 => affine_leaf(),
        1 => (-3i32..4).prop_map(|c| format!("x * y >= {c}")),
        1 => (-2i32..3, 0i32..3).prop_map(|(c, d)| format!("abs(x - {c}) <= {d}")),
        1 => (-2i32..3).prop_map(|c| format!("x - {c}")),
        1 => Just("y".to_string()),
        1 => (1i32..3).prop_map(|k| format!("abs(y) * {k} - x * x / 2")),
        1 => Just("-(x * (y - 1)) + abs(x + y)".to_string()),
    ];
    formula_over(leaf.boxed())
}

/// Formulas nesting every operator over `leaf`: up to four deep, windows
/// [a, a + w] with a < 6 and w < 8.
pub fn formula_over(leaf: BoxedStrategy<String>) -> impl Strategy<Value = String> {
    let interval = (0u32..6, 0u32..8).prop_map(|(a, w)| format!("[{a},{}]", a + w));
    leaf.prop_recursive(4, 24, 2, move |inner| {
        prop_oneof![
            inner.clone().prop_map(|f| format!("!({f})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} & {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} | {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} -> {b})")),
            (interval.clone(), inner.clone()).prop_map(|(i, f)| format!("G{i} ({f})")),
            (interval.clone(), inner.clone()).prop_map(|(i, f)| format!("F{i} ({f})")),
            (inner.clone(), interval.clone(), inner.clone())
                .prop_map(|(a, i, b)| format!("(({a}) U{i} ({b}))")),
            (interval.clone(), inner.clone()).prop_map(|(i, f)| format!("O{i} ({f})")),
            (interval.clone(), inner.clone()).prop_map(|(i, f)| format!("H{i} ({f})")),
            (inner.clone(), interval.clone(), inner.clone())
                .prop_map(|(a, i, b)| format!("(({a}) S{i} ({b}))")),
        ]
    })
}

pub fn trace() -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(prop::collection::vec((-4i32..5).prop_map(|v| v as f64 / 2.0), 2), 1..40)
}

