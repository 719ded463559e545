#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/README.md) in build-fuzz with clang, ASan and UBSan at
# -O1, then runs each for SECONDS (default 60), two at a time, from its checked-in seeds.
#   tests/fuzz/run.sh [SECONDS] [TARGET...]      (targets: all by default)
# Each input is bounded: -max_len, -rss_limit_mb=2048, -timeout=10 s. New inputs collect in
# build-fuzz/corpus/<target>/; a crash, leak, OOM or slow unit leaves its input in
# build-fuzz/findings/<target>/ and makes the script exit 1 once every target has run.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
[ $# -gt 0 ] && shift
all=(ply xyz off pcmz mesh refine job_stream compare_stream)
targets=("$@")
[ $# -gt 0 ] || targets=("${all[@]}")

cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Release -DPCM_FUZZ=ON \
  -DCMAKE_CXX_COMPILER=clang++ >/dev/null
flock /tmp/pcm-build.lock cmake --build build-fuzz --target "${targets[@]/#/fuzz_}" -j 2

# The most bytes an input may have: refining is the slowest per byte.
max_len() { case "$1" in refine) echo 16384 ;; *) echo 65536 ;; esac; }

run_one() {
  local target=$1 seconds=$2 max_len=$3
  local out=build-fuzz/fuzz
  mkdir -p "$out/corpus/$target" "$out/findings/$target"
  local seeds=(tests/fuzz/corpus/"$target")
  [ -d tests/fuzz/regressions/"$target" ] && seeds+=(tests/fuzz/regressions/"$target")
  set +e
  UBSAN_OPTIONS=print_stacktrace=1 build-fuzz/tests/fuzz/fuzz_"$target" \
    -max_total_time="$seconds" -max_len="$max_len" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$out/findings/$target/" \
    "$out/corpus/$target" "${seeds[@]}" >"$out/$target.log" 2>&1
  echo $? >"$out/$target.rc"
}
export -f run_one

start=$(date +%s)
for t in "${targets[@]}"; do echo "$t $seconds $(max_len "$t")"; done |
  xargs -P 2 -L 1 bash -c 'run_one "$@"' _

failed=0
printf '%-15s %10s %8s %6s %7s %6s  %s\n' target execs exec/s cov ft corpus result
for t in "${targets[@]}"; do
  log=build-fuzz/fuzz/$t.log
  rc=$(cat "build-fuzz/fuzz/$t.rc")
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 || true)
  field() { sed -nE "s/.* $1: ([0-9]+).*/\1/p" <<<"$done_line"; }
  execs=$(sed -nE 's/^stat::number_of_executed_units: ([0-9]+)/\1/p' "$log")
  rate=$(sed -nE 's/^stat::average_exec_per_sec: +([0-9]+)/\1/p' "$log")
  result=ok
  if [ "$rc" != 0 ]; then
    result="FAILED (exit $rc): $(grep -m1 -E 'ERROR|SUMMARY|broken promise' "$log" || true)"
    failed=1
  fi
  printf '%-15s %10s %8s %6s %7s %6s  %s\n' "$t" "${execs:--}" "${rate:--}" "$(field cov)" \
    "$(field ft)" "$(field corp | head -1)" "$result"
done
echo "fuzz: ${#targets[@]} targets for ${seconds} s each in $(($(date +%s) - start)) s" \
  "(logs and findings in build-fuzz/fuzz/)"
exit $failed
