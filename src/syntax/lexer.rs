//! The lexer: `.stl` text to tokens with byte spans.
//!
//! Driven by logos and handed to the LALRPOP parser as an external lexer, because
//! logos gives us what LALRPOP's built-in lexer cannot: block comments with an error
//! for an unterminated one, the primed names of next-state equations (`x'`) as one
//! token, and a keyword table ([`KEYWORDS`]) that the editor grammars are tested
//! against. The single letters `G`, `F`, `U` (future) and `O`, `H`, `S` (past) are
//! tokens of their own; the grammar decides whether one is an operator (followed by an interval) or a name.

use logos::Logos;

use crate::span::Span;

/// A lexical error: what was found, where.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum LexError {
    /// A character that starts no token.
    #[default]
    Unexpected,
    /// `/*` with no matching `*/`.
    UnterminatedComment,
}

fn block_comment<'s>(lex: &mut logos::Lexer<'s, Tok<'s>>) -> logos::FilterResult<(), LexError> {
    match lex.remainder().find("*/") {
        Some(end) => {
            lex.bump(end + 2);
            logos::FilterResult::Skip
        }
        None => {
            lex.bump(lex.remainder().len());
            logos::FilterResult::Error(LexError::UnterminatedComment)
        }
    }
}

/// Tokens of the language. Alternative spellings (`and`, `/\`) are distinct tokens so
/// that the linter can point at non-canonical spelling; the grammar maps them to the
/// same tree.
#[derive(Logos, Debug, Clone, Copy, PartialEq)]
#[logos(error = LexError)]
#[logos(skip r"[ \t\r\n\f]+")]
#[logos(skip(r"//[^\n]*", allow_greedy = true))]
pub enum Tok<'s> {
    /// `/*`
    #[token("/*", block_comment)]
    BlockComment,

    /// `model`
    #[token("model")]
    Model,
    /// `state`
    #[token("state")]
    State,
    /// `input`
    #[token("input")]
    Input,
    /// `init`
    #[token("init")]
    Init,
    /// `step`
    #[token("step")]
    Step,
    /// `in`
    #[token("in")]
    In,
    /// `region`
    #[token("region")]
    Region,
    /// `box`
    #[token("box")]
    Box,
    /// `formula`
    #[token("formula")]
    Formula,
    /// `spec`
    #[token("spec")]
    Spec,
    /// `for`
    #[token("for")]
    For,
    /// `split`
    #[token("split")]
    Split,
    /// `at`
    #[token("at")]
    At,
    /// `tau`
    #[token("tau")]
    Tau,
    /// `true`
    #[token("true")]
    True,
    /// `false`
    #[token("false")]
    False,

    /// `G`
    #[token("G", priority = 3)]
    G,
    /// `F`
    #[token("F", priority = 3)]
    F,
    /// `U`
    #[token("U", priority = 3)]
    U,
    /// `always`
    #[token("always")]
    Always,
    /// `eventually`
    #[token("eventually")]
    Eventually,
    /// `until`
    #[token("until")]
    Until,
    /// `O` (once)
    #[token("O", priority = 3)]
    O,
    /// `H` (historically)
    #[token("H", priority = 3)]
    H,
    /// `S` (since)
    #[token("S", priority = 3)]
    S,
    /// `once`
    #[token("once")]
    Once,
    /// `historically`
    #[token("historically")]
    Historically,
    /// `since`
    #[token("since")]
    Since,

    /// `!`
    #[token("!")]
    Bang,
    /// `not`
    #[token("not")]
    Not,
    /// `&`
    #[token("&")]
    Amp,
    /// `and`
    #[token("and")]
    And,
    /// `/\`
    #[token("/\\")]
    Wedge,
    /// `|`
    #[token("|")]
    Pipe,
    /// `or`
    #[token("or")]
    Or,
    /// `\/`
    #[token("\\/")]
    Vee,
    /// `->`
    #[token("->")]
    Arrow,
    /// `implies`
    #[token("implies")]
    Implies,

    /// `<=`
    #[token("<=")]
    Le,
    /// `>=`
    #[token(">=")]
    Ge,
    /// `<`
    #[token("<")]
    Lt,
    /// `>`
    #[token(">")]
    Gt,
    /// `=`
    #[token("=")]
    Eq,
    /// `+`
    #[token("+")]
    Plus,
    /// `-`
    #[token("-")]
    Minus,
    /// `*`
    #[token("*")]
    Star,
    /// `/`
    #[token("/")]
    Slash,

    /// `(`
    #[token("(")]
    LParen,
    /// `)`
    #[token(")")]
    RParen,
    /// `[`
    #[token("[")]
    LBracket,
    /// `]`
    #[token("]")]
    RBracket,
    /// `{`
    #[token("{")]
    LBrace,
    /// `}`
    #[token("}")]
    RBrace,
    /// `,`
    #[token(",")]
    Comma,
    /// `:`
    #[token(":")]
    Colon,
    /// `;`
    #[token(";")]
    Semi,

    /// A name followed by a prime: the left side of a next-state equation.
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*'", |lex| { let s = lex.slice(); &s[..s.len() - 1] })]
    Primed(&'s str),
    /// A name: a state, input, region, formula, spec or model.
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*")]
    Ident(&'s str),
    /// A non-negative decimal literal; signs are operators of the grammar.
    #[regex(r"[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?")]
    Num(&'s str),
}

/// Every reserved word of the language. The editor grammars under `editors/` are
/// tested against this list, so adding a keyword here without them fails a test.
pub const KEYWORDS: &[&str] = &[
    "model", "state", "input", "init", "step", "in", "region", "box", "formula", "spec", "for", "split",
    "at", "tau", "true", "false", "always", "eventually", "until", "once", "historically", "since", "not",
    "and", "or", "implies",
];

/// Temporal operator letters: reserved only where an interval follows.
pub const OPERATOR_LETTERS: &[&str] = &["G", "F", "U", "O", "H", "S"];

impl Tok<'_> {
    /// The spelling the canonical printer uses for this token, where the token is an
    /// alternative spelling of an operator.
    pub fn canonical_spelling(&self) -> Option<&'static str> {
        match self {
            Tok::Always => Some("G"),
            Tok::Eventually => Some("F"),
            Tok::Until => Some("U"),
            Tok::Once => Some("O"),
            Tok::Historically => Some("H"),
            Tok::Since => Some("S"),
            Tok::Not => Some("!"),
            Tok::And | Tok::Wedge => Some("&"),
            Tok::Or | Tok::Vee => Some("|"),
            Tok::Implies => Some("->"),
            _ => None,
        }
    }
}

/// One token or error with its byte span, in the form LALRPOP's external lexer takes.
pub type LexItem<'s> = Result<(usize, Tok<'s>, usize), (LexError, Span)>;

/// The spans of every comment of `source`: `//` to the end of its line (the
/// line break excluded), `/* … */` (to the end of the text when unterminated).
/// The language has no string literals, so `//` and `/*` always start a comment.
pub fn comment_spans(source: &str) -> Vec<Span> {
    let b = source.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < b.len() {
        match (b[i], b[i + 1]) {
            (b'/', b'/') => {
                let end = source[i..].find('\n').map_or(source.len(), |n| i + n);
                out.push(Span::new(i, end));
                i = end;
            }
            (b'/', b'*') => {
                let end = source[i + 2..].find("*/").map_or(source.len(), |n| i + 2 + n + 2);
                out.push(Span::new(i, end));
                i = end;
            }
            _ => i += 1,
        }
    }
    out
}

/// Tokenise `source`, skipping whitespace and comments.
pub fn lex(source: &str) -> impl Iterator<Item = LexItem<'_>> {
    Tok::lexer(source).spanned().map(|(tok, range)| match tok {
        Ok(tok) => Ok((range.start, tok, range.end)),
        Err(err) => Err((err, Span::new(range.start, range.end))),
    })
}
