#!/usr/bin/env bash
# Reruns issue 13's hostile and invalid inputs against the built rovar and prints one
# table row each: | case | exit | seconds | peak RSS MB | first error / warning / summary |
# (the stream cases print the stream's summary). Scratch files in a temporary folder.
# Needs a built rovar (scripts/demo.sh or scripts/test.sh builds it) and /usr/bin/time
# (scripts/bootstrap.sh installs it).
# Usage: scripts/hostile_cases.sh [ROVAR]   (default build/src/apps/rovar)
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
R=$(realpath "${1:-build/src/apps/rovar}")
S=$(realpath data/sample/home-practical-walk)
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"

run() {
  local name=$1
  shift
  /usr/bin/time -f "__T %e %M" -o t.txt "$@" >out.txt 2>&1
  local rc=$? s kb msg
  read -r _ s kb < <(grep __T t.txt)
  msg=$(grep -m1 -E "error|warning|withheld" out.txt | sed -E 's/^[IWE][0-9]{4} [^]]*\] //')
  [ -z "$msg" ] && msg=$(grep -m1 -E "wrote|lines:" out.txt)
  printf '| %s | %s | %s | %d | %s |\n' "$name" "$rc" "$s" $((kb / 1024)) "${msg:0:520}"
}
fresh() { rm -rf "$1" o; cp -r "$S" "$1"; }
# stream LINES [ANCHORS [META]]: rovar stream on a file of lines, estimates discarded.
cat >stream <<EOS
#!/usr/bin/env bash
exec "$R" stream --anchors "\${2:-$S/anchors.csv}" --meta "\${3:-$S/meta.yaml}" <"\$1" >/dev/null
EOS
chmod +x stream

# The sample's uwb.csv and vo.csv as stream lines, in time order.
{ tail -n +2 "$S/uwb.csv" | sed 's/^/uwb,/'; tail -n +2 "$S/vo.csv" | sed 's/^/vo,/'; } |
  sort -t, -k2,2g -s >lines.txt

echo "| case | exit | s | RSS MB | message |"
echo "| --- | --- | --- | --- | --- |"
fresh r1; echo "1000000,a0,0,0,0,100" >>r1/vo.csv
run "vo.csv row at t = 1e6 s: track rovar-graph" "$R" track --method rovar-graph --data r1 --out o
(cat lines.txt; echo "vo,1000000.0,a0,1.0,1.0,0.0,300") >s1.txt
run "stream + vo,1000000.0,a0,1.0,1.0,0.0,300" ./stream s1.txt
head -n 2000 lines.txt >s2.txt; echo "uwb,1000000.0,a0,H0,3.0" >>s2.txt; tail -n +2001 lines.txt >>s2.txt
run "stream + uwb,1000000.0,a0,H0,3.0" ./stream s2.txt
awk -F, 'BEGIN{OFS=","} {if ($2 + 0 >= 15) $2 = sprintf("%.9f", $2 + 60); print}' lines.txt >s3.txt
run "stream with a 60 s pause of every stream" ./stream s3.txt
# The streams' estimates against gt.csv (the pause's second part shifted back by 60 s).
ate() {
  rm -rf est && mkdir est
  "$R" stream --anchors "$S/anchors.csv" --meta "$S/meta.yaml" <"$1" 2>/dev/null |
    awk -F, -v shift="$2" '{t = $1 + 0; if (shift > 0 && t > 15.5 && t < 75) print "made-up pose in the pause at " $1;
      if (shift > 0 && t >= 75) t -= shift;
      printf "%.9f %s %s 1.2 0 0 %.9f %.9f\n", t, $3, $4, sin($5 / 2), cos($5 / 2) > ("est/" $2 ".tum")}'
  "$R" eval --gt "$S" --est est | grep -E "^(tracker|estimate)"
}
echo "  ATE of the clean stream, per agent:"
ate lines.txt 0 | sed 's/^/    /'
echo "  ATE of the stream with the far-future line, per agent:"
ate s2.txt 0 | sed 's/^/    /'
echo "  ATE of the stream with the 60 s pause (estimates after it compared 60 s back):"
ate s3.txt 60 | sed 's/^/    /'
fresh r2; echo "H5,1e160,4.94,2.3" >>r2/anchors.csv
for v in "inspect r2" "track --method rovar-graph --online --data r2 --out o" "compare --data r2"; do
  run "anchor x = 1e160: $v" "$R" $v
done
run "anchor x = 1e160: stream" ./stream lines.txt r2/anchors.csv
fresh r3; sed -i 's/tag_height_m: 1.2/tag_height_m: 1e300/' r3/meta.yaml
run "tag_height_m: 1e300: track --batch" "$R" track --method rovar-graph --batch --data r3 --out o
run "tag_height_m: 1e300: stream" ./stream lines.txt "$S/anchors.csv" r3/meta.yaml
fresh r4; sed -i '2s/,1.980622,/,1e200,/' r4/gt.csv; mkdir -p e4; echo "0 0 0 0 0 0 0 1" >e4/a0.tum
run "GT x = 1e200: eval" "$R" eval --gt r4 --est e4
fresh r5; awk -F, 'BEGIN{OFS=","} NR>1{$4="0"} {print}' "$S/uwb.csv" >r5/uwb.csv
run "all ranges 0: track rovar-graph" "$R" track --method rovar-graph --data r5 --out o
for n in 1 2; do
  fresh "a$n"; head -n $((n + 1)) "$S/anchors.csv" >"a$n/anchors.csv"
  sed -i '/nlos_anchors/d' "a$n/meta.yaml"; rm "a$n/uwb_truth.csv"
  awk -F, -v n="$n" 'BEGIN{OFS=","} NR==1||$3=="H0"||(n==2&&$3=="H1"){print}' "$S/uwb.csv" >"a$n/uwb.csv"
  run "$n anchor(s): track rovar-graph" "$R" track --method rovar-graph --data "a$n" --out o
done
fresh r8; awk -F, 'BEGIN{OFS=","} NR>1{$3="2.5"} {print}' "$S/anchors.csv" >r8/anchors.csv
run "collinear anchors: track rf" "$R" track --method rf --data r8 --out o
fresh r9; awk -F, 'BEGIN{OFS=","} NR>1{$2="1.0";$3="1.0"} {print}' "$S/anchors.csv" >r9/anchors.csv
run "coincident anchors: track rovar-graph" "$R" track --method rovar-graph --data r9 --out o
fresh r10; sed -i 's/agents: \[a0, a1\]/agents: [a0, a1, a2]/' r10/meta.yaml
run "meta.yaml names a2, no ranges: track" "$R" track --method rovar-graph --data r10 --out o
fresh r11; sed -i 's/agents: \[a0, a1\]/agents: [a0]/' r11/meta.yaml
run "uwb.csv has a1, meta.yaml only a0: track" "$R" track --method rovar-graph --data r11 --out o
fresh r12
awk -F, 'BEGIN{OFS=","} NR>1{$1=sprintf("%.9f",1700000000+$1)} {print}' "$S/uwb.csv" >r12/uwb.csv
run "uwb.csv in Unix time, vo.csv relative: track" "$R" track --method rovar-graph --data r12 --out o
fresh r13; sed -i 's/tag_height_m: 1.2/tag_height_m: -50/' r13/meta.yaml
run "tag_height_m: -50: track" "$R" track --method rovar-graph --data r13 --out o
fresh r14; head -c 230 "$S/meta.yaml" >r14/meta.yaml
run "meta.yaml cut at byte 230: inspect" "$R" inspect r14
fresh r15; awk -F, 'BEGIN{OFS=","; srand(3)} NR>1 && rand()<0.1{$4="199"} {print}' "$S/uwb.csv" >r15/uwb.csv
run "10 % of the ranges at 199 m: track rf" "$R" track --method rf --data r15 --out o
ln -s r16 r16; run "recording folder a symlink to itself: inspect" "$R" inspect r16
fresh r17; rm r17/vo.csv; ln -s vo.csv r17/vo.csv
run "vo.csv a symlink loop: inspect" "$R" inspect r17
fresh r18
(printf 't,agent,\033[31manchor,range,cir_power,preamble_count,rx_power,fp_power\n'; tail -n +2 "$S/uwb.csv") >r18/uwb.csv
run "ESC bytes in a header: inspect" "$R" inspect r18
mkdir -p o19; echo stale >o19/a9.tum
run "--out holds a stale a9.tum: track" "$R" track --method vo --data "$S" --out o19
run "the same with --force" "$R" track --method vo --data "$S" --out o19 --force
echo "  (o19 now: $(ls o19 | tr '\n' ' '))"
mkdir -p o20; echo precious >victim.txt; ln -s ../victim.txt o20/a0.tum
run "o/a0.tum -> ../victim.txt: track --force" "$R" track --method vo --data "$S" --out o20 --force
echo "  (victim.txt: $(cat victim.txt); o20/a0.tum a symlink: $(test -L o20/a0.tum && echo yes || echo no))"
yes "uwb,1.0,a0,H99,2.0" | head -n 3000000 >rejected.txt
run "stream: 3 M rejected lines" ./stream rejected.txt
{ printf 'uwb,1.0,a0,H0,'; head -c 300000000 /dev/zero | tr '\0' 'x'; echo; } >long.txt
run "stream: one 300 MB line" ./stream long.txt
rm -f rejected.txt long.txt
awk 'BEGIN{for (k = 0; k < 20000; ++k) printf "uwb,%.3f,ag%d,H0,2.0\n", 1 + k * 0.001, k}' >agents.txt
run "stream: 20,000 agent ids (no --meta)" "$R" stream --anchors "$S/anchors.csv" <agents.txt
fresh r21; head -c 200000000 /dev/urandom >r21/uwb.csv
run "uwb.csv: 200 MB of random bytes: inspect" "$R" inspect r21

# Batch memory per agent-hour: one agent walking the home for ~1 hour (180 laps, 14 Hz
# epochs of ~6 ranges), the batch's peak RSS less that of `rovar --help` (the libraries).
"$R" simulate --env "$ROOT/config/environments/home.yaml" --conditions practical --laps 180 \
  --seed 5 --out hour >/dev/null
run "batch, 1 agent-hour: track --batch" "$R" track --method rovar-graph --batch --data hour --out o
/usr/bin/time -f "%M" -o base.txt "$R" --help >/dev/null
read -r _ _ peak_kb < <(grep __T t.txt)
base_kb=$(cat base.txt)
awk -F, -v peak="$peak_kb" -v base="$base_kb" 'NR > 1 {t = $1} END {
  printf "  (peak %d MB less the libraries %d MB over %.3f h: %.0f MB per agent-hour)\n",
    peak / 1024, base / 1024, t / 3600, (peak - base) / 1024 / (t / 3600) }' hour/gt.csv
