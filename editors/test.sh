#!/usr/bin/env bash
# editors/test.sh: test the editor support: the VS Code grammar, its egc lookup, the Vim files.
#
# Installs the pinned npm tools itself (npm ci from package-lock.json), runs
# vscode-tmgrammar-test over editors/vscode/tests/*.egraph.test and the Node unit
# tests, and, when Vim is installed, the Vim highlighting checks. Exits non-zero
# on any failure; the last line is a one-line summary.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
failed=()
passed=()

run() {
  local name="$1"
  shift
  echo "--- $name"
  if "$@"; then
    passed+=("$name")
  else
    failed+=("$name")
  fi
}

cd "$here/vscode" || exit 2
if ! npm ci --no-audit --no-fund --loglevel=error; then
  echo "editors: FAILED (npm ci)"
  exit 1
fi
run "textmate grammar" npx --no-install vscode-tmgrammar-test "tests/*.egraph.test"
run "extension" node --test tests/find-egc.test.js tests/extension.test.js tests/language-configuration.test.js
if command -v vim >/dev/null 2>&1; then
  run "vim syntax" "$here/vim/test/run.sh"
else
  echo "--- vim syntax: skipped (vim not installed)"
fi

if [ "${#failed[@]}" -gt 0 ]; then
  echo "editors: FAILED (${failed[*]}); passed: ${passed[*]:-none}"
  exit 1
fi
echo "editors: ok (${passed[*]})"
