//! The language server's latency, as a table (not a timed test):
//!
//!     cargo bench --bench lsp
//!
//! `stlc lsp` (the release binary) opens a generated spec of about N lines (a
//! model, N/2 regions, a spec with N/2 conjuncts over them); then each of 20
//! changes (one region's bound edited) is sent and timed until its diagnostics
//! arrive. The table gives the median and the maximum per size.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Instant;

use serde_json::{json, Value};

fn spec(lines: usize, edit: usize) -> String {
    let regions = lines / 2;
    let mut s = String::from("model m {\n    state x, y;\n    input u in [-1, 1];\n    x' = x + u;\n    y' = y;\n    init x = 0, y = 0;\n}\n");
    for i in 0..regions {
        s.push_str(&format!("region R{i} = box {{ x in [{}, {}], y in [-1, 1] }};\n", i % 7, i % 7 + 2 + usize::from(i == edit)));
    }
    s.push_str("spec s for m =\n      G[0,50] F[0,5] R0\n");
    for i in 1..regions {
        s.push_str(&format!("    & G[{},{}] F[0,5] R{i}\n", i % 40, i % 40 + 10));
    }
    s.push_str(";\n");
    s
}

fn send(w: &mut impl Write, v: Value) {
    let body = v.to_string();
    write!(w, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
    w.flush().unwrap();
}

fn receive(r: &mut impl BufRead) -> Value {
    let mut length = 0;
    loop {
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(n) = line.strip_prefix("Content-Length: ") {
            length = n.parse().unwrap();
        }
    }
    let mut body = vec![0; length];
    r.read_exact(&mut body).unwrap();
    serde_json::from_slice(&body).unwrap()
}

fn main() {
    println!("| lines | median (ms) | max (ms) |");
    println!("|---:|---:|---:|");
    for lines in [100usize, 1000, 5000] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_stlc")).arg("lsp").stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
        let mut w = child.stdin.take().unwrap();
        let mut r = BufReader::new(child.stdout.take().unwrap());
        send(&mut w, json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}}));
        receive(&mut r);
        send(&mut w, json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}));
        let uri = "file:///bench.stl";
        send(&mut w, json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {"uri": uri, "languageId": "stl", "version": 1, "text": spec(lines, 0)}}}));
        receive(&mut r);
        let mut times = Vec::new();
        for version in 2..22 {
            let text = spec(lines, version);
            let t = Instant::now();
            send(&mut w, json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]}}));
            let m = receive(&mut r);
            assert_eq!(m["method"], "textDocument/publishDiagnostics");
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        println!("| {} | {:.1} | {:.1} |", spec(lines, 0).lines().count(), times[times.len() / 2], times[times.len() - 1]);
        send(&mut w, json!({"jsonrpc": "2.0", "id": 2, "method": "shutdown", "params": null}));
        receive(&mut r);
        send(&mut w, json!({"jsonrpc": "2.0", "method": "exit", "params": null}));
        child.wait().unwrap();
    }
}
