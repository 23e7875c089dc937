#!/usr/bin/env bash
# test/run.sh: check editors/vim against the annotated samples, and its indentation
# against the examples (needs vim and python3).
exec python3 "$(dirname "${BASH_SOURCE[0]}")/check.py"
