#!/usr/bin/env bash
# Builds rovar's libFuzzer harnesses (tests/fuzz, clang, ASan + UBSan) in build-fuzz and
# runs each for SECONDS (default 60) on a corpus seeded from the sample recording
# (build-fuzz/corpus/NAME/, regenerated seeds plus what earlier runs found). Prints each
# harness's runs and seconds and "no finding" or the crash artifact (build-fuzz/artifacts/);
# exits non-zero when any harness found something. Logs: build-fuzz/logs/NAME.log.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."

duration="${1:-60}"
if ! [[ "$duration" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: scripts/fuzz.sh [SECONDS]" >&2; exit 2
fi

scripts/bootstrap.sh
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DROVAR_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build-fuzz -j "$(nproc)"

out=build-fuzz
sample=data/sample/home-practical-walk
mkdir -p "$out/artifacts" "$out/logs"

# ---- seed corpora (a few files and lines of the sample recording) -------------------
seed_dir() { mkdir -p "$out/corpus/$1"; echo "$out/corpus/$1"; }

# recording: byte 0 picks the file (its index in fuzz_recording.cpp), byte 1's parity
# sets skip_bad_rows, the rest is the file's new contents.
dir=$(seed_dir recording)
files=(meta.yaml anchors.csv uwb.csv vo.csv gt.csv imu.csv inter_agent_uwb.csv uwb_truth.csv)
for i in "${!files[@]}"; do
  name=${files[$i]}
  for skip in 0 1; do
    {
      printf "\\x$(printf %02x "$i")\\x0$skip"
      case "$name" in
        meta.yaml) cat "$sample/$name" ;;
        imu.csv) printf 't,agent,ax,ay,az,gx,gy,gz\n0.000000000,a0,0.01,-0.02,9.81,0,0,0.001\n'
                 printf '0.005000000,a0,0.012,-0.018,9.805,0,0,0.001\n' ;;
        inter_agent_uwb.csv) printf 't,agent,peer,range\n0.050000000,a0,a1,9.8\n'
                             printf '0.050000000,a1,a0,9.81\n' ;;
        *) head -n 6 "$sample/$name" ;;
      esac
    } > "$dir/seed-$name-$skip"
  done
done

dir=$(seed_dir meta_yaml)
cp "$sample/meta.yaml" "$dir/seed-sample.yaml"
printf 'format_version: 1\n' > "$dir/seed-minimal.yaml"

# tum: the sample's ground truth as TUM rows (t x y z qx qy qz qw).
dir=$(seed_dir tum)
awk -F, 'NR > 1 && NR <= 6 { print $1, $3, $4, $5, 0, 0, 0, 1 }' "$sample/gt.csv" > "$dir/seed-gt.tum"
{ printf '# t x y z qx qy qz qw\n'
  awk -F, 'NR > 1 && NR <= 4 { print $1 "," $3 "," $4 "," $5 ",0,0,0.7071068,0.7071068" }' \
    "$sample/gt.csv"
} > "$dir/seed-commas.tum"

# stream_line: one line each, as `rovar stream` reads them.
dir=$(seed_dir stream_line)
n=0
while IFS= read -r line; do
  printf 'uwb,%s' "$line" > "$dir/seed-uwb-$n"; n=$((n + 1))
done < <(sed -n 2,4p "$sample/uwb.csv")
n=0
while IFS= read -r line; do
  printf 'vo,%s' "$line" > "$dir/seed-vo-$n"; n=$((n + 1))
done < <(sed -n 2,4p "$sample/vo.csv")
printf 'uwb,0.5,a0,H1,2.3' > "$dir/seed-uwb-short"
printf 'peer,0.5,a0,a1,3.25' > "$dir/seed-peer"
printf 'imu,0.5,a0,0.12,-0.03,9.81,0.001,-0.002,0.35' > "$dir/seed-imu"
printf 'vo,0.5,a0,1.0,2.0,0.1,,0.8' > "$dir/seed-vo-z"

# ---- run ------------------------------------------------------------------------------
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
findings=0
summary=()
for name in recording meta_yaml tum stream_line; do
  log="$out/logs/$name.log"
  echo "fuzz: fuzz_$name for ${duration} s (log $log)"
  start=$(date +%s)
  rc=0
  "$out/tests/fuzz/fuzz_$name" -max_total_time="$duration" -max_len=65536 -rss_limit_mb=2048 \
    -timeout=10 -print_final_stats=1 -artifact_prefix="$out/artifacts/$name-" \
    "$out/corpus/$name" > "$log" 2>&1 || rc=$?
  seconds=$(($(date +%s) - start))
  runs=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)
  if [ -z "$runs" ]; then runs=$(sed -n 's/^#\([0-9]*\)[[:space:]].*/\1/p' "$log" | tail -n 1); fi
  artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
  if [ "$rc" -eq 0 ] && [ -z "$artifact" ]; then
    result="no finding"
  else
    findings=$((findings + 1))
    result="FINDING (exit $rc): ${artifact:-no artifact, see $log}"
  fi
  summary+=("$(printf '%-18s runs %-10s seconds %-5s %s' "fuzz_$name" "${runs:-?}" "$seconds" \
    "$result")")
done

echo "fuzz: summary (${duration} s each)"
printf '  %s\n' "${summary[@]}"
if [ "$findings" -gt 0 ]; then
  echo "fuzz: $findings harness(es) found something; reproduce with" \
    "build-fuzz/tests/fuzz/fuzz_NAME ARTIFACT" >&2
  exit 1
fi
