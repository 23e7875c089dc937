// find-egc.js: locate the `egc` executable named by the `egc.path` setting.
//
// Kept apart from extension.js (which needs the `vscode` module) so that it can
// be tested under plain Node.
"use strict";

const fs = require("fs");
const os = require("os");
const path = require("path");

function isExecutableFile(file, platform) {
  try {
    if (!fs.statSync(file).isFile()) {
      return false;
    }
    // Windows has no execute bit: an existing file with a PATHEXT suffix will do.
    if (platform !== "win32") {
      fs.accessSync(file, fs.constants.X_OK);
    }
    return true;
  } catch {
    return false;
  }
}

/**
 * Resolve `setting` (a bare command name, or a path) to an executable file.
 *
 * A bare name is looked up on `env.PATH`; a path with a directory part is taken
 * as is (`~/` expanded, a relative one resolved against `baseDir`). Returns the
 * absolute path, or `undefined` when there is no such executable: the caller
 * then gives highlighting only.
 *
 * @param {string | undefined} setting
 * @param {{env?: NodeJS.ProcessEnv, platform?: string, baseDir?: string}} [options]
 * @returns {string | undefined}
 */
function findEgc(setting, options = {}) {
  const env = options.env ?? process.env;
  const platform = options.platform ?? process.platform;
  const name = (setting ?? "").trim() || "egc";
  const pathMod = platform === "win32" ? path.win32 : path.posix;
  const extensions =
    platform === "win32"
      ? ["", ...(env.PATHEXT ?? ".EXE;.CMD;.BAT").split(";").filter(Boolean)]
      : [""];
  const candidates = (base) => extensions.map((ext) => base + ext);

  let expanded = name;
  if (expanded === "~" || expanded.startsWith("~/")) {
    expanded = pathMod.join(os.homedir(), expanded.slice(1));
  }
  const hasDir = expanded.includes("/") || (platform === "win32" && expanded.includes("\\"));
  if (hasDir) {
    const absolute = pathMod.resolve(options.baseDir ?? process.cwd(), expanded);
    return candidates(absolute).find((file) => isExecutableFile(file, platform));
  }
  const dirs = (env.PATH ?? env.Path ?? "").split(pathMod.delimiter).filter(Boolean);
  for (const dir of dirs) {
    const found = candidates(pathMod.join(dir, expanded)).find((file) =>
      isExecutableFile(file, platform),
    );
    if (found !== undefined) {
      return found;
    }
  }
  return undefined;
}

module.exports = { findEgc };
