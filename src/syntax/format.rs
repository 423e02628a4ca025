//! `stlc fmt`: the canonical layout of a `.stl` file, comments kept.
//!
//! The formatter re-emits the file's tokens, so it cannot change what the file
//! means: only spelling and whitespace change.
//! - Spelling: the canonical operators (`always[a:b]` → `G[a,b]`, `eventually` →
//!   `F`, `until` → `U`, `not` → `!`, `and`/`/\` → `&`, `or`/`\/` → `|`, `implies`
//!   → `->`); names and numbers as written.
//! - Spacing: binary operators between spaces, `G[0,35]` tight, `in [0, 8]` and
//!   lists with a space after each comma, `box { … }` with spaces inside.
//! - Lines: one declaration per line inside a model, indented four spaces; a
//!   definition or spec on one line when it fits in [`WIDTH`] columns and holds no
//!   comment, otherwise its top-level conjuncts one per line (`      a` then
//!   `    & b`), as in the README's tour.
//! - Comments stay where they were: a comment that ended a line still ends it
//!   (trailing comments of neighbouring lines aligned), a comment on its own line
//!   stays on its own line, indented like the code around it.
//! - Blank lines: where the source had one or more between two declarations or
//!   comments, there is exactly one.
//!
//! Formatting a formatted file changes nothing (property-tested, with comments at
//! random token boundaries, together with "same IR" and "no comment lost").

use super::ast::{File, FormulaKind, Item};
use super::lexer::{self, Tok};

/// The line width the formatter keeps to where it can.
pub const WIDTH: usize = 100;

/// A comment in the source.
#[derive(Debug, Clone)]
struct Comment {
    start: usize,
    text: String,
}

/// One token or comment, in source order.
#[derive(Debug, Clone)]
enum Element {
    Token { start: usize, end: usize, text: String, kind: Kind },
    Comment { start: usize, text: String, own_line: bool, line: bool },
}

/// What a token is, for spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Word,
    Temporal,
    Binary,
    Not,
    Minus,
    Open(Bracket),
    Close(Bracket),
    Comma,
    Semi,
    Equals,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Bracket {
    Paren,
    /// `[a,b]` after a temporal operator.
    Interval,
    /// `[lo, hi]` elsewhere.
    Square,
    Brace,
}

/// Every comment of `source`, line comments without their trailing blanks.
fn comments(source: &str) -> Vec<Comment> {
    lexer::comment_spans(source)
        .into_iter()
        .map(|s| {
            let text = &source[s.start..s.end];
            Comment { start: s.start, text: if text.starts_with("//") { text.trim_end().to_string() } else { text.to_string() } }
        })
        .collect()
}

fn canonical(tok: &Tok<'_>, slice: &str) -> (String, Kind) {
    let s = |t: &str| t.to_string();
    match tok {
        Tok::G | Tok::Always => (s("G"), Kind::Temporal),
        Tok::F | Tok::Eventually => (s("F"), Kind::Temporal),
        Tok::U | Tok::Until => (s("U"), Kind::Temporal),
        Tok::O | Tok::Once => (s("O"), Kind::Temporal),
        Tok::H | Tok::Historically => (s("H"), Kind::Temporal),
        Tok::S | Tok::Since => (s("S"), Kind::Temporal),
        Tok::Bang | Tok::Not => (s("!"), Kind::Not),
        Tok::Amp | Tok::And | Tok::Wedge => (s("&"), Kind::Binary),
        Tok::Pipe | Tok::Or | Tok::Vee => (s("|"), Kind::Binary),
        Tok::Arrow | Tok::Implies => (s("->"), Kind::Binary),
        Tok::Le | Tok::Ge | Tok::Lt | Tok::Gt | Tok::Plus | Tok::Star | Tok::Slash => (s(slice), Kind::Binary),
        Tok::Minus => (s("-"), Kind::Minus),
        Tok::Eq => (s("="), Kind::Equals),
        Tok::LParen => (s("("), Kind::Open(Bracket::Paren)),
        Tok::RParen => (s(")"), Kind::Close(Bracket::Paren)),
        Tok::LBracket => (s("["), Kind::Open(Bracket::Square)),
        Tok::RBracket => (s("]"), Kind::Close(Bracket::Square)),
        Tok::LBrace => (s("{"), Kind::Open(Bracket::Brace)),
        Tok::RBrace => (s("}"), Kind::Close(Bracket::Brace)),
        // `[a:b]` is `[a,b]`.
        Tok::Comma | Tok::Colon => (s(","), Kind::Comma),
        Tok::Semi => (s(";"), Kind::Semi),
        Tok::Primed(name) => (format!("{name}'"), Kind::Word),
        _ => (s(slice), Kind::Word),
    }
}

/// The file's tokens and comments in order, or `None` when it does not lex.
fn elements(source: &str) -> Option<Vec<Element>> {
    let mut tokens = Vec::new();
    for item in lexer::lex(source) {
        let (start, tok, end) = item.ok()?;
        let (text, kind) = canonical(&tok, &source[start..end]);
        tokens.push(Element::Token { start, end, text, kind });
    }
    // Interval brackets: a `[` right after a temporal operator.
    for i in 1..tokens.len() {
        if let (Element::Token { kind: Kind::Temporal, .. }, Element::Token { kind: k @ Kind::Open(Bracket::Square), .. }) = (&tokens[i - 1].clone(), &mut tokens[i]) {
            *k = Kind::Open(Bracket::Interval);
        }
    }
    let mut out: Vec<Element> = Vec::new();
    let mut cs = comments(source).into_iter().peekable();
    let push_comment = |c: Comment, out: &mut Vec<Element>| {
        let before = &source[..c.start];
        let line_start = before.rfind('\n').map_or(0, |n| n + 1);
        let own_line = source[line_start..c.start].trim().is_empty();
        let line = c.text.starts_with("//") || c.text.contains('\n');
        out.push(Element::Comment { start: c.start, text: c.text, own_line, line });
    };
    for t in tokens {
        let Element::Token { start, .. } = &t else { continue };
        while cs.peek().is_some_and(|c| c.start < *start) {
            let c = cs.next()?;
            push_comment(c, &mut out);
        }
        out.push(t);
    }
    for c in cs {
        push_comment(c, &mut out);
    }
    Some(out)
}

fn start_of(e: &Element) -> usize {
    match e {
        Element::Token { start, .. } | Element::Comment { start, .. } => *start,
    }
}

fn end_of(e: &Element) -> usize {
    match e {
        Element::Token { end, .. } => *end,
        Element::Comment { start, text, .. } => start + text.len(),
    }
}

/// A line of output: indentation, code, and a trailing comment.
#[derive(Debug, Default)]
struct Line {
    indent: usize,
    code: String,
    comment: Option<String>,
    /// A blank line goes before this one.
    blank_before: bool,
    /// For a one-line `region`/`formula` definition: where its ` = ` is, so that
    /// neighbouring definitions line up their `=`.
    equals: Option<usize>,
}

/// Where a token starts a new line, and at which indentation.
type Breaks = std::collections::HashMap<usize, usize>;

struct Printer {
    lines: Vec<Line>,
    /// Indentation of a line continued after a line comment.
    continuation: usize,
    /// The previous token's kind, for spacing (None at a line start).
    prev: Option<Kind>,
    /// Whether the previous token was a sign rather than a subtraction.
    prev_unary_minus: bool,
    brackets: Vec<Bracket>,
    blank_pending: bool,
}

impl Printer {
    fn current(&mut self) -> &mut Line {
        if self.lines.is_empty() {
            self.lines.push(Line::default());
        }
        let last = self.lines.len() - 1;
        &mut self.lines[last]
    }

    fn line_is_empty(&self) -> bool {
        self.lines.last().is_none_or(|l| l.code.is_empty() && l.comment.is_none())
    }

    /// Start a new line at `indent` (reusing the current one if it is empty).
    fn open_line(&mut self, indent: usize) {
        let blank = std::mem::take(&mut self.blank_pending) && self.lines.iter().any(|l| !l.code.is_empty() || l.comment.is_some());
        if self.line_is_empty() && !self.lines.is_empty() {
            let l = self.current();
            l.indent = indent;
            l.blank_before |= blank;
        } else {
            self.lines.push(Line { indent, blank_before: blank, ..Line::default() });
        }
        self.prev = None;
    }

    /// A comment on a line of its own.
    fn own_line_comment(&mut self, text: &str, indent: usize) {
        self.open_line(indent);
        self.current().code.push_str(text);
        let continuation = self.continuation;
        self.open_line(continuation);
    }

    /// A comment at the end of the current line.
    fn trailing_comment(&mut self, text: &str, line: bool) {
        if line {
            self.current().comment = Some(text.to_string());
            let continuation = self.continuation;
            self.open_line(continuation);
        } else {
            let l = self.current();
            if !l.code.is_empty() {
                l.code.push(' ');
            }
            l.code.push_str(text);
            self.prev = Some(Kind::Word);
        }
    }

    fn token(&mut self, text: &str, kind: Kind) {
        let space = match (self.prev, kind) {
            (None, _) => false,
            (Some(Kind::Open(b)), _) => b == Bracket::Brace,
            (_, Kind::Close(b)) => b == Bracket::Brace,
            (_, Kind::Comma | Kind::Semi) => false,
            (Some(Kind::Comma), _) => self.brackets.last() != Some(&Bracket::Interval),
            (Some(Kind::Not), _) => false,
            (Some(Kind::Temporal), Kind::Open(Bracket::Interval)) => false,
            // A name right before `(` is a call: `abs(x)`.
            (Some(Kind::Word), Kind::Open(Bracket::Paren)) => false,
            (Some(Kind::Minus), _) => !self.prev_unary_minus,
            _ => true,
        };
        // A minus after a value is a subtraction; anywhere else it is a sign.
        let unary = kind == Kind::Minus && !matches!(self.prev, Some(Kind::Word | Kind::Close(_)));
        let l = self.current();
        if space {
            l.code.push(' ');
        }
        l.code.push_str(text);
        match kind {
            Kind::Open(b) => self.brackets.push(b),
            Kind::Close(_) => {
                self.brackets.pop();
            }
            _ => {}
        }
        self.prev = Some(kind);
        self.prev_unary_minus = unary;
    }
}

fn newlines_between(source: &str, from: usize, to: usize) -> usize {
    source.get(from..to).map_or(0, |gap| gap.matches('\n').count())
}

/// The formatted text of `source`, whose parse is `file`; `None` when the source
/// does not lex (the caller reports the parse error instead).
pub fn format(source: &str, file: &File) -> Option<String> {
    let elements = elements(source)?;
    let mut p = Printer { lines: Vec::new(), continuation: 0, prev: None, prev_unary_minus: false, brackets: Vec::new(), blank_pending: false };
    let mut last_end: Option<usize> = None;
    let mut i = 0;
    // Comments between items, at the top level.
    let top_level = |p: &mut Printer, e: &Element, last_end: &mut Option<usize>| {
        if let Element::Comment { text, own_line, line, start } = e {
            if *own_line || p.line_is_empty() {
                p.blank_pending |= last_end.is_some_and(|end| newlines_between(source, end, *start) >= 2);
                p.own_line_comment(text, 0);
            } else {
                p.trailing_comment(text, *line);
            }
            *last_end = Some(end_of(e));
        }
    };
    for item in &file.items {
        let span = item.span();
        while i < elements.len() && start_of(&elements[i]) < span.start {
            top_level(&mut p, &elements[i], &mut last_end);
            i += 1;
        }
        let j = (i..elements.len()).find(|k| start_of(&elements[*k]) >= span.end).unwrap_or(elements.len());
        let inside = &elements[i..j];
        if let Some(first) = inside.first() {
            p.blank_pending |= last_end.is_some_and(|end| newlines_between(source, end, start_of(first)) >= 2);
        }
        p.continuation = 4;
        p.open_line(0);
        let first_line = p.lines.len() - 1;
        emit(&mut p, inside, &breaks_for(item, inside), source);
        p.continuation = 0;
        if matches!(item, Item::Region(_) | Item::Formula(_)) && p.lines.len() - 1 == first_line {
            let l = p.current();
            l.equals = l.code.find(" = ");
        }
        // A comment after the item on its last line stays there.
        if let Some(Element::Comment { own_line: false, text, line, .. }) = elements.get(j) {
            p.trailing_comment(text, *line);
            last_end = Some(end_of(&elements[j]));
            i = j + 1;
        } else {
            last_end = inside.last().map(end_of).or(last_end);
            i = j;
        }
        p.open_line(0);
    }
    while i < elements.len() {
        top_level(&mut p, &elements[i], &mut last_end);
        i += 1;
    }
    Some(render(p.lines))
}

/// Where the item's tokens start lines (element index → indentation): inside a
/// model, each declaration and the closing brace; in a definition or spec that
/// does not fit on one line or holds a comment, the first conjunct and every
/// top-level `&`.
fn breaks_for(item: &Item, elements: &[Element]) -> Breaks {
    let mut breaks = Breaks::new();
    let tokens: Vec<(usize, &str)> = elements
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match e {
            Element::Token { text, .. } => Some((k, text.as_str())),
            Element::Comment { .. } => None,
        })
        .collect();
    match item {
        Item::Model(_) => {
            // `model NAME {`: every declaration after it starts a line.
            for (n, (_, text)) in tokens.iter().enumerate() {
                if (n == 2 && *text == "{") || *text == ";" {
                    if let Some((next, _)) = tokens.get(n + 1) {
                        breaks.insert(*next, 4);
                    }
                }
            }
            if let Some((last, "}")) = tokens.last() {
                breaks.insert(*last, 0);
            }
        }
        Item::Region(d) | Item::Formula(d) => conjunct_breaks(&d.body, elements, &mut breaks),
        Item::Spec(s) => conjunct_breaks(&s.body, elements, &mut breaks),
        Item::Split(_) => {}
    }
    breaks
}

fn conjunct_breaks(body: &super::ast::Formula, elements: &[Element], breaks: &mut Breaks) {
    let FormulaKind::And(children) = &body.kind else { return };
    let flat: usize = elements
        .iter()
        .map(|e| match e {
            Element::Token { text, .. } => text.len() + 1,
            Element::Comment { text, .. } => text.len() + 2,
        })
        .sum();
    let has_comment = elements.iter().any(|e| matches!(e, Element::Comment { .. }));
    if flat <= WIDTH && !has_comment {
        return;
    }
    let token_at = |from: usize, to: usize, want: Option<&str>| {
        elements.iter().position(|e| matches!(e, Element::Token { start, text, .. } if *start >= from && *start < to && want.is_none_or(|w| w == text)))
    };
    // The first conjunct's first token (an opening parenthesis, maybe), and every
    // `&` between two conjuncts.
    let body_start = elements.iter().position(|e| matches!(e, Element::Token { text, .. } if text == "=")).map_or(0, |k| k + 1);
    if let Some(first) = elements.iter().skip(body_start).position(|e| matches!(e, Element::Token { .. })) {
        breaks.insert(body_start + first, 6);
    }
    for w in children.windows(2) {
        if let Some(k) = token_at(w[0].span.end, w[1].span.start, Some("&")) {
            breaks.insert(k, 4);
        }
    }
}

fn emit(p: &mut Printer, elements: &[Element], breaks: &Breaks, source: &str) {
    let mut last_end: Option<usize> = None;
    let mut first_break = true;
    for (k, e) in elements.iter().enumerate() {
        let blank = last_end.is_some_and(|end| newlines_between(source, end, start_of(e)) >= 2);
        match e {
            Element::Token { text, kind, .. } => {
                if let Some(indent) = breaks.get(&k) {
                    // Blank lines between a model's declarations are kept; not
                    // after its `{` or before its `}`.
                    p.blank_pending |= blank && !first_break && *indent == 4 && text != "&";
                    first_break = false;
                    p.open_line(*indent);
                    p.continuation = indent + 4;
                }
                p.token(text, *kind);
            }
            Element::Comment { text, own_line, line, .. } => {
                if *own_line {
                    // Indented like the next token's line.
                    let next = elements[k + 1..].iter().position(|x| matches!(x, Element::Token { .. })).map(|n| k + 1 + n);
                    let indent = next.and_then(|n| breaks.get(&n).copied()).unwrap_or(p.continuation);
                    p.blank_pending |= blank;
                    p.own_line_comment(text, indent);
                } else {
                    p.trailing_comment(text, *line);
                }
            }
        }
        last_end = Some(end_of(e));
    }
}

/// The lines as text: empty lines dropped, one blank line where asked, trailing
/// comments of neighbouring lines aligned two spaces after the longest code.
fn render(lines: Vec<Line>) -> String {
    let mut kept: Vec<Line> = Vec::new();
    let mut blank = false;
    for l in lines {
        if l.code.is_empty() && l.comment.is_none() {
            blank |= l.blank_before;
        } else {
            kept.push(Line { blank_before: l.blank_before || blank, ..l });
            blank = false;
        }
    }
    // Neighbouring one-line definitions line up their `=`.
    let mut i = 0;
    while i < kept.len() {
        let mut j = i;
        while kept[i].equals.is_some() && j + 1 < kept.len() && kept[j + 1].equals.is_some() && !kept[j + 1].blank_before {
            j += 1;
        }
        if let Some(column) = (i..=j).filter_map(|k| kept[k].equals).max() {
            for line in &mut kept[i..=j] {
                if let Some(at) = line.equals {
                    line.code.insert_str(at, &" ".repeat(column - at));
                }
            }
        }
        i = j + 1;
    }
    let mut out = String::new();
    let mut i = 0;
    while i < kept.len() {
        // A run of neighbouring lines with trailing comments shares a column.
        let mut j = i;
        if kept[i].comment.is_some() {
            while j + 1 < kept.len() && kept[j + 1].comment.is_some() && !kept[j + 1].blank_before {
                j += 1;
            }
        }
        let column = (i..=j).map(|k| kept[k].indent + kept[k].code.chars().count()).max().unwrap_or(0) + 2;
        for line in &kept[i..=j] {
            if line.blank_before && !out.is_empty() {
                out.push('\n');
            }
            let code = format!("{}{}", " ".repeat(line.indent), line.code);
            match &line.comment {
                Some(c) => {
                    let width = code.chars().count();
                    let pad = if column + c.chars().count() <= WIDTH { column - width } else { 2 };
                    out.push_str(&format!("{code}{}{c}", " ".repeat(pad)));
                }
                None => out.push_str(&code),
            }
            out.push('\n');
        }
        i = j + 1;
    }
    out
}
