#!/bin/bash
# Here: the same checks as run.sh, on lavapipe, with the release harness, into .device/lavapipe.
set -u
cd "$(dirname "$0")/.."
export NO_COLOR=1
H=target/release/harness
L=.device/lavapipe; rm -rf $L; mkdir -p $L
S=.device/lavapipe-summary.txt; : > $S
one() {
  local name=$1 ex=$2; shift 2
  local t0=$(date +%s%N)
  $H check "$ex" "$@" --format json < /dev/null > $L/$name.json 2> $L/$name.err
  local rc=$?
  local t1=$(date +%s%N)
  printf '%-40s rc=%d %6d ms\n' "$name" "$rc" $(( (t1 - t0) / 1000000 )) >> $S
}
for ex in ex1 ex2 ex3 ex4 ex5 ex6 ex7; do one solution-$ex $ex --solution; one solution-$ex $ex --solution; done
while read -r ex n args; do
  one "$ex-$n" "$ex" --submission ".device/fixtures/$ex/$n" $args
done < .device/fixtures.txt
