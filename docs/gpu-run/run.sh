#!/bin/bash
# Kept as the record of docs/gpu-run.md: it ran from .device/ (git-ignored) on the workplace's
# device machine, where $OUT is the folder whose files come back.
# On the device machine (no cargo there): grade the 7 solutions and every carried fixture on
# the NVIDIA GPU through Vulkan, with the release harness and the executables built here
# (target/kata/bin is content-keyed, so a cached executable is found and cargo never runs),
# then diff every verdict, score and diagnosis against the lavapipe reports made here with the
# same binaries, and time the GPU figures.
set -u
cd "$(dirname "$0")/.."
for f in .gl/*.deb; do dpkg -x "$f" /; done; ldconfig
icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
[ -f "$icd" ] || icd=$(find / \( -path /proc -o -path /sys \) -prune -o -name 'nvidia_icd*.json' -print 2>/dev/null | head -1)
export VK_DRIVER_FILES=$icd
{ echo "icd=$icd"; cat "$icd"; find / \( -path /proc -o -path /sys \) -prune -o -name '*icd*.json' -print 2>/dev/null; ldconfig -p | grep -i -E 'vulkan|GLX_nvidia|nvidia-glcore'; ls -la /usr/local/nvidia/lib* 2>&1 | head -40; } > $OUT/vulkan-debug.txt 2>&1
export KATA_WORKSPACE=$PWD NO_COLOR=1
# The lock the executables' content keys were computed with.
cp .device/Cargo.lock Cargo.lock
mkdir -p target/kata/bin /tmp/nv
xz -dc .device/bin.tar.xz | tar -C target/kata/bin -xf -
xz -dc .device/harness.xz > /tmp/harness && chmod +x /tmp/harness
H=/tmp/harness
{ nvidia-smi -L; nproc; uname -r; } > $OUT/machine.txt 2>&1
S=$OUT/summary.txt
: > $S
one() { # NAME EX ARGS...: one check, its JSON report and wall time
  local name=$1 ex=$2; shift 2
  local t0=$(date +%s%N)
  KATA_ADAPTER=nvidia $H check "$ex" "$@" --format json < /dev/null > /tmp/nv/$name.json 2> /tmp/nv/$name.err
  local rc=$?
  local t1=$(date +%s%N)
  printf '%-40s rc=%d %6d ms\n' "$name" "$rc" $(( (t1 - t0) / 1000000 )) >> $S
}
if [ "${1:-}" != bench ]; then
# Warm-up (the driver's first pipeline compiles), then each solution twice: the second is warm.
one warmup-ex1 ex1 --solution
for ex in ex1 ex2 ex3 ex4 ex5 ex6 ex7; do one solution-$ex $ex --solution; one solution-$ex $ex --solution; done
while read -r ex n args; do
  grep -qx "$ex/$n" .device/skip.txt && continue
  one "$ex-$n" "$ex" --submission ".device/fixtures/$ex/$n" $args
done < .device/fixtures.txt
for i in 1 2 3; do
  t0=$(date +%s%N); KATA_ADAPTER=nvidia $H check --all --solution > /tmp/all.txt 2>&1; rc=$?; t1=$(date +%s%N)
  echo "check --all --solution: rc=$rc $(( (t1 - t0) / 1000000 )) ms" >> $S
done
tail -12 /tmp/all.txt >> $S
python3 .device/compare.py .device/lavapipe /tmp/nv > $OUT/compare.txt 2>&1
tar -C /tmp -czf $OUT/nvidia-reports.tgz nv
fi
KATA_ADAPTER=nvidia timeout 300 $H bench --gpu-only --runs 5 --steps 2000 > $OUT/bench-gpu.txt 2>&1
echo "bench rc=$?" >> $OUT/bench-gpu.txt
