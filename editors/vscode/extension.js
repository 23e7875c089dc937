// extension.js: the EventGraph extension: starts `egc lsp` when `egc` can be found.
//
// Highlighting, comments, brackets and folding come from package.json alone;
// this file only adds the language server. Without `egc` it does nothing, so the
// extension stays useful before (or without) installing the compiler.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");
const { findEgc } = require("./find-egc");

/** @type {LanguageClient | undefined} */
let client;
/** @type {vscode.OutputChannel | undefined} */
let output;

function configuredPath() {
  return vscode.workspace.getConfiguration("egc").get("path", "egc");
}

function workspaceDir() {
  const folders = vscode.workspace.workspaceFolders;
  return folders && folders.length > 0 ? folders[0].uri.fsPath : undefined;
}

async function startClient() {
  const setting = configuredPath();
  const command = findEgc(setting, { baseDir: workspaceDir() });
  if (command === undefined) {
    output.appendLine(
      `\`${setting}\` not found: highlighting only (set \`egc.path\` to use the language server)`,
    );
    return;
  }
  // No `transport` field: the client then talks over the child's stdin/stdout
  // without appending a `--stdio` flag that `egc lsp` would not know.
  const serverOptions = { command, args: ["lsp"] };
  const clientOptions = {
    documentSelector: [{ language: "eventgraph" }],
    outputChannel: output,
  };
  client = new LanguageClient("eventgraph", "EventGraph (egc lsp)", serverOptions, clientOptions);
  try {
    await client.start();
    output.appendLine(`started \`${command} lsp\``);
  } catch (err) {
    output.appendLine(`\`${command} lsp\` failed to start: ${err}`);
    client = undefined;
  }
}

async function stopClient() {
  if (client !== undefined) {
    const running = client;
    client = undefined;
    try {
      await running.stop();
    } catch {
      // The server may already have exited; nothing left to clean up.
    }
  }
}

/** @param {vscode.ExtensionContext} context */
async function activate(context) {
  output = vscode.window.createOutputChannel("EventGraph");
  context.subscriptions.push(output);
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (event.affectsConfiguration("egc.path")) {
        await stopClient();
        await startClient();
      }
    }),
  );
  await startClient();
}

function deactivate() {
  return stopClient();
}

module.exports = { activate, deactivate };
