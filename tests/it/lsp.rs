//! `stlc lsp` driven over stdio as an editor drives it: `Content-Length` framed
//! JSON-RPC; a broken file's diagnostics, fixed, cleared; hover, definition,
//! references, rename (and a refused one), symbols, formatting; half-typed text;
//! positions in UTF-16 code units (a comment with non-ASCII text before the
//! error); shutdown and exit.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

use serde_json::{json, Value};

struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_stlc")).arg("lsp").stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::inherit()).spawn().unwrap();
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut length = None;
                loop {
                    let mut line = String::new();
                    if r.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(n) = line.strip_prefix("Content-Length: ") {
                        length = n.parse::<usize>().ok();
                    }
                }
                let mut body = vec![0; length.expect("a Content-Length header")];
                r.read_exact(&mut body).unwrap();
                if tx.send(serde_json::from_slice(&body).unwrap()).is_err() {
                    return;
                }
            }
        });
        Client { child, stdin, messages: rx, next_id: 1 }
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// Send a request; its response (other messages in between are skipped).
    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self.messages.recv_timeout(Duration::from_secs(20)).expect("a response within 20 s");
            if m["id"] == json!(id) {
                return m;
            }
        }
    }

    /// The next diagnostics published.
    fn diagnostics(&mut self) -> Vec<Value> {
        loop {
            let m = self.messages.recv_timeout(Duration::from_secs(20)).expect("diagnostics within 20 s");
            if m["method"] == "textDocument/publishDiagnostics" {
                return m["params"]["diagnostics"].as_array().unwrap().clone();
            }
        }
    }
}

const URI: &str = "file:///work/mission.stl";

fn at(line: u32, character: u32) -> Value {
    json!({"textDocument": {"uri": URI}, "position": {"line": line, "character": character}})
}

#[test]
fn an_editor_session() {
    let mut c = Client::start();
    let init = c.request("initialize", json!({"processId": null, "rootUri": null, "capabilities": {}}));
    assert_eq!(init["result"]["capabilities"]["hoverProvider"], true, "{init}");
    c.notify("initialized", json!({}));

    // An unknown name after a comment with characters outside ASCII: `HOMEE`
    // starts at byte 40 of line 3, character 36, UTF-16 unit 37 (ö is one unit
    // and two bytes, 😀 two units and four bytes).
    let broken = "model robot { state x, y; input u in [-1, 1]; x' = x + u; y' = y; init x = 0, y = 0; }\nregion HOME = box { x in [5, 7], y in [4, 6] };\n// Größe 😀\n/* ö😀 */ spec s for robot = F[0,10] HOMEE;\n";
    c.notify("textDocument/didOpen", json!({"textDocument": {"uri": URI, "languageId": "stl", "version": 1, "text": broken}}));
    let d = c.diagnostics();
    assert!(!d.is_empty(), "no diagnostics for a broken file");
    let unknown = d.iter().find(|x| x["message"].as_str().unwrap().contains("HOMEE")).unwrap_or_else(|| panic!("{d:?}"));
    assert!(unknown["code"].as_str().unwrap().starts_with('E'), "{unknown}");
    assert_eq!(unknown["range"]["start"], json!({"line": 3, "character": 37}), "{unknown}");

    // Fixed: the diagnostics are cleared.
    let fixed = "model robot { state x, y; input u in [-1, 1]; x' = x + u; y' = y; init x = 0, y = 0; }\nregion HOME = box { x in [5, 7], y in [4, 6] };\n// Größe 😀\nspec s for robot = F[0,10] HOME & G[0,10] x >= -5;\n";
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": fixed}]}));
    assert_eq!(c.diagnostics(), Vec::<Value>::new());

    // Hover on the spec's name: its length and class.
    let hover = c.request("textDocument/hover", at(3, 6));
    let text = hover["result"]["contents"]["value"].as_str().unwrap_or_else(|| panic!("{hover}"));
    assert!(text.contains("L = 10") && text.contains("in the fragment") && text.contains("the automatic split is 0,"), "{text}");
    // On a conjunct: its class and complete interval.
    let hover = c.request("textDocument/hover", at(3, 36));
    let text = hover["result"]["contents"]["value"].as_str().unwrap_or_else(|| panic!("{hover}"));
    assert!(text.contains("safety") && text.contains("complete interval [0, 10]"), "{text}");

    // Definition of HOME from its use; references; rename.
    let def = c.request("textDocument/definition", at(3, 29));
    assert_eq!(def["result"]["range"]["start"], json!({"line": 1, "character": 7}), "{def}");
    let refs = c.request("textDocument/references", json!({"textDocument": {"uri": URI}, "position": {"line": 3, "character": 29}, "context": {"includeDeclaration": true}}));
    assert_eq!(refs["result"].as_array().unwrap().len(), 2, "{refs}");
    let rename = c.request("textDocument/rename", json!({"textDocument": {"uri": URI}, "position": {"line": 1, "character": 8}, "newName": "DOCK"}));
    let edits = rename["result"]["changes"][URI].as_array().unwrap_or_else(|| panic!("{rename}"));
    assert_eq!(edits.len(), 2);
    assert!(edits.iter().all(|e| e["newText"] == "DOCK"));
    let refused = c.request("textDocument/rename", json!({"textDocument": {"uri": URI}, "position": {"line": 1, "character": 8}, "newName": "spec"}));
    assert!(refused["error"]["message"].as_str().unwrap().contains("keyword"), "{refused}");
    let clash = c.request("textDocument/rename", json!({"textDocument": {"uri": URI}, "position": {"line": 1, "character": 8}, "newName": "robot"}));
    assert!(clash["error"]["message"].as_str().unwrap().contains("already"), "{clash}");

    // The outline: model (with its states and input), region, spec.
    let symbols = c.request("textDocument/documentSymbol", json!({"textDocument": {"uri": URI}}));
    let names: Vec<&str> = symbols["result"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["robot", "HOME", "s"]);
    assert_eq!(symbols["result"][0]["children"].as_array().unwrap().len(), 3);

    // Formatting: one edit with the formatted text.
    let fmt = c.request("textDocument/formatting", json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}));
    let edit = &fmt["result"][0];
    assert!(edit["newText"].as_str().unwrap().starts_with("model robot {\n    state x, y;\n"), "{fmt}");

    // Inlay hints: the spec's L and each conjunct's complete interval.
    let hints = c.request("textDocument/inlayHint", json!({"textDocument": {"uri": URI}, "range": {"start": {"line": 0, "character": 0}, "end": {"line": 9, "character": 0}}}));
    let labels: Vec<&str> = hints["result"].as_array().unwrap().iter().map(|h| h["label"].as_str().unwrap()).collect();
    assert_eq!(labels, ["L = 10", "target [0,10]", "safety [0,10]"], "{hints}");
    // Semantic tokens: decode the relative encoding and look at a few.
    let tokens = c.request("textDocument/semanticTokens/full", json!({"textDocument": {"uri": URI}}));
    let data: Vec<u64> = tokens["result"]["data"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let legend = init["result"]["capabilities"]["semanticTokensProvider"]["legend"]["tokenTypes"].clone();
    let (mut line, mut col) = (0, 0);
    let mut decoded = Vec::new();
    for t in data.chunks(5) {
        if t[0] > 0 {
            col = 0;
        }
        line += t[0];
        col += t[1];
        decoded.push((line, col, t[2], legend[t[3] as usize].as_str().unwrap().to_string()));
    }
    assert!(decoded.contains(&(3, 19, 7, "operator".into())), "F[0,10] as an operator: {decoded:?}");
    assert!(decoded.contains(&(3, 27, 4, "type".into())), "HOME as a region: {decoded:?}");
    assert!(decoded.contains(&(2, 0, 11, "comment".into())), "the comment, 11 UTF-16 units: {decoded:?}");
    assert!(decoded.contains(&(0, 20, 1, "variable".into())), "the state y: {decoded:?}");
    // Completion of a prefix.
    let done = c.request("textDocument/completion", at(3, 29));
    let labels: Vec<&str> = done["result"].as_array().unwrap().iter().map(|i| i["label"].as_str().unwrap()).collect();
    assert!(labels.contains(&"HOME") && !labels.contains(&"robot"), "{labels:?}");
    // Folding: the model spans one line here, nothing to fold but nothing wrong.
    let folds = c.request("textDocument/foldingRange", json!({"textDocument": {"uri": URI}}));
    assert!(folds["result"].is_array(), "{folds}");

    // Code actions on a second file: an unused region, an alternative spelling,
    // a spec without a split.
    let other = "file:///work/other.stl";
    let text = "model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nregion SPARE = x >= 1;\nspec s for m = always[0,20] F[0,4] x >= 0 & G[0,24] x <= 9;\n";
    c.notify("textDocument/didOpen", json!({"textDocument": {"uri": other, "languageId": "stl", "version": 1, "text": text}}));
    let d = c.diagnostics();
    assert!(d.iter().any(|x| x["code"] == "W0001") && d.iter().any(|x| x["code"] == "W0005"), "{d:?}");
    let actions = c.request("textDocument/codeAction", json!({"textDocument": {"uri": other}, "range": {"start": {"line": 1, "character": 0}, "end": {"line": 2, "character": 30}}, "context": {"diagnostics": []}}));
    let titles: Vec<&str> = actions["result"].as_array().unwrap().iter().map(|a| a["title"].as_str().unwrap()).collect();
    assert!(titles.iter().any(|t| t.starts_with("remove the unused region `SPARE`")), "{titles:?}");
    assert!(titles.iter().any(|t| t.starts_with("write `G` for `always`")), "{titles:?}");
    let split = actions["result"].as_array().unwrap().iter().find(|a| a["title"].as_str().unwrap().starts_with("add the automatic split")).unwrap_or_else(|| panic!("{titles:?}"));
    let inserted = split["edit"]["changes"][other][0]["newText"].as_str().unwrap();
    assert!(inserted.starts_with("\nsplit s at 0, ") && inserted.ends_with(", 24 tau 2;"), "{inserted}");
    // The inserted declaration checks.
    let with_split = format!("{text}{}", inserted.trim_start());
    assert!(!stlc::driver::analyse(with_split.as_bytes(), &stlc::check::Limits::default(), false).has_errors(), "{with_split}");
    // Workspace symbols over both files.
    let symbols = c.request("workspace/symbol", json!({"query": "s"}));
    let names: Vec<&str> = symbols["result"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"SPARE") && names.contains(&"s"), "{names:?}");

    // Half-typed text: diagnostics, and requests still answered.
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": URI, "version": 3}, "contentChanges": [{"text": "spec s = G[0,"}]}));
    assert!(!c.diagnostics().is_empty());
    let hover = c.request("textDocument/hover", at(0, 12));
    assert!(hover["error"].is_null(), "{hover}");
    let hover = c.request("textDocument/hover", at(99, 99));
    assert!(hover["error"].is_null(), "{hover}");

    let shut = c.request("shutdown", Value::Null);
    assert!(shut["error"].is_null(), "{shut}");
    c.notify("exit", Value::Null);
    let status = c.child.wait().unwrap();
    assert!(status.success(), "{status:?}");
}

proptest::proptest! {
    /// Positions in UTF-16 units convert back to the same byte offset.
    #[test]
    fn utf16_positions_round_trip(text in "[a-zö😀\n ]{0,60}") {
        let index = stlc::ide::position::LineIndex::new(&text);
        for (offset, _) in text.char_indices().chain(std::iter::once((text.len(), ' '))) {
            let (line, column) = index.position(offset);
            proptest::prop_assert_eq!(index.offset(line, column), offset);
        }
    }
}

/// Hover on a named formula used as a conjunct: its class and complete interval.
#[test]
fn hover_on_a_named_formula_gives_its_class() {
    let text = "model m { state x; }\nformula patrol = G[0,35] F[0,5] x > 1;\nspec s = patrol & F[0,3] x > 2;\n";
    let doc = stlc::ide::analyse(text, &stlc::check::Limits::default());
    let (_, hover) = doc.hover(text.find("patrol").unwrap() + 2).unwrap();
    assert!(hover.contains("**progress**") && hover.contains("complete interval [0, 40], length 40"), "{hover}");
    let (_, hover) = doc.hover(text.rfind("F[0,3]").unwrap()).unwrap();
    assert!(hover.contains("**target** conjunct") && hover.contains("[0, 3]"), "{hover}");
}

/// A model's `step` shows in its hover, and a spec's length in seconds.
#[test]
fn hover_gives_the_models_step_and_the_horizon_in_seconds() {
    let text = "model rover { state x; step 0.1; }\nspec s for rover = G[0,600] x >= 0 & F[0,20] x >= 1;\n";
    let doc = stlc::ide::analyse(text, &stlc::check::Limits::default());
    let (_, hover) = doc.hover(text.find("rover").unwrap() + 1).unwrap();
    assert!(hover.contains("step: 0.1 s"), "{hover}");
    let (_, hover) = doc.hover(text.find("s for").unwrap()).unwrap();
    assert!(hover.contains("L = 600 (60 s at 0.1 s per step)"), "{hover}");
    // Without a step, the horizon is in steps only.
    let text = text.replace(" step 0.1;", "");
    let doc = stlc::ide::analyse(&text, &stlc::check::Limits::default());
    let (_, hover) = doc.hover(text.find("s for").unwrap()).unwrap();
    assert!(hover.contains("L = 600 ·"), "{hover}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, .. proptest::prelude::ProptestConfig::default() })]

    /// Text as an editor sends it mid-typing — any prefix of a shipped spec with
    /// a few bytes of noise spliced in — answers every request at every place
    /// without a panic.
    #[test]
    fn every_request_on_half_typed_text_is_answered(which in 0usize..6, cut in 0.0f64..1.0, noise in "[a-z(){};=&|!\\[\\],:0-9 \n/*'-]{0,6}") {
        let mut files: Vec<_> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/specs")).unwrap().map(|e| e.unwrap().path()).collect();
        files.sort();
        let text = std::fs::read_to_string(&files[which % files.len()]).unwrap();
        let mut at = (text.len() as f64 * cut) as usize;
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        let typed = format!("{}{noise}", &text[..at]);
        let limits = stlc::check::Limits::default();
        let doc = stlc::ide::analyse(&typed, &limits);
        let _ = (doc.symbols(), doc.folding_ranges(), doc.inlay_hints(), doc.semantic_tokens(), doc.formatted());
        for offset in (0..=typed.len()).step_by(11) {
            let _ = (doc.hover(offset), doc.definition(offset), doc.references(offset), doc.rename(offset, "renamed"), doc.completions(offset));
            let _ = doc.code_actions(stlc::span::Span::new(offset, offset), &limits);
        }
    }
}

/// `abs` before `(` is the built-in function; elsewhere the same word is a name
/// (here a state), coloured as one.
#[test]
fn abs_is_a_function_where_it_is_called_and_a_name_elsewhere() {
    use stlc::ide::features::TokenType;
    let text = "model m { state x, abs; }\nspec s = abs(x - 2) <= 1 & abs * x & G[0,3] x - 1;\n";
    let doc = stlc::ide::analyse(text, &stlc::check::Limits::default());
    assert!(doc.analysis.diagnostics.is_empty(), "{:?}", doc.analysis.diagnostics);
    let tokens = doc.semantic_tokens();
    let at = |offset: usize| tokens.iter().find(|(s, _)| s.start == offset).map(|(_, t)| *t);
    let call = text.find("abs(").unwrap();
    let name = text.find("abs *").unwrap();
    assert_eq!(at(call), Some(TokenType::Builtin));
    assert_eq!(at(name), Some(TokenType::State));
    assert_eq!(TokenType::Builtin.modifiers(), 1);
    assert_eq!(TokenType::State.modifiers(), 0);
}
