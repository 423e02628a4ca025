//! The rest of what an editor shows: folding ranges, inlay hints (each
//! conjunct's complete interval, each spec's L), semantic tokens, completion and
//! code actions (remove an unused definition, rewrite an alternative spelling,
//! add a `split` declaration with the automatic split).

use super::{Document, EntityKind};
use crate::check::{Limits, SplitPlan};
use crate::diagnostics::codes;
use crate::span::Span;
use crate::syntax::ast::{FormulaKind, Item};
use crate::syntax::lexer::{self, Tok};

/// What a semantic token is, in the order of [`TOKEN_TYPES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TokenType {
    /// A keyword (`model`, `spec`, …).
    Keyword,
    /// A temporal operator with its interval, `G[0,35]`.
    Temporal,
    /// A numeric literal.
    Number,
    /// A comment.
    Comment,
    /// A model's name.
    Model,
    /// A region's name.
    Region,
    /// A formula's name.
    Formula,
    /// A spec's name.
    Spec,
    /// A state.
    State,
    /// An input.
    Input,
    /// A function of terms (`abs`), where it is called.
    Builtin,
}

/// The protocol's token type for each [`TokenType`], in order: the legend.
pub const TOKEN_TYPES: &[&str] = &["keyword", "operator", "number", "comment", "class", "type", "function", "interface", "variable", "parameter", "function"];

/// The protocol's token modifiers: bit 0 marks a [`TokenType::Builtin`].
pub const TOKEN_MODIFIERS: &[&str] = &["defaultLibrary"];

impl TokenType {
    /// The modifier bits of this type's tokens ([`TOKEN_MODIFIERS`]).
    pub fn modifiers(self) -> u32 {
        u32::from(self == TokenType::Builtin)
    }
}

/// An edit of a code action.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    /// The bytes replaced.
    pub span: Span,
    /// The new text.
    pub text: String,
}

/// A fix the editor can apply.
#[derive(Debug, Clone, PartialEq)]
pub struct CodeAction {
    /// What it does, for the menu.
    pub title: String,
    /// The code of the diagnostic it fixes, if any.
    pub fixes: Option<&'static str>,
    /// Its edits.
    pub edits: Vec<Edit>,
}

/// A completion candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Completion {
    /// The text inserted.
    pub label: String,
    /// What it is (`None` for a keyword).
    pub kind: Option<EntityKind>,
}

fn token_type(kind: &EntityKind) -> TokenType {
    match kind {
        EntityKind::Model => TokenType::Model,
        EntityKind::Region => TokenType::Region,
        EntityKind::Formula => TokenType::Formula,
        EntityKind::Spec => TokenType::Spec,
        EntityKind::State(_) => TokenType::State,
        EntityKind::Input(_) => TokenType::Input,
    }
}

impl Document {
    /// Declarations and block comments that span more than one line.
    pub fn folding_ranges(&self) -> Vec<Span> {
        let source = &self.analysis.source;
        let multiline = |s: &Span| source.get(s.start..s.end).is_some_and(|t| t.contains('\n'));
        let mut out: Vec<Span> = self.analysis.file.iter().flat_map(|f| f.items.iter().map(Item::span)).filter(multiline).collect();
        out.extend(lexer::comment_spans(source).into_iter().filter(|c| source[c.start..].starts_with("/*") && multiline(c)));
        out.sort_by_key(|s| s.start);
        out
    }

    /// Hints shown after code: `L = 45` after a spec's name, `[0,40]` (the
    /// complete interval) after each of its top-level conjuncts.
    pub fn inlay_hints(&self) -> Vec<(usize, String)> {
        let (Some(file), Some(checked)) = (&self.analysis.file, &self.analysis.checked) else { return Vec::new() };
        let mut out = Vec::new();
        for item in &file.items {
            let Item::Spec(s) = item else { continue };
            let Some(spec) = checked.program.spec(&s.name.node) else { continue };
            out.push((s.name.span.end, format!("L = {}", spec.length)));
            let children: Vec<_> = match &s.body.kind {
                FormulaKind::And(cs) => cs.iter().collect(),
                _ => vec![&s.body],
            };
            if children.len() == spec.conjuncts.len() {
                for (child, c) in children.iter().zip(&spec.conjuncts) {
                    let i = c.complete_interval();
                    out.push((child.span.end, format!("{} [{},{}]", c.kind_name(), i.a, i.b)));
                }
            }
        }
        out
    }

    /// Every token the editor can colour by meaning, in source order.
    pub fn semantic_tokens(&self) -> Vec<(Span, TokenType)> {
        let source = &self.analysis.source;
        let mut out = Vec::new();
        let tokens: Vec<(usize, Tok<'_>, usize)> = lexer::lex(source).flatten().collect();
        let mut k = 0;
        while k < tokens.len() {
            let (start, tok, end) = tokens[k];
            match tok {
                Tok::G | Tok::F | Tok::U | Tok::O | Tok::H | Tok::S | Tok::Always | Tok::Eventually | Tok::Until | Tok::Once | Tok::Historically | Tok::Since
                    if matches!(tokens.get(k + 1), Some((_, Tok::LBracket, _))) =>
                {
                    // The operator and its interval, up to the closing bracket.
                    let close = tokens[k..].iter().position(|t| t.1 == Tok::RBracket).map_or(end, |n| tokens[k + n].2);
                    out.push((Span::new(start, close), TokenType::Temporal));
                    k += tokens[k..].iter().position(|t| t.1 == Tok::RBracket).unwrap_or(0) + 1;
                    continue;
                }
                Tok::Num(_) => out.push((Span::new(start, end), TokenType::Number)),
                Tok::Ident(name) if matches!(tokens.get(k + 1), Some((_, Tok::LParen, _))) && crate::syntax::FUNCTIONS.iter().any(|(f, _)| *f == name) => {
                    out.push((Span::new(start, end), TokenType::Builtin));
                }
                Tok::Ident(_) | Tok::Primed(_) => {
                    if let Some(o) = self.occurrences.iter().find(|o| o.span.start == start) {
                        out.push((o.span, token_type(&self.entities[o.entity].kind)));
                    }
                }
                _ if lexer::KEYWORDS.contains(&&source[start..end]) => out.push((Span::new(start, end), TokenType::Keyword)),
                _ => {}
            }
            k += 1;
        }
        for c in lexer::comment_spans(source) {
            out.push((c, TokenType::Comment));
        }
        out.sort_by_key(|(s, _)| s.start);
        out
    }

    /// Names and keywords that complete the word before `offset`.
    pub fn completions(&self, offset: usize) -> Vec<Completion> {
        let source = &self.analysis.source;
        let mut offset = offset.min(source.len());
        while !source.is_char_boundary(offset) {
            offset -= 1;
        }
        // The word before the cursor: back over ASCII name characters (one byte each).
        let start = offset - source[..offset].bytes().rev().take_while(|b| b.is_ascii_alphanumeric() || *b == b'_').count();
        let prefix = &source[start..offset];
        let mut out: Vec<Completion> = Vec::new();
        for e in &self.entities {
            if e.name.starts_with(prefix) && !out.iter().any(|c| c.label == e.name) {
                out.push(Completion { label: e.name.clone(), kind: Some(e.kind.clone()) });
            }
        }
        for k in lexer::KEYWORDS.iter().chain(lexer::OPERATOR_LETTERS) {
            if k.starts_with(prefix) {
                out.push(Completion { label: k.to_string(), kind: None });
            }
        }
        out
    }

    /// Fixes for the diagnostics touching `range`, and a `split` declaration for
    /// the first spec in the fragment without one that `range` touches.
    pub fn code_actions(&self, range: Span, limits: &Limits) -> Vec<CodeAction> {
        let source = &self.analysis.source;
        let touches = |s: Span| s.start <= range.end && range.start <= s.end;
        let mut out = Vec::new();
        for d in &self.analysis.diagnostics {
            let Some(span) = d.span().filter(|s| touches(*s)) else { continue };
            if d.code == codes::UNUSED {
                if let Some(e) = self.entities.iter().find(|e| e.definition == span) {
                    // The declaration with its line break.
                    let mut end = e.declaration.end;
                    if source[end..].starts_with('\n') {
                        end += 1;
                    }
                    out.push(CodeAction { title: format!("remove the unused {} `{}`", super::kind_word(&e.kind), e.name), fixes: Some(d.code.0), edits: vec![Edit { span: Span::new(e.declaration.start, end), text: String::new() }] });
                }
            }
            if d.code == codes::NON_CANONICAL {
                let written = &source[span.start..span.end];
                let canonical = lexer::lex(written).flatten().next().and_then(|(_, t, _)| if t == Tok::Colon { Some(",") } else { t.canonical_spelling() });
                if let Some(c) = canonical {
                    out.push(CodeAction { title: format!("write `{c}` for `{written}`"), fixes: Some(d.code.0), edits: vec![Edit { span, text: c.to_string() }] });
                }
            }
        }
        if let Some(a) = self.add_split(range, limits) {
            out.push(a);
        }
        out
    }

    fn add_split(&self, range: Span, limits: &Limits) -> Option<CodeAction> {
        let file = self.analysis.file.as_ref()?;
        let program = &self.analysis.checked.as_ref()?.program;
        let s = file.items.iter().find_map(|i| match i {
            Item::Spec(s) if s.span.start <= range.end && range.start <= s.span.end => Some(s),
            _ => None,
        })?;
        let spec = program.spec(&s.name.node)?;
        if spec.split_request.is_some() {
            return None;
        }
        let fragment = spec.fragment("split").ok()?;
        let chosen = crate::synth::autosplit::choose(&fragment, program.model_of(spec), None, crate::synth::Objective::Effort { weight: 1.0 }, limits).ok()?;
        let text = format!("\nsplit {} at {}{};", spec.name, points(&chosen.plan), tau(&chosen.plan));
        let mut at = s.span.end;
        if self.analysis.source[at..].starts_with(';') {
            at += 1;
        }
        Some(CodeAction { title: format!("add the automatic split of `{}` ({})", spec.name, chosen.describe()), fixes: None, edits: vec![Edit { span: Span::new(at, at), text }] })
    }
}

fn points(plan: &SplitPlan) -> String {
    plan.points().iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
}

fn tau(plan: &SplitPlan) -> String {
    match plan.tau().first() {
        None => String::new(),
        Some(t) if plan.tau().iter().all(|x| x == t) => format!(" tau {t}"),
        Some(_) => format!(" tau {}", plan.tau().iter().map(u32::to_string).collect::<Vec<_>>().join(", ")),
    }
}
