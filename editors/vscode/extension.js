// Starts `stlc lsp` for .stl files. The server does the work: diagnostics,
// hover, navigation, rename, formatting, semantic tokens, inlay hints.
const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("stl").get("server.path") || "stlc";
  const server = { command, args: ["lsp"], transport: TransportKind.stdio };
  client = new LanguageClient("stlc", "stlc language server", { run: server, debug: server }, {
    documentSelector: [{ scheme: "file", language: "stl" }, { scheme: "untitled", language: "stl" }],
  });
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
