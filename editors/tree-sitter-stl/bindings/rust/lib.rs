//! The tree-sitter grammar of stlc's `.stl` language, for Rust.
//!
//! ```
//! let mut parser = tree_sitter::Parser::new();
//! parser.set_language(&tree_sitter_stl::LANGUAGE.into()).unwrap();
//! let tree = parser.parse("model m { state x; }\nspec s = G[0,5] x > 1;\n", None).unwrap();
//! assert!(!tree.root_node().has_error());
//! ```

use tree_sitter_language::LanguageFn;

extern "C" {
    fn tree_sitter_stl() -> *const ();
}

/// The grammar, for `tree_sitter::Parser::set_language`.
// SAFETY: `tree_sitter_stl` is the generated parser's entry point; it returns a
// pointer to a static language definition.
pub const LANGUAGE: LanguageFn = unsafe { LanguageFn::from_raw(tree_sitter_stl) };

/// The highlighting query.
pub const HIGHLIGHTS_QUERY: &str = include_str!("../../queries/highlights.scm");

/// The locals query (definitions and references).
pub const LOCALS_QUERY: &str = include_str!("../../queries/locals.scm");
