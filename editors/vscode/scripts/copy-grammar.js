// The TextMate grammar lives in editors/textmate (shared with other editors and
// kept in sync with the lexer by a test); the extension ships a copy.
const fs = require("fs");
const path = require("path");
const here = path.join(__dirname, "..");
fs.mkdirSync(path.join(here, "syntaxes"), { recursive: true });
fs.copyFileSync(path.join(here, "..", "textmate", "stl.tmLanguage.json"), path.join(here, "syntaxes", "stl.tmLanguage.json"));
