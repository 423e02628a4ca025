use proptest::prelude::*;

use stlc::syntax::ast::*;
use stlc::span::Span;
use stlc::syntax::{parse, printer};

fn sp() -> Span {
    Span::default()
}

fn num(v: f64) -> Number {
    Number { value: v, span: sp() }
}

fn arith() -> impl Strategy<Value = Arith> {
    let leaf = prop_oneof![
        (0u32..20).prop_map(|n| ArithKind::Num(n as f64 / 2.0)),
        prop_oneof![Just("x"), Just("y"), Just("G"), Just("F"), Just("U")].prop_map(|v| ArithKind::Var(v.to_string())),
    ]
    .prop_map(|kind| Arith { kind, span: sp(), depth: 1 });
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| ArithKind::Neg(Box::new(a))),
            (inner.clone(), prop_oneof![Just(ArithOp::Add), Just(ArithOp::Sub), Just(ArithOp::Mul), Just(ArithOp::Div)], inner)
                .prop_map(|(a, op, b)| ArithKind::Bin(Box::new(a), op, Box::new(b))),
        ]
        .prop_map(|kind| Arith { kind, span: sp(), depth: 1 })
    })
}

fn interval() -> impl Strategy<Value = Interval> {
    (0u32..10, 0u32..10).prop_map(|(a, d)| Interval { lo: num(a as f64), hi: num((a + d) as f64), span: sp() })
}

fn formula() -> impl Strategy<Value = Formula> {
    let cmp = prop_oneof![Just(CmpOp::Le), Just(CmpOp::Ge), Just(CmpOp::Lt), Just(CmpOp::Gt)];
    let leaf = prop_oneof![
        Just(FormulaKind::True),
        Just(FormulaKind::False),
        prop_oneof![Just("A"), Just("B")].prop_map(|n| FormulaKind::Name(n.to_string())),
        (arith(), cmp, arith()).prop_map(|(a, op, b)| FormulaKind::Cmp(a, op, b)),
        Just(FormulaKind::Box(vec![BoxBound { var: Ident::new("x".into(), sp()), lo: num(-1.0), hi: num(2.5), span: sp() }])),
    ]
    .prop_map(|kind| Formula { kind, span: sp(), depth: 1 });
    leaf.prop_recursive(5, 40, 3, |inner| {
        let b = || inner.clone().prop_map(Box::new);
        prop_oneof![
            b().prop_map(FormulaKind::Not),
            prop::collection::vec(inner.clone(), 2..4).prop_map(FormulaKind::And),
            prop::collection::vec(inner.clone(), 2..4).prop_map(FormulaKind::Or),
            (b(), b()).prop_map(|(a, c)| FormulaKind::Implies(a, c)),
            (interval(), b()).prop_map(|(i, f)| FormulaKind::Always(i, f)),
            (interval(), b()).prop_map(|(i, f)| FormulaKind::Eventually(i, f)),
            (b(), interval(), b()).prop_map(|(a, i, c)| FormulaKind::Until(a, i, c)),
        ]
        .prop_map(|kind| Formula { kind, span: sp(), depth: 1 })
    })
}

fn reparse(text: &str) -> Formula {
    let src = format!("spec s = {text};");
    let file = parse(&src).unwrap_or_else(|d| panic!("printed text does not parse: {src}\n{d:?}"));
    match file.items.into_iter().next() {
        Some(Item::Spec(s)) => s.body,
        other => panic!("{other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// print → parse → print is a fixed point.
    #[test]
    fn printing_is_a_fixed_point(f in formula()) {
        let once = printer::formula(&f);
        let twice = printer::formula(&reparse(&once));
        prop_assert_eq!(once, twice);
    }

    /// Alternative spellings parse to the tree of the canonical spelling.
    #[test]
    fn alternative_spellings_parse_alike(f in formula()) {
        let canonical = printer::formula(&f);
        let words = canonical
            .replace("G[", "always[").replace("F[", "eventually[").replace(" U[", " until[")
            .replace(" & ", " and ").replace(" | ", " or ").replace(" -> ", " implies ").replace('!', "not ");
        // Names `G`/`F`/`U` are variables here, which the replacements above leave alone
        // unless an interval follows.
        let again = printer::formula(&reparse(&words));
        prop_assert_eq!(canonical, again);
    }
}
