//! `stlc fmt`: on generated specs with comments and blank lines at random token
//! boundaries and alternative spellings, formatting is idempotent, keeps the
//! checked program (every spec's formula, length and split, every model) and
//! keeps every comment's text; the shipped specs are formatted; `--check` prints
//! a diff and exits 1; files are rewritten in place.

use proptest::prelude::*;

use stlc::check::{Limits, Program};
use stlc::driver::analyse;
use stlc::ir::print;

use super::common::{code, scratch, stlc, text};

/// What the checker made of a file, without spans: models, regions and specs.
fn meaning(p: &Program) -> Vec<String> {
    let mut out = Vec::new();
    for m in &p.models {
        let inputs: Vec<String> = m.inputs.iter().map(|i| format!("{} {} {}", i.name, i.lo, i.hi)).collect();
        out.push(format!("model {} {:?} {inputs:?} {:?} {:?}", m.name, m.states, m.dynamics.as_ref().map(|d| d.rows.iter().map(|r| format!("{:?} {}", r.coeffs, r.constant)).collect::<Vec<_>>()), m.init));
    }
    for s in &p.specs {
        let states = &p.model_of(s).states;
        out.push(format!("spec {} {} L={} split={:?}", s.name, print::formula(&s.formula, states), s.length, s.split.as_ref().map(|x| (x.points().to_vec(), x.tau().to_vec()))));
    }
    out
}

fn format(src: &str) -> String {
    let file = stlc::syntax::parse(src).unwrap_or_else(|d| panic!("{src}\n{d:?}"));
    stlc::syntax::format::format(src, &file).expect("lexes")
}

const BASE: &str = "model robot { state x, y; input ux in [-1, 1]; input uy in [-1, 1]; x' = x + ux; y' = y + uy; init x = 0, y = 5; }
region SAFE = box { x in [0, 8], y in [0, 7] };
region TARGET = box { x in [1, 3], y in [4, 6] };
formula patrol = always[0:35] eventually[0:5] TARGET;
spec s for robot = patrol and G[0,45] SAFE /\\ eventually[20:42] always[0:3] (x >= 5 and y <= 3) & PHI;
split s at 0, 15, 30, 45 tau 3;
";

/// Where comments and line breaks go, by token boundary.
#[derive(Debug, Clone)]
enum Gap {
    Space,
    Newline,
    Blank,
    Line(u8),
    Block(u8),
}

fn gap() -> impl Strategy<Value = Gap> {
    prop_oneof![
        6 => Just(Gap::Space),
        2 => Just(Gap::Newline),
        1 => Just(Gap::Blank),
        1 => any::<u8>().prop_map(Gap::Line),
        1 => any::<u8>().prop_map(Gap::Block),
    ]
}

/// `src` re-spaced: each token boundary gets the gap drawn for it.
fn respace(src: &str, gaps: &[Gap]) -> (String, Vec<String>) {
    let tokens: Vec<(usize, usize)> = stlc::syntax::lexer::lex(src).map(|t| t.map(|(a, _, b)| (a, b)).unwrap()).collect();
    let mut out = String::new();
    let mut comments = Vec::new();
    for (n, (a, b)) in tokens.iter().enumerate() {
        out.push_str(&src[*a..*b]);
        match &gaps[n % gaps.len()] {
            Gap::Space => out.push(' '),
            Gap::Newline => out.push('\n'),
            Gap::Blank => out.push_str("\n\n"),
            Gap::Line(k) => {
                let c = format!("// note {n} {k}");
                out.push_str(&format!(" {c}\n"));
                comments.push(c);
            }
            Gap::Block(k) => {
                let c = format!("/* block {n} {k} */");
                out.push_str(&format!(" {c} "));
                comments.push(c);
            }
        }
    }
    (out, comments)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn formatting_is_idempotent_and_keeps_meaning_and_comments(phi in super::gen::formula_text(), gaps in prop::collection::vec(gap(), 1..40)) {
        let src = BASE.replace("PHI", &format!("({phi})"));
        let (messy, comments) = respace(&src, &gaps);
        let once = format(&messy);
        let twice = format(&once);
        prop_assert_eq!(&once, &twice, "not idempotent on\n{}", messy);
        let before = analyse(messy.as_bytes(), &Limits::default(), false);
        let after = analyse(once.as_bytes(), &Limits::default(), false);
        // The same findings (a generated conjunct can make the file's split
        // invalid: G[0,0] F[0,0] leaves no room for τ = 3), and the same meaning.
        let findings = |a: &stlc::driver::Analysis| a.diagnostics.iter().map(|d| (d.code, d.message.clone())).collect::<Vec<_>>();
        prop_assert_eq!(findings(&before), findings(&after), "findings changed:\n{}\n---\n{}", messy, once);
        if let (Some(b), Some(a)) = (before.program(), after.program()) {
            prop_assert_eq!(meaning(b), meaning(a), "meaning changed:\n{}\n---\n{}", messy, once);
        }
        for c in &comments {
            prop_assert!(once.contains(c.as_str()), "lost {:?}:\n{}", c, once);
        }
        prop_assert!(once.lines().all(|l| !l.ends_with(' ')), "trailing spaces:\n{}", once);
    }
}

#[test]
fn alternative_spellings_become_canonical() {
    let out = format(BASE);
    assert!(out.contains("formula patrol = G[0,35] F[0,5] TARGET;"), "{out}");
    assert!(out.contains("& F[20,42] G[0,3] (x >= 5 & y <= 3)"), "{out}");
    for word in ["always", "eventually", " and ", "/\\"] {
        assert!(!out.contains(word), "{word} left in\n{out}");
    }
}

#[test]
fn shipped_specs_are_formatted_and_check_exits_1_with_a_diff() {
    let specs: Vec<String> = std::fs::read_dir(super::common::root().join("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "stl"))
        .map(|p| format!("specs/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    let mut args = vec!["fmt", "--check"];
    args.extend(specs.iter().map(String::as_str));
    let o = stlc(&args);
    assert_eq!(code(&o), 0, "shipped specs are not formatted:\n{}", text(&o.stdout));
    let dir = scratch("fmt");
    let messy = dir.join("messy.stl");
    std::fs::write(&messy, "model m { state x; }\nspec s = always[0:5] x>1;\n").unwrap();
    let o = stlc(&["fmt", "--check", messy.to_str().unwrap()]);
    assert_eq!(code(&o), 1);
    let diff = text(&o.stdout);
    assert!(diff.contains("-spec s = always[0:5] x>1;") && diff.contains("+spec s = G[0,5] x > 1;"), "{diff}");
    // Without --check the file is rewritten, and then it is formatted.
    assert_eq!(code(&stlc(&["fmt", messy.to_str().unwrap()])), 0);
    assert_eq!(std::fs::read_to_string(&messy).unwrap(), "model m {\n    state x;\n}\nspec s = G[0,5] x > 1;\n");
    assert_eq!(code(&stlc(&["fmt", "--check", messy.to_str().unwrap()])), 0);
    // A file that does not parse is reported, not touched.
    std::fs::write(&messy, "spec s = G[0,5 x;\n").unwrap();
    let o = stlc(&["fmt", messy.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(&messy).unwrap(), "spec s = G[0,5 x;\n");
}

/// Found from outside: the atomic rename gave a formatted file the mode of a
/// new file (0664 became 0644). Every in-place write keeps the file's
/// permissions: `fmt`, and `split --out` over an existing file.
#[cfg(unix)]
#[test]
fn rewriting_in_place_keeps_the_files_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("fmt-mode");
    let file = dir.join("m.stl");
    let out = dir.join("split.txt");
    for mode in [0o664, 0o600, 0o640, 0o444] {
        std::fs::write(&file, "model m {\n    state x;\n}\nspec s = G[0,3]   x >= 0;\n").unwrap();
        std::fs::write(&out, "old").unwrap();
        for f in [&file, &out] {
            std::fs::set_permissions(f, std::fs::Permissions::from_mode(mode)).unwrap();
        }
        let o = stlc(&["fmt", file.to_str().unwrap()]);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "model m {\n    state x;\n}\nspec s = G[0,3] x >= 0;\n", "rewritten");
        let o = stlc(&["split", file.to_str().unwrap(), "--kappa", "0,3", "--out", out.to_str().unwrap()]);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        assert_ne!(std::fs::read_to_string(&out).unwrap(), "old");
        for f in [&file, &out] {
            assert_eq!(std::fs::metadata(f).unwrap().permissions().mode() & 0o7777, mode, "{}", f.display());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    /// The IR's printed text (what `stlc check`, `split --emit stl` and the
    /// reports show) parses back to a formula with the same robustness: terms
    /// and affine predicates keep their meaning through the printer.
    #[test]
    fn printed_ir_parses_back_to_the_same_robustness(phi in super::gen::formula_text(), x in super::gen::trace()) {
        let lower = |text: &str| {
            let a = analyse(format!("model m {{ state x, y; }}\nspec s = {text};").as_bytes(), &Limits::default(), false);
            a.program().unwrap_or_else(|| panic!("{text}: {:?}", a.diagnostics)).specs[0].formula.clone()
        };
        let f = lower(&phi);
        let printed = print::formula(&f, &["x".to_string(), "y".to_string()]);
        let g = lower(&printed);
        for k in 0..x.len() {
            let (a, b) = (stlc::semantics::robustness(&f, &x, k), stlc::semantics::robustness(&g, &x, k));
            prop_assert!(a == b, "step {}: {} vs {} for {} printed {}", k, a, b, phi, printed);
        }
    }
}
