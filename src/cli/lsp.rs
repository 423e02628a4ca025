//! `stlc lsp`: a language server over standard input and output (lsp-server,
//! lsp-types). It keeps the open documents, re-analyses one on every change and
//! publishes its diagnostics (the codes, messages and spans of `stlc lint`), and
//! answers hover, definition, references, rename, document symbols and
//! formatting from `stlc::ide`. Positions are converted between byte offsets and
//! the protocol's UTF-16 columns here. A request that fails inside stlc is
//! answered with an error; the server keeps running.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types as lsp;
use stlc::check::Limits;
use stlc::diagnostics::{Diagnostic, Severity};
use stlc::ide::position::LineIndex;
use stlc::ide::features::{TOKEN_MODIFIERS, TOKEN_TYPES};
use stlc::ide::{self, Document, EntityKind};
use stlc::span::Span;

use super::context::{Context, Exit, EXIT_ERROR, EXIT_OK};

/// Run the server until the client asks it to exit.
pub fn run(ctx: &Context) -> Exit {
    let (connection, threads) = Connection::stdio();
    let result = serve(&connection, &ctx.limits);
    drop(connection);
    let joined = threads.join();
    match (result, joined) {
        (Ok(()), Ok(())) => Ok(EXIT_OK),
        (Err(e), _) => {
            eprintln!("stlc lsp: {e}");
            Err(EXIT_ERROR)
        }
        (_, Err(e)) => {
            eprintln!("stlc lsp: {e}");
            Err(EXIT_ERROR)
        }
    }
}

fn capabilities() -> lsp::ServerCapabilities {
    lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Kind(lsp::TextDocumentSyncKind::FULL)),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lsp::OneOf::Left(true)),
        references_provider: Some(lsp::OneOf::Left(true)),
        rename_provider: Some(lsp::OneOf::Left(true)),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        document_formatting_provider: Some(lsp::OneOf::Left(true)),
        folding_range_provider: Some(lsp::FoldingRangeProviderCapability::Simple(true)),
        inlay_hint_provider: Some(lsp::OneOf::Left(true)),
        completion_provider: Some(lsp::CompletionOptions::default()),
        code_action_provider: Some(lsp::CodeActionProviderCapability::Simple(true)),
        workspace_symbol_provider: Some(lsp::OneOf::Left(true)),
        semantic_tokens_provider: Some(lsp::SemanticTokensServerCapabilities::SemanticTokensOptions(lsp::SemanticTokensOptions {
            legend: lsp::SemanticTokensLegend { token_types: TOKEN_TYPES.iter().map(|t| lsp::SemanticTokenType::new(t)).collect(), token_modifiers: TOKEN_MODIFIERS.iter().map(|m| lsp::SemanticTokenModifier::new(m)).collect() },
            full: Some(lsp::SemanticTokensFullOptions::Bool(true)),
            ..Default::default()
        })),
        ..Default::default()
    }
}

/// The open documents: text and analysis by URI.
struct Server {
    limits: Limits,
    documents: HashMap<String, (lsp::Uri, Document)>,
}

fn serve(connection: &Connection, limits: &Limits) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let caps = serde_json::to_value(capabilities())?;
    connection.initialize(caps)?;
    let mut server = Server { limits: limits.clone(), documents: HashMap::new() };
    for message in &connection.receiver {
        match message {
            Message::Request(req) => {
                if connection.handle_shutdown(&req)? {
                    return Ok(());
                }
                let id = req.id.clone();
                let response = match catch_unwind(AssertUnwindSafe(|| server.request(req))) {
                    Ok(Ok(value)) => Response::new_ok(id, value),
                    Ok(Err((code, message))) => Response::new_err(id, code as i32, message),
                    Err(_) => Response::new_err(id, ErrorCode::InternalError as i32, "stlc failed on this request (a bug: please report it with the file)".into()),
                };
                connection.sender.send(Message::Response(response))?;
            }
            Message::Notification(n) => {
                let published = catch_unwind(AssertUnwindSafe(|| server.notification(n))).unwrap_or_default();
                for p in published {
                    connection.sender.send(Message::Notification(Notification::new("textDocument/publishDiagnostics".into(), p)))?;
                }
            }
            Message::Response(_) => {}
        }
    }
    Ok(())
}

type Failure = (ErrorCode, String);

fn params<P: serde::de::DeserializeOwned>(req: Request) -> Result<P, Failure> {
    serde_json::from_value(req.params).map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
}

fn range(index: &LineIndex<'_>, span: Span) -> lsp::Range {
    let (l0, c0) = index.position(span.start);
    let (l1, c1) = index.position(span.end);
    lsp::Range { start: lsp::Position { line: l0, character: c0 }, end: lsp::Position { line: l1, character: c1 } }
}

fn to_lsp_diagnostic(index: &LineIndex<'_>, uri: &lsp::Uri, d: &Diagnostic) -> lsp::Diagnostic {
    let span = d.span().unwrap_or(Span::new(0, 0));
    let mut message = d.message.clone();
    if let Some(label) = &d.primary {
        if !label.message.is_empty() {
            message.push_str(&format!("\n{}", label.message));
        }
    }
    if let Some(help) = &d.clone().naming(super::context::flag).help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let related: Vec<lsp::DiagnosticRelatedInformation> =
        d.secondary.iter().map(|l| lsp::DiagnosticRelatedInformation { location: lsp::Location { uri: uri.clone(), range: range(index, l.span) }, message: l.message.clone() }).collect();
    lsp::Diagnostic {
        range: range(index, span),
        severity: Some(if d.severity == Severity::Error { lsp::DiagnosticSeverity::ERROR } else { lsp::DiagnosticSeverity::WARNING }),
        code: Some(lsp::NumberOrString::String(d.code.0.to_string())),
        source: Some("stlc".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Default::default()
    }
}

fn symbol_kind(k: &EntityKind) -> lsp::SymbolKind {
    match k {
        EntityKind::Model => lsp::SymbolKind::CLASS,
        EntityKind::Region => lsp::SymbolKind::CONSTANT,
        EntityKind::Formula => lsp::SymbolKind::FUNCTION,
        EntityKind::Spec => lsp::SymbolKind::INTERFACE,
        EntityKind::State(_) => lsp::SymbolKind::FIELD,
        EntityKind::Input(_) => lsp::SymbolKind::VARIABLE,
    }
}

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written, as None.
fn document_symbol(index: &LineIndex<'_>, s: &ide::Symbol) -> lsp::DocumentSymbol {
    lsp::DocumentSymbol {
        name: s.name.clone(),
        detail: (!s.detail.is_empty()).then(|| s.detail.clone()),
        kind: symbol_kind(&s.kind),
        tags: None,
        deprecated: None,
        range: range(index, s.span),
        selection_range: range(index, s.selection),
        children: (!s.children.is_empty()).then(|| s.children.iter().map(|c| document_symbol(index, c)).collect()),
    }
}

/// Edits to one document as a workspace edit.
fn workspace_edit(uri: lsp::Uri, edits: Vec<lsp::TextEdit>) -> lsp::WorkspaceEdit {
    #[allow(clippy::mutable_key_type)] // lsp-types' Uri hashes its text only.
    let changes = HashMap::from([(uri, edits)]);
    lsp::WorkspaceEdit { changes: Some(changes), ..Default::default() }
}

fn completion_kind(k: &EntityKind) -> lsp::CompletionItemKind {
    match k {
        EntityKind::Model => lsp::CompletionItemKind::CLASS,
        EntityKind::Region => lsp::CompletionItemKind::CONSTANT,
        EntityKind::Formula => lsp::CompletionItemKind::FUNCTION,
        EntityKind::Spec => lsp::CompletionItemKind::INTERFACE,
        EntityKind::State(_) => lsp::CompletionItemKind::FIELD,
        EntityKind::Input(_) => lsp::CompletionItemKind::VARIABLE,
    }
}

/// The protocol's relative encoding of the semantic tokens, one line at a time
/// (a block comment over several lines is one token per line), UTF-16 columns.
fn semantic_tokens(doc: &Document) -> Vec<lsp::SemanticToken> {
    let text = &doc.analysis.source;
    let index = LineIndex::new(text);
    let mut out = Vec::new();
    let (mut last_line, mut last_start) = (0u32, 0u32);
    for (span, kind) in doc.semantic_tokens() {
        let mut from = span.start;
        for piece in text[span.start..span.end].split_inclusive('\n') {
            let to = from + piece.trim_end_matches('\n').len();
            let (line, start) = index.position(from);
            let (_, end) = index.position(to);
            if end > start {
                let delta_start = if line == last_line { start - last_start } else { start };
                out.push(lsp::SemanticToken { delta_line: line - last_line, delta_start, length: end - start, token_type: kind as u32, token_modifiers_bitset: kind.modifiers() });
                (last_line, last_start) = (line, start);
            }
            from += piece.len();
        }
    }
    out
}

impl Server {
    fn document(&self, uri: &lsp::Uri) -> Result<&Document, Failure> {
        self.documents.get(uri.as_str()).map(|(_, d)| d).ok_or_else(|| (ErrorCode::InvalidParams, format!("{} is not open", uri.as_str())))
    }

    /// A document, its line index and the byte offset of a position in it.
    fn at(&self, p: &lsp::TextDocumentPositionParams) -> Result<(&Document, LineIndex<'_>, usize), Failure> {
        let doc = self.document(&p.text_document.uri)?;
        let index = LineIndex::new(&doc.analysis.source);
        let offset = index.offset(p.position.line, p.position.character);
        Ok((doc, index, offset))
    }

    fn request(&mut self, req: Request) -> Result<serde_json::Value, Failure> {
        let json = |v: serde_json::Result<serde_json::Value>| v.map_err(|e| (ErrorCode::InternalError, e.to_string()));
        match req.method.as_str() {
            "textDocument/hover" => {
                let p: lsp::HoverParams = params(req)?;
                let (doc, index, offset) = self.at(&p.text_document_position_params)?;
                let hover = doc.hover(offset).map(|(span, text)| lsp::Hover { contents: lsp::HoverContents::Markup(lsp::MarkupContent { kind: lsp::MarkupKind::Markdown, value: text }), range: Some(range(&index, span)) });
                json(serde_json::to_value(hover))
            }
            "textDocument/definition" => {
                let p: lsp::GotoDefinitionParams = params(req)?;
                let uri = p.text_document_position_params.text_document.uri.clone();
                let (doc, index, offset) = self.at(&p.text_document_position_params)?;
                let location = doc.definition(offset).map(|span| lsp::GotoDefinitionResponse::Scalar(lsp::Location { uri, range: range(&index, span) }));
                json(serde_json::to_value(location))
            }
            "textDocument/references" => {
                let p: lsp::ReferenceParams = params(req)?;
                let uri = p.text_document_position.text_document.uri.clone();
                let (doc, index, offset) = self.at(&p.text_document_position)?;
                let definition = doc.definition(offset);
                let spans: Vec<Span> = doc.references(offset).into_iter().filter(|s| p.context.include_declaration || Some(*s) != definition).collect();
                json(serde_json::to_value(spans.into_iter().map(|s| lsp::Location { uri: uri.clone(), range: range(&index, s) }).collect::<Vec<_>>()))
            }
            "textDocument/rename" => {
                let p: lsp::RenameParams = params(req)?;
                let uri = p.text_document_position.text_document.uri.clone();
                let (doc, index, offset) = self.at(&p.text_document_position)?;
                let spans = doc.rename(offset, &p.new_name).map_err(|why| (ErrorCode::RequestFailed, why))?;
                let edits: Vec<lsp::TextEdit> = spans.into_iter().map(|s| lsp::TextEdit { range: range(&index, s), new_text: p.new_name.clone() }).collect();
                json(serde_json::to_value(workspace_edit(uri, edits)))
            }
            "textDocument/documentSymbol" => {
                let p: lsp::DocumentSymbolParams = params(req)?;
                let doc = self.document(&p.text_document.uri)?;
                let index = LineIndex::new(&doc.analysis.source);
                let symbols: Vec<lsp::DocumentSymbol> = doc.symbols().iter().map(|s| document_symbol(&index, s)).collect();
                json(serde_json::to_value(lsp::DocumentSymbolResponse::Nested(symbols)))
            }
            "textDocument/formatting" => {
                let p: lsp::DocumentFormattingParams = params(req)?;
                let doc = self.document(&p.text_document.uri)?;
                let text = &doc.analysis.source;
                let index = LineIndex::new(text);
                // One edit replacing the whole text; none when it is formatted (or does not parse).
                let edits: Vec<lsp::TextEdit> = match doc.formatted() {
                    Some(f) if f != *text => vec![lsp::TextEdit { range: range(&index, Span::new(0, text.len())), new_text: f }],
                    _ => Vec::new(),
                };
                json(serde_json::to_value(edits))
            }
            "textDocument/foldingRange" => {
                let p: lsp::FoldingRangeParams = params(req)?;
                let doc = self.document(&p.text_document.uri)?;
                let index = LineIndex::new(&doc.analysis.source);
                let ranges: Vec<lsp::FoldingRange> = doc
                    .folding_ranges()
                    .into_iter()
                    .map(|s| {
                        let r = range(&index, s);
                        lsp::FoldingRange { start_line: r.start.line, end_line: r.end.line, ..Default::default() }
                    })
                    .collect();
                json(serde_json::to_value(ranges))
            }
            "textDocument/inlayHint" => {
                let p: lsp::InlayHintParams = params(req)?;
                let doc = self.document(&p.text_document.uri)?;
                let index = LineIndex::new(&doc.analysis.source);
                let hints: Vec<lsp::InlayHint> = doc
                    .inlay_hints()
                    .into_iter()
                    .map(|(at, label)| {
                        let (line, character) = index.position(at);
                        lsp::InlayHint {
                            position: lsp::Position { line, character },
                            label: lsp::InlayHintLabel::String(label),
                            kind: None,
                            text_edits: None,
                            tooltip: None,
                            padding_left: Some(true),
                            padding_right: None,
                            data: None,
                        }
                    })
                    .collect();
                json(serde_json::to_value(hints))
            }
            "textDocument/semanticTokens/full" => {
                let p: lsp::SemanticTokensParams = params(req)?;
                let doc = self.document(&p.text_document.uri)?;
                json(serde_json::to_value(lsp::SemanticTokens { result_id: None, data: semantic_tokens(doc) }))
            }
            "textDocument/completion" => {
                let p: lsp::CompletionParams = params(req)?;
                let (doc, _, offset) = self.at(&p.text_document_position)?;
                let items: Vec<lsp::CompletionItem> = doc
                    .completions(offset)
                    .into_iter()
                    .map(|c| lsp::CompletionItem { kind: Some(c.kind.as_ref().map_or(lsp::CompletionItemKind::KEYWORD, completion_kind)), label: c.label, ..Default::default() })
                    .collect();
                json(serde_json::to_value(items))
            }
            "textDocument/codeAction" => {
                let p: lsp::CodeActionParams = params(req)?;
                let uri = p.text_document.uri.clone();
                let doc = self.document(&uri)?;
                let index = LineIndex::new(&doc.analysis.source);
                let span = Span::new(index.offset(p.range.start.line, p.range.start.character), index.offset(p.range.end.line, p.range.end.character));
                let actions: Vec<lsp::CodeActionOrCommand> = doc
                    .code_actions(span, &self.limits)
                    .into_iter()
                    .map(|a| {
                        let edits = a.edits.iter().map(|e| lsp::TextEdit { range: range(&index, e.span), new_text: e.text.clone() }).collect();
                        lsp::CodeActionOrCommand::CodeAction(lsp::CodeAction {
                            title: a.title,
                            kind: Some(if a.fixes.is_some() { lsp::CodeActionKind::QUICKFIX } else { lsp::CodeActionKind::REFACTOR }),
                            edit: Some(workspace_edit(uri.clone(), edits)),
                            ..Default::default()
                        })
                    })
                    .collect();
                json(serde_json::to_value(actions))
            }
            "workspace/symbol" => {
                let p: lsp::WorkspaceSymbolParams = params(req)?;
                let mut found = Vec::new();
                for (uri, doc) in self.documents.values() {
                    let index = LineIndex::new(&doc.analysis.source);
                    let mut stack: Vec<ide::Symbol> = doc.symbols();
                    while let Some(s) = stack.pop() {
                        stack.extend(s.children.iter().cloned());
                        if s.name.to_lowercase().contains(&p.query.to_lowercase()) {
                            #[allow(deprecated)] // `SymbolInformation::deprecated` must be written, as None.
                            found.push(lsp::SymbolInformation { name: s.name, kind: symbol_kind(&s.kind), tags: None, deprecated: None, location: lsp::Location { uri: uri.clone(), range: range(&index, s.selection) }, container_name: None });
                        }
                    }
                }
                found.sort_by(|a, b| a.name.cmp(&b.name));
                json(serde_json::to_value(found))
            }
            other => Err((ErrorCode::MethodNotFound, format!("stlc lsp does not answer `{other}`"))),
        }
    }

    /// Handle a notification; the diagnostics to publish.
    fn notification(&mut self, n: Notification) -> Vec<lsp::PublishDiagnosticsParams> {
        let set = |server: &mut Server, uri: lsp::Uri, text: String, version: Option<i32>| {
            let doc = ide::analyse(&text, &server.limits);
            let index = LineIndex::new(&doc.analysis.source);
            let diagnostics = doc.analysis.diagnostics.iter().map(|d| to_lsp_diagnostic(&index, &uri, d)).collect();
            server.documents.insert(uri.as_str().to_string(), (uri.clone(), doc));
            vec![lsp::PublishDiagnosticsParams { uri, diagnostics, version }]
        };
        match n.method.as_str() {
            "textDocument/didOpen" => match serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params) {
                Ok(p) => set(self, p.text_document.uri, p.text_document.text, Some(p.text_document.version)),
                Err(_) => Vec::new(),
            },
            "textDocument/didChange" => match serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params) {
                // Full sync: the last change holds the whole text.
                Ok(p) => match p.content_changes.into_iter().last() {
                    Some(change) => set(self, p.text_document.uri, change.text, Some(p.text_document.version)),
                    None => Vec::new(),
                },
                Err(_) => Vec::new(),
            },
            "textDocument/didClose" => match serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params) {
                Ok(p) => {
                    self.documents.remove(p.text_document.uri.as_str());
                    vec![lsp::PublishDiagnosticsParams { uri: p.text_document.uri, diagnostics: Vec::new(), version: None }]
                }
                Err(_) => Vec::new(),
            },
            _ => Vec::new(),
        }
    }
}
