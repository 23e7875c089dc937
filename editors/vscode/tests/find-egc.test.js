// find-egc.test.js: where the extension looks for `egc`, under plain Node (`node --test`).
"use strict";

const assert = require("node:assert/strict");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const { after, test } = require("node:test");
const { findEgc } = require("../find-egc");

const made = [];

function tempDir() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "find-egc-"));
  made.push(dir);
  return dir;
}

after(() => {
  for (const dir of made) {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

function writeFile(dir, name, mode) {
  const file = path.join(dir, name);
  fs.writeFileSync(file, "#!/bin/sh\n");
  fs.chmodSync(file, mode);
  return file;
}

test("a bare name is found on PATH, first directory first", () => {
  const a = tempDir();
  const b = tempDir();
  writeFile(b, "egc", 0o755);
  const inA = writeFile(a, "egc", 0o755);
  const env = { PATH: [path.join(a, "missing"), a, b].join(path.delimiter) };
  assert.equal(findEgc("egc", { env, platform: "linux" }), inA);
});

test("an empty or unset setting means `egc`", () => {
  const dir = tempDir();
  const egc = writeFile(dir, "egc", 0o755);
  const env = { PATH: dir };
  assert.equal(findEgc(undefined, { env, platform: "linux" }), egc);
  assert.equal(findEgc("  ", { env, platform: "linux" }), egc);
});

test("nothing found gives undefined (highlighting only)", () => {
  const dir = tempDir();
  assert.equal(findEgc("egc", { env: { PATH: dir }, platform: "linux" }), undefined);
  assert.equal(findEgc("egc", { env: {}, platform: "linux" }), undefined);
});

test("a file without the execute bit is not a command", () => {
  const dir = tempDir();
  writeFile(dir, "egc", 0o644);
  assert.equal(findEgc("egc", { env: { PATH: dir }, platform: "linux" }), undefined);
  assert.equal(findEgc(path.join(dir, "egc"), { env: {}, platform: "linux" }), undefined);
});

test("a directory named egc is not a command", () => {
  const dir = tempDir();
  fs.mkdirSync(path.join(dir, "egc"));
  assert.equal(findEgc("egc", { env: { PATH: dir }, platform: "linux" }), undefined);
});

test("a path is taken as is, a relative one against the workspace", () => {
  const dir = tempDir();
  fs.mkdirSync(path.join(dir, "bin"));
  const egc = writeFile(path.join(dir, "bin"), "egc-dev", 0o755);
  assert.equal(findEgc(egc, { env: {}, platform: "linux" }), egc);
  assert.equal(findEgc("./bin/egc-dev", { env: {}, platform: "linux", baseDir: dir }), egc);
  assert.equal(findEgc("bin/egc-dev", { env: {}, platform: "linux", baseDir: dir }), egc);
  // A path never falls back to PATH.
  const onPath = tempDir();
  writeFile(onPath, "egc-dev", 0o755);
  assert.equal(
    findEgc("./egc-dev", { env: { PATH: onPath }, platform: "linux", baseDir: dir }),
    undefined,
  );
});
