//! Front of the pipeline: source bytes → tokens → AST with spans.

pub mod ast;
pub(crate) mod build;
pub mod format;
pub mod lexer;
pub mod printer;

pub use build::FUNCTIONS;


use lalrpop_util::ParseError;

use crate::diagnostics::{codes, Diagnostic};
use build::SyntaxError;
use lexer::{LexError, Tok};
use crate::span::Span;

lalrpop_util::lalrpop_mod!(
    #[allow(clippy::all, unused_parens, dead_code)]
    grammar,
    "/stl.rs"
);

/// Largest source file stlc reads, in bytes. Specs are small; the limit keeps a
/// stray multi-gigabyte input from being read whole.
pub const MAX_SOURCE_BYTES: usize = 16 * 1024 * 1024;

/// The bytes of a source file as text, or a diagnostic pointing at the first byte
/// that is not UTF-8 (or at the end of the limit).
pub fn decode(bytes: &[u8]) -> Result<&str, Diagnostic> {
    if bytes.len() > MAX_SOURCE_BYTES {
        return Err(Diagnostic::new(
            codes::FILE_TOO_LARGE,
            Span::new(0, 0),
            format!("the file is {} bytes; stlc reads source files of at most {} bytes", bytes.len(), MAX_SOURCE_BYTES),
        )
        .help("split the specification into several files"));
    }
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        Diagnostic::new(codes::FILE_NOT_UTF8, Span::new(at, at), format!("the file is not UTF-8 text: invalid byte 0x{:02x} at offset {at}", bytes[at]))
            .label("invalid UTF-8 starts here")
    })
}

/// Parse a whole file. Syntax errors stop the parse: the first one is reported.
pub fn parse(source: &str) -> Result<ast::File, Diagnostic> {
    check_parentheses(source)?;
    let tokens = lexer::lex(source).map(|t| t.map_err(|(e, span)| SyntaxError::Lex(e, span)));
    grammar::FileParser::new().parse(tokens).map_err(|e| parse_error(source, e))
}

/// Parentheses make no tree node, but a file nested deeper than any person writes
/// is refused like deep operator nesting (E0006), before the parser runs.
fn check_parentheses(source: &str) -> Result<(), Diagnostic> {
    let mut depth = 0u32;
    for (l, tok, r) in lexer::lex(source).flatten() {
        match tok {
            Tok::LParen => {
                depth += 1;
                if depth > build::MAX_NESTING {
                    return Err(syntax_error(source, SyntaxError::TooDeep(Span::new(l, r))));
                }
            }
            Tok::RParen => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

/// How a terminal of the grammar reads in a message.
fn describe_terminal(t: &str) -> String {
    match t {
        "IDENT" => "a name".into(),
        "NUM" => "a number".into(),
        "PRIMED" => "a primed state (`x'`)".into(),
        "BLOCK_COMMENT" => "a comment".into(),
        t => format!("`{}`", t.trim_matches('"').replace("\\\\", "\\")),
    }
}

fn describe_token(tok: &Tok<'_>, source: &str, span: Span) -> String {
    match tok {
        Tok::Ident(s) => format!("name `{s}`"),
        Tok::Num(s) => format!("number `{s}`"),
        Tok::Primed(s) => format!("`{s}'`"),
        _ => format!("`{}`", &source[span.range()]),
    }
}

/// Alternative spellings are left out of "expected" lists when the canonical token
/// is in them: `&` stands for `and` and `/\`.
const ALTERNATIVES: &[(&str, &str)] = &[
    ("\"until\"", "\"U\""),
    ("\"and\"", "\"&\""),
    ("\"/\\\\\"", "\"&\""),
    ("\"or\"", "\"|\""),
    ("\"\\\\/\"", "\"|\""),
    ("\"implies\"", "\"->\""),
    ("\"always\"", "\"G\""),
    ("\"eventually\"", "\"F\""),
    ("\"once\"", "\"O\""),
    ("\"historically\"", "\"H\""),
    ("\"since\"", "\"S\""),
    ("\"not\"", "\"!\""),
];

fn expected_list(expected: &[String]) -> String {
    let shown = expected.iter().filter(|t| !ALTERNATIVES.iter().any(|(alt, canon)| t.as_str() == *alt && expected.iter().any(|e| e == canon)));
    let mut items: Vec<String> = shown.map(|t| describe_terminal(t)).collect();
    items.dedup();
    match items.len() {
        0 => String::new(),
        1 => format!("expected {}", items[0]),
        n if n <= 8 => format!("expected one of {}", items.join(", ")),
        _ => format!("expected one of {}, …", items[..8].join(", ")),
    }
}

fn parse_error(source: &str, e: ParseError<usize, Tok<'_>, SyntaxError>) -> Diagnostic {
    match e {
        ParseError::InvalidToken { location } => {
            Diagnostic::new(codes::LEX_UNEXPECTED, Span::new(location, location + 1), "unexpected character")
        }
        ParseError::UnrecognizedEof { location, expected } => {
            let exp = expected_list(&expected);
            Diagnostic::new(codes::SYNTAX_EOF, Span::new(location, location), "unexpected end of file")
                .label(if exp.is_empty() { "the file ends here".to_string() } else { format!("{exp} here") })
                .help("every declaration ends with `;`, and every `{`, `(` and `[` needs its closing bracket")
        }
        ParseError::UnrecognizedToken { token: (l, tok, r), expected } => {
            let span = Span::new(l, r);
            let found = describe_token(&tok, source, span);
            let exp = expected_list(&expected);
            let mut d = Diagnostic::new(codes::SYNTAX_UNEXPECTED, span, format!("unexpected {found}"))
                .label(if exp.is_empty() { "not allowed here".to_string() } else { exp.clone() });
            if let Some(help) = syntax_help(&tok, &expected, &source[..l]) {
                d = d.help(help);
            }
            d
        }
        ParseError::ExtraToken { token: (l, tok, r) } => {
            let span = Span::new(l, r);
            Diagnostic::new(codes::SYNTAX_UNEXPECTED, span, format!("unexpected {}", describe_token(&tok, source, span)))
        }
        ParseError::User { error } => syntax_error(source, error),
    }
}

/// Targeted advice for common mistakes.
fn syntax_help(tok: &Tok<'_>, expected: &[String], before: &str) -> Option<String> {
    let expects = |t: &str| expected.iter().any(|e| e == t);
    let previous_word = before.trim_end().rsplit(|c: char| !c.is_alphanumeric() && c != '_').next().unwrap_or("");
    let temporal = ["G", "F", "U", "O", "H", "S", "always", "eventually", "until", "once", "historically", "since"];
    if temporal.contains(&previous_word) && !matches!(tok, Tok::LBracket) {
        return Some(format!("a temporal operator needs an interval: `{previous_word}[0,10] ...`"));
    }
    match tok {
        Tok::U | Tok::Until if !expects("\"U\"") => Some(
            "`U` does not chain: write `(f U[a,b] g) U[c,d] h` or `f U[a,b] (g U[c,d] h)`".into(),
        ),
        Tok::S | Tok::Since if !expects("\"S\"") => Some(
            "`S` does not chain: write `(f S[a,b] g) S[c,d] h` or `f S[a,b] (g S[c,d] h)`".into(),
        ),
        Tok::Lt | Tok::Le | Tok::Gt | Tok::Ge => {
            Some("comparisons do not chain: write `0 <= x & x <= 3`, or `box { x in [0, 3] }`".into())
        }
        _ if expects("\";\"") => Some("declarations end with `;`".into()),
        Tok::Ident(_) if expects("\"[\"") => Some("a temporal operator needs an interval: `G[0,10] f`".into()),
        _ => None,
    }
}

fn syntax_error(source: &str, e: SyntaxError) -> Diagnostic {
    match e {
        SyntaxError::Lex(LexError::Unexpected, span) => {
            let ch = source.get(span.range()).unwrap_or("");
            Diagnostic::new(codes::LEX_UNEXPECTED, span, format!("unexpected character `{}`", ch.escape_debug()))
                .label("no token starts with this character")
        }
        SyntaxError::Lex(LexError::UnterminatedComment, span) => {
            Diagnostic::new(codes::LEX_UNTERMINATED_COMMENT, Span::new(span.start, span.start + 2), "unterminated block comment")
                .label("this comment is never closed")
                .help("close it with `*/`")
        }
        SyntaxError::Sort { expected, found, span } => Diagnostic::new(codes::SYNTAX_SORT, span, format!("expected {expected}, found {found}"))
            .label(format!("this is {found}"))
            .help("arithmetic combines numbers and state variables; formulas combine with `&`, `|`, `->`"),
        SyntaxError::UnknownFunction { name, arguments, span } => {
            let plural = |n: usize| if n == 1 { "" } else { "s" };
            let known = build::FUNCTIONS.iter().map(|(f, n)| format!("`{f}` ({n} argument{})", plural(*n))).collect::<Vec<_>>().join(", ");
            let message = match build::FUNCTIONS.iter().find(|(f, _)| *f == name) {
                Some((_, n)) => format!("`{name}` takes {n} argument{}, not {arguments}", plural(*n)),
                None => format!("unknown function `{name}`"),
            };
            Diagnostic::new(codes::SYNTAX_UNKNOWN_FUNCTION, span, message).label("called here").help(format!("the functions of a term are {known}"))
        }
        SyntaxError::TooDeep(span) => Diagnostic::new(
            codes::SYNTAX_TOO_DEEP,
            Span::new(span.start, span.start.saturating_add(1).min(span.end)),
            format!("expression nested more than {} levels deep", build::MAX_NESTING),
        )
        .label("the nesting limit is exceeded inside this expression")
        .help("name parts of it with `formula NAME = …;`, or write long chains of `&`/`|` without parentheses"),
        SyntaxError::BadNumber(span) => Diagnostic::new(codes::SYNTAX_BAD_NUMBER, span, "number out of range").label("not a finite number"),
    }
}
