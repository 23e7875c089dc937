// extension.test.js: the extension's wiring, with the `vscode` API and the language
// client replaced by recording fakes (`node --test`).
"use strict";

const assert = require("node:assert/strict");
const fs = require("node:fs");
const Module = require("node:module");
const os = require("node:os");
const path = require("node:path");
const { after, beforeEach, test } = require("node:test");

// What the fakes saw.
let settings;
let configListeners;
let clients;
let lines;

const fakeVscode = {
  workspace: {
    workspaceFolders: undefined,
    getConfiguration(section) {
      assert.equal(section, "egc");
      return { get: (key, fallback) => settings[key] ?? fallback };
    },
    onDidChangeConfiguration(listener) {
      configListeners.push(listener);
      return { dispose() {} };
    },
  },
  window: {
    createOutputChannel: () => ({ appendLine: (line) => lines.push(line), dispose() {} }),
  },
};

class FakeLanguageClient {
  constructor(id, name, serverOptions, clientOptions) {
    Object.assign(this, { id, name, serverOptions, clientOptions, running: false });
    clients.push(this);
  }
  async start() {
    this.running = true;
  }
  async stop() {
    this.running = false;
  }
}

const originalLoad = Module._load;
Module._load = function load(request, ...rest) {
  if (request === "vscode") {
    return fakeVscode;
  }
  if (request === "vscode-languageclient/node") {
    return { LanguageClient: FakeLanguageClient };
  }
  return originalLoad.call(this, request, ...rest);
};
const extension = require("../extension");

const dir = fs.mkdtempSync(path.join(os.tmpdir(), "egc-ext-"));
const egc = path.join(dir, "egc");
fs.writeFileSync(egc, "#!/bin/sh\n");
fs.chmodSync(egc, 0o755);
after(() => {
  Module._load = originalLoad;
  fs.rmSync(dir, { recursive: true, force: true });
});

beforeEach(() => {
  settings = {};
  configListeners = [];
  clients = [];
  lines = [];
});

function context() {
  return { subscriptions: [] };
}

test("without egc there is no language client, only a note", async () => {
  settings.path = path.join(dir, "missing-egc");
  await extension.activate(context());
  assert.equal(clients.length, 0);
  assert.match(lines.join("\n"), /not found: highlighting only/);
  await extension.deactivate();
});

test("with egc the client runs `egc lsp` over stdio for eventgraph files", async () => {
  settings.path = egc;
  await extension.activate(context());
  assert.equal(clients.length, 1);
  const [client] = clients;
  assert.equal(client.running, true);
  // No `transport` field: that would append `--stdio` to the arguments.
  assert.deepEqual(client.serverOptions, { command: egc, args: ["lsp"] });
  assert.deepEqual(client.clientOptions.documentSelector, [{ language: "eventgraph" }]);
  await extension.deactivate();
  assert.equal(client.running, false);
});

test("changing egc.path restarts the server with the new command", async () => {
  settings.path = path.join(dir, "missing-egc");
  await extension.activate(context());
  assert.equal(clients.length, 0);
  settings.path = egc;
  const change = { affectsConfiguration: (key) => key === "egc.path" };
  for (const listener of configListeners) {
    await listener(change);
  }
  assert.equal(clients.length, 1);
  assert.equal(clients[0].running, true);
  // An unrelated setting leaves the server alone.
  const other = { affectsConfiguration: () => false };
  for (const listener of configListeners) {
    await listener(other);
  }
  assert.equal(clients.length, 1);
  assert.equal(clients[0].running, true);
  await extension.deactivate();
  assert.equal(clients[0].running, false);
});
