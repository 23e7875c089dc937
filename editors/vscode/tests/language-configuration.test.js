// language-configuration.test.js: the indentation and folding patterns on sample lines.
"use strict";

const assert = require("node:assert/strict");
const fs = require("node:fs");
const path = require("node:path");
const { test } = require("node:test");

const config = JSON.parse(
  fs.readFileSync(path.join(__dirname, "..", "language-configuration.json"), "utf8"),
);
const increase = new RegExp(config.indentationRules.increaseIndentPattern);
const decrease = new RegExp(config.indentationRules.decreaseIndentPattern);
const foldStart = new RegExp(config.folding.markers.start);
const foldEnd = new RegExp(config.folding.markers.end);

test("blocks and open brackets indent the next line", () => {
  for (const line of [
    "world hopper {",
    "robot hopper {",
    '    link L0 "trunk" (mass: 2.75,',
    "learn {   // settings",
    "control C11 on u1 = bell(width_b: learn 0.10 in [0.01, 0.40],",
    "    J1.range = [-pi/2,",
  ]) {
    assert.match(line, increase, line);
  }
  for (const line of [
    "port u1 -> J1;",
    "event E1 when contact(L3);",
    "// a { in a comment",
    'event E2 "a ( in a label" when true;',
    "    J1.range = [-pi/2, pi/2];",
    "    link L1 (mass: 2.1, shape: cylinder(0.05, 0.7) at [0, 0, -0.35]);",
  ]) {
    assert.doesNotMatch(line, increase, line);
  }
});

test("closing brackets first on a line dedent it", () => {
  for (const line of ["}", "    }", ");", "  ]"]) {
    assert.match(line, decrease, line);
  }
  for (const line of ["E1 -> E2;", "    dt = 0.001; }"]) {
    assert.doesNotMatch(line, decrease, line);
  }
});

test("folding runs from a line ending in `{` to a line starting with `}`", () => {
  assert.match("world hopper {", foldStart);
  assert.match("learn { // GA", foldStart);
  assert.match("// #region edges", foldStart);
  assert.doesNotMatch("E1 -> E2;", foldStart);
  assert.match("}", foldEnd);
  assert.match("// #endregion", foldEnd);
  assert.doesNotMatch("    dt = 0.001;", foldEnd);
});

test("every bracket pair auto-closes, and so do quotes", () => {
  const pairs = config.autoClosingPairs.map((p) => p.open + p.close);
  for (const pair of ["{}", "[]", "()", '""']) {
    assert.ok(pairs.includes(pair), pair);
  }
  assert.deepEqual(config.brackets, [["{", "}"], ["[", "]"], ["(", ")"]]);
});
