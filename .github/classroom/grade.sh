#!/usr/bin/env bash
# The grading commands of .github/workflows/classroom.yml, kept in one script so that the
# course's own tests run exactly what the workflow runs (tests/course/classroom.rs).
#
# Grades every exercise of this repository and writes the GitHub Classroom result object to
# $1 (default kata-result.json); with $GITHUB_OUTPUT set, also publishes it base64-encoded as
# the step output `result`, which autograding-grading-reporter reads.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-kata-result.json}

set +e
cargo run -q -p harness -- check --all --format classroom -q --require-sandbox > "$out"
status=$?
set -e
# 0 (passed) and 1 (not passed) are both grades; 2 means the grader itself failed, and the
# object in $out is then the reporter's "error" result.
if [ -n "${GITHUB_OUTPUT:-}" ]; then
  echo "result=$(base64 -w0 < "$out")" >> "$GITHUB_OUTPUT"
fi
[ "$status" -le 1 ] || exit "$status"
