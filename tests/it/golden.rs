use std::path::{Path, PathBuf};

use stlc::check::Limits;
use stlc::diagnostics::{codes, render};
use stlc::driver::analyse;
use stlc::emit::summary::check_summary;
use stlc::syntax::printer;

fn data(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "stl"))
        .collect();
    files.sort();
    files
}

/// Compare with the golden file next to `input`, or write it under UPDATE_GOLDEN.
fn expect(input: &Path, ext: &str, actual: &str) {
    let golden = input.with_extension(ext);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&golden, actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&golden).unwrap_or_else(|_| panic!("missing {}; run with UPDATE_GOLDEN=1", golden.display()));
    assert_eq!(expected, actual, "output differs from {}", golden.display());
}

fn rel(p: &Path) -> String {
    p.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap().to_string_lossy().into_owned()
}

#[test]
fn ok_inputs_check_clean_and_match_their_summaries() {
    let files = data("ok");
    assert!(!files.is_empty());
    for path in files {
        let a = analyse(&std::fs::read(&path).unwrap(), &Limits::default(), true);
        assert!(a.diagnostics.iter().all(|d| !d.is_error()), "{}:\n{}", path.display(), render(&a.diagnostics, Some(&stlc::diagnostics::Source::file(&rel(&path), &a.source)), false));
        let mut out = printer::file(a.file.as_ref().unwrap());
        out.push_str("---\n");
        out.push_str(&check_summary(a.program().unwrap()));
        expect(&path, "out", &out);
    }
}

#[test]
fn shipped_specs_are_lint_clean() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs");
    let mut n = 0;
    for e in std::fs::read_dir(root).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|e| e != "stl") {
            continue;
        }
        n += 1;
        let a = analyse(&std::fs::read(&path).unwrap(), &Limits::default(), true);
        assert!(a.diagnostics.is_empty(), "{}:\n{}", path.display(), render(&a.diagnostics, Some(&stlc::diagnostics::Source::file(&rel(&path), &a.source)), false));
    }
    assert!(n >= 5, "the case study and at least four more missions");
}

#[test]
fn err_inputs_report_their_code_and_match_their_renderings() {
    let files = data("err");
    for path in files {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let code = &stem[..5];
        let a = analyse(&std::fs::read(&path).unwrap(), &Limits::default(), true);
        assert!(a.diagnostics.iter().any(|d| d.code.0 == code), "{stem}: expected {code}, got {:?}", a.diagnostics.iter().map(|d| d.code.0).collect::<Vec<_>>());
        if code.starts_with('E') {
            assert!(a.has_errors());
        }
        expect(&path, "err", &render(&a.diagnostics, Some(&stlc::diagnostics::Source::file(&rel(&path), &a.source)), false));
    }
}

/// Codes that cannot be triggered by a small source file, and the test that covers each.
const COVERED_ELSEWHERE: &[(&str, &str)] = &[
    ("E0008", "cli::file_over_the_size_limit_is_refused"),
    ("E0204", "golden::synthesis_needs_dynamics"),
    ("E0408", "cli::split_refuses_spec_outside_fragment"),
    ("E0410", "cli::split_without_points_is_a_usage_error"),
    ("E0411", "cli::split_needs_spec_choice"),
    ("E0306", "hardening::jobs_over_a_limit_are_refused_before_they_are_built"),
    ("E0501", "cli::monitor_rejects_bad_traces_with_line_and_column"),
    ("E0502", "logs::time_errors_name_the_row"),
    ("W0501", "bags::a_recording_cut_short_is_read_up_to_its_last_complete_chunk"),
    ("E0601", "hardening::every_error_is_a_diagnostic_with_a_code_in_json"),
    ("E0602", "hardening::every_error_is_a_diagnostic_with_a_code_in_json"),
    ("E0603", "synth::asking_for_highs_without_it_is_a_usage_error"),
    ("E0604", "hardening::internal_errors_render_with_their_code"),
];

#[test]
fn every_code_has_a_golden_err_case() {
    let stems: Vec<String> = data("err").iter().map(|p| p.file_stem().unwrap().to_string_lossy()[..5].to_string()).collect();
    for info in codes::ALL {
        let c = info.code.0;
        assert!(stems.iter().any(|s| s == c) || COVERED_ELSEWHERE.iter().any(|(e, _)| *e == c), "no test input for {c}");
    }
}

#[test]
fn every_code_is_documented_with_an_example() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/language.md")).unwrap();
    for info in codes::ALL {
        assert!(doc.contains(&format!("### {}", info.code.0)), "docs/language.md has no section for {}", info.code.0);
    }
}

#[test]
fn synthesis_needs_dynamics() {
    let src = b"model log { state x; }\nspec s = G[0,3] x >= 0;\n";
    let a = analyse(src, &Limits::default(), false);
    let program = a.program().unwrap();
    let err = program.models[0].plant().unwrap_err();
    assert_eq!(err.code, codes::MODEL_NO_DYNAMICS);
    let label = &err.primary.as_ref().unwrap().message;
    assert!(label.contains("no inputs"), "{label}");
    let full = analyse(&std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/robot_monitoring.stl")).unwrap(), &Limits::default(), false);
    assert!(full.program().unwrap().models[0].plant().is_ok());
}

#[test]
fn case_study_is_classified_as_in_the_paper() {
    let a = analyse(&std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/robot_monitoring.stl")).unwrap(), &Limits::default(), false);
    let spec = a.program().unwrap().spec("monitoring").unwrap();
    assert_eq!(spec.length, 45);
    let classes: Vec<(&str, u32, u32)> = spec.conjuncts.iter().map(|c| (c.kind_name(), c.complete_interval().a, c.complete_interval().b)).collect();
    assert_eq!(classes, vec![("progress", 0, 40), ("progress", 15, 45), ("target", 20, 45), ("safety", 0, 45)]);
    let plan = spec.split.as_ref().unwrap();
    assert_eq!(plan.points(), [0, 15, 30, 45]);
    assert_eq!(plan.tau(), [3, 3]);
}

#[test]
fn editor_grammars_know_every_keyword() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("editors");
    let vim = std::fs::read_to_string(root.join("vim/syntax/stl.vim")).unwrap();
    let tm = std::fs::read_to_string(root.join("textmate/stl.tmLanguage.json")).unwrap();
    let tm: serde_json::Value = serde_json::from_str(&tm).expect("the TextMate grammar is JSON");
    let patterns = tm["patterns"].to_string();
    for kw in stlc::syntax::lexer::KEYWORDS {
        let toks: Vec<_> = stlc::syntax::lexer::lex(kw).collect();
        assert!(matches!(toks[..], [Ok((_, ref t, _))] if !matches!(t, stlc::syntax::lexer::Tok::Ident(_))), "`{kw}` is a keyword of the lexer");
        let in_vim = vim.lines().any(|l| l.starts_with("syn keyword") && l.split_whitespace().skip(3).any(|w| w == *kw));
        assert!(in_vim, "editors/vim/syntax/stl.vim lacks keyword `{kw}`");
        assert!(patterns.contains(&format!("|{kw}|")) || patterns.contains(&format!("({kw}|")) || patterns.contains(&format!("|{kw})")), "the TextMate grammar lacks `{kw}`");
    }
    // Both match the operator letters as one character class before `[`.
    let class = |text: &str| {
        text.split('[')
            .skip(1)
            .filter_map(|rest| rest.split_once(']'))
            .map(|(inside, _)| inside.to_string())
            .find(|inside| inside.starts_with("GFU"))
            .unwrap_or_default()
    };
    for op in stlc::syntax::lexer::OPERATOR_LETTERS {
        assert!(
            class(&vim).contains(op) && class(&patterns).contains(op),
            "the vim or TextMate grammar lacks the operator letter {op}"
        );
    }
    // The tree-sitter grammar spells every keyword and operator letter as a
    // literal, and its highlighting query names every keyword.
    let ts = std::fs::read_to_string(root.join("tree-sitter-stl/grammar.js")).unwrap();
    let highlights = std::fs::read_to_string(root.join("tree-sitter-stl/queries/highlights.scm")).unwrap();
    for kw in stlc::syntax::lexer::KEYWORDS.iter().chain(stlc::syntax::lexer::OPERATOR_LETTERS) {
        assert!(ts.contains(&format!("'{kw}'")), "the tree-sitter grammar lacks `{kw}`");
    }
    for kw in ["model", "state", "input", "init", "step", "region", "formula", "spec", "for", "split", "at", "tau", "in", "box", "not", "and", "or", "implies"] {
        assert!(highlights.contains(&format!("\"{kw}\"")), "highlights.scm lacks `{kw}`");
    }
    // The functions of terms are coloured where they are called.
    for (f, _) in stlc::syntax::FUNCTIONS {
        assert!(vim.contains(&format!("\\<{f}\\ze\\s*(")), "the vim grammar lacks the function `{f}`");
        assert!(patterns.contains(&format!("\\\\b{f}(?=")), "the TextMate grammar lacks the function `{f}`");
    }
    assert!(highlights.contains("(call function: (identifier) @function.builtin)"), "highlights.scm lacks calls");
    // The language server's semantic tokens: one legend entry per token type,
    // and keywords among them.
    let legend = stlc::ide::features::TOKEN_TYPES;
    assert_eq!(legend.len(), stlc::ide::features::TokenType::Builtin as usize + 1);
    assert!(legend.contains(&"keyword") && legend.contains(&"operator"));
}
