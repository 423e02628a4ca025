//! The tree-sitter grammar against stlc's own parser: every shipped spec and
//! every `ok` golden input parses with no ERROR or MISSING node; every `err`
//! golden input that stlc's parser rejects (E0001–E0005: a character, an
//! unterminated comment, an unexpected token, an early end, a formula where
//! arithmetic belongs) gives at least one; the queries
//! compile against the grammar. (The limits E0006–E0008 — nesting depth,
//! number range, file size — are beyond a grammar; an editor shows them as
//! diagnostics of the language server.)

use std::path::{Path, PathBuf};

fn parser() -> tree_sitter::Parser {
    let mut p = tree_sitter::Parser::new();
    p.set_language(&tree_sitter_stl::LANGUAGE.into()).expect("a compatible ABI");
    p
}

fn files(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(dir);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "stl")).collect();
    out.sort();
    out
}

fn first_error(node: tree_sitter::Node<'_>) -> Option<String> {
    if node.is_error() || node.is_missing() {
        return Some(format!("{} at {}", node.kind(), node.start_position()));
    }
    let mut cursor = node.walk();
    let children: Vec<_> = node.children(&mut cursor).collect();
    children.into_iter().find_map(first_error)
}

#[test]
fn accepts_what_stlc_parses() {
    let mut p = parser();
    let inputs: Vec<PathBuf> = files("specs").into_iter().chain(files("tests/data/ok")).chain(files("editors/vscode/test")).collect();
    assert!(inputs.len() > 10);
    for path in inputs {
        let text = std::fs::read_to_string(&path).unwrap();
        if stlc::syntax::parse(&text).is_err() {
            // The grammar tests' scope assertions are comments, but their specs
            // need not check; only files stlc parses count.
            continue;
        }
        let tree = p.parse(&text, None).unwrap();
        assert_eq!(first_error(tree.root_node()), None, "{}", path.display());
    }
}

#[test]
fn rejects_what_stlc_rejects() {
    let mut p = parser();
    let mut rejected = 0;
    for path in files("tests/data/err") {
        let bytes = std::fs::read(&path).unwrap();
        let Ok(text) = std::str::from_utf8(&bytes) else { continue };
        let Err(d) = stlc::syntax::parse(text) else { continue };
        if !["E0001", "E0002", "E0003", "E0004", "E0005"].contains(&d.code.0) {
            continue;
        }
        let tree = p.parse(text, None).unwrap();
        assert!(tree.root_node().has_error(), "{} parses without an error node", path.display());
        rejected += 1;
    }
    assert!(rejected >= 5, "only {rejected} syntax-error inputs");
    // Text as it is typed, each a syntax error for stlc.
    for text in ["spec s = G[0,5 x;", "model m { state x }", "spec = x > 1;", "region R = box { x in [0 8] };", "spec s = x > ;", "split s at ;", "spec s = (x > 1;", "model m { input u in [0, 1] }", "spec s = (x > 1) + 1 >= 0;", "spec s = abs(x >= 1) <= 2;", "spec s = (x > 1) <= 2;", "model m { state x; x' = x > 1; }"] {
        let d = stlc::syntax::parse(text).expect_err(text);
        assert!(["E0003", "E0004", "E0005"].contains(&d.code.0), "{text}: {}", d.code.0);
        assert!(p.parse(text, None).unwrap().root_node().has_error(), "{text} parses without an error node");
    }
}

#[test]
fn queries_compile() {
    let language: tree_sitter::Language = tree_sitter_stl::LANGUAGE.into();
    tree_sitter::Query::new(&language, tree_sitter_stl::HIGHLIGHTS_QUERY).expect("highlights.scm");
    tree_sitter::Query::new(&language, tree_sitter_stl::LOCALS_QUERY).expect("locals.scm");
}
