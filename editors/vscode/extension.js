// Starts `humanoidc lsp` for .gait files: the checker's diagnostics as you
// type, hover, go-to-definition and completion (docs/editors.md).
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace
    .getConfiguration("humanoidc")
    .get("path", "humanoidc");
  const server = { command, args: ["lsp"], transport: TransportKind.stdio };
  client = new LanguageClient(
    "humanoidc",
    "humanoidc",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", language: "gait" },
        { scheme: "untitled", language: "gait" },
      ],
    }
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
