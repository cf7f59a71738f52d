#!/usr/bin/env bash
# The finst command line as a user meets it: help, exit codes (0 ok, 1 bad
# input, 2 usage), messages naming the file, and sim → run → eval chained
# without glue. Usage: cli_test.sh <finst binary> <scratch folder> [release|sanitized]
# (sanitized: two bench variations are left to the Release run, tests/CMakeLists.txt).
set -u
finst=$1
dir=$2
build=${3:-release}
rm -rf "$dir" && mkdir -p "$dir"
failures=0
passes=0
ok() { echo "ok: $1"; passes=$((passes + 1)); }
check() {  # check <description> <expected code> <stderr/stdout pattern or ""> -- command...
  local what=$1 want=$2 pattern=$3
  shift 4
  local out code
  out=$("$@" 2>&1)
  code=$?
  if [ "$code" -ne "$want" ]; then
    echo "FAIL: $what: exit $code, expected $want"; echo "$out" | head -5; failures=$((failures + 1)); return
  fi
  if [ -n "$pattern" ] && ! grep -q -- "$pattern" <<<"$out"; then
    echo "FAIL: $what: output lacks '$pattern'"; echo "$out" | head -5; failures=$((failures + 1)); return
  fi
  ok "$what"
}

check "help lists the subcommands" 0 "report" -- "$finst" --help
check "the version" 0 "finst " -- "$finst" --version
for sub in sim run eval render report bench; do
  check "finst $sub --help" 0 "--" -- "$finst" "$sub" --help
done
check "sim's help names its flags" 0 "--scenario" -- "$finst" sim --help
check "no subcommand is a usage error" 2 "" -- "$finst"
check "an unknown flag is a usage error" 2 "bogus" -- "$finst" run --input "$dir" --output "$dir/o" --bogus
check "a missing required option is a usage error" 2 "output" -- "$finst" run --input "$dir"
check "a missing input folder is bad input, named" 1 "$dir/nowhere: no such folder" -- \
  "$finst" run --input "$dir/nowhere" --output "$dir/out0"
mkdir -p "$dir/empty"
check "a folder without PCD files is bad input" 1 "no .pcd files" -- "$finst" run --input "$dir/empty" --output "$dir/out1"
check "a short synthetic sequence" 0 "30 frames" -- \
  "$finst" sim --scenario occluding --seed 5 --frames 30 --no-noise --out "$dir/seq"
before=$(ls -la "$dir/seq" | md5sum)
contents=$(cd "$dir/seq" && find . -type f -exec md5sum {} + | sort | md5sum)
check "output inside the input is refused" 1 "input folder" -- "$finst" run --input "$dir/seq" --output "$dir/seq/result"
check "output equal to the input is refused" 1 "input folder" -- "$finst" run --input "$dir/seq" --output "$dir/seq"
after=$(ls -la "$dir/seq" | md5sum)
[ "$before" = "$after" ] && ok "the input folder is untouched" || { echo "FAIL: the input folder changed"; failures=$((failures + 1)); }
check "run on the sequence" 0 "tracks.csv" -- "$finst" run --input "$dir/seq" --output "$dir/result"
[ -f "$dir/result/tracks.csv" ] && [ -f "$dir/result/run.json" ] && [ "$(ls "$dir/result"/*.pcd | wc -l)" -eq 30 ] \
  && ok "30 labelled frames, tracks.csv, run.json" || { echo "FAIL: run outputs missing"; failures=$((failures + 1)); }
check "truth against itself scores 1" 0 "PMOTA mean 1.0000" -- \
  "$finst" eval --truth "$dir/seq" --result "$dir/seq" --json "$dir/self.json"
grep -q '"pmota_mean": 1.0' "$dir/self.json" && ok "metrics.json" || { echo "FAIL: metrics.json"; failures=$((failures + 1)); }
check "eval of the run" 0 "PMOTA mean" -- "$finst" eval --truth "$dir/seq" --result "$dir/result" --ignore-hand
check "eval's --json inside the truth folder is refused" 1 "lies in the input folder" -- \
  "$finst" eval --truth "$dir/seq" --result "$dir/result" --json "$dir/seq/metrics.json"
check "eval's --csv inside the result folder is refused" 1 "lies in the input folder" -- \
  "$finst" eval --truth "$dir/seq" --result "$dir/result" --csv "$dir/result/scores.csv"
check "eval's --csv onto a frame of the result is refused" 1 "lies in the input folder" -- \
  "$finst" eval --truth "$dir/seq" --result "$dir/result" --csv "$dir/result/frame_00000.pcd"
check "eval's --json and --csv on one file is refused" 1 "both --json and --csv" -- \
  "$finst" eval --truth "$dir/seq" --result "$dir/result" --json "$dir/m.out" --csv "$dir/m.out"
after=$(cd "$dir/seq" && find . -type f -exec md5sum {} + | sort | md5sum)
[ "$contents" = "$after" ] && [ ! -e "$dir/result/scores.csv" ] && ok "eval wrote nothing into its inputs" ||
  { echo "FAIL: eval wrote into an input"; failures=$((failures + 1)); }
check "a bad config key is named" 1 "front_end.leef" -- bash -c \
  "echo '{\"front_end\": {\"leef\": 0.02}}' > '$dir/bad.json'; '$finst' run --input '$dir/seq' --output '$dir/r2' --config '$dir/bad.json'"
check "an absurd parameter is refused" 1 "window" -- bash -c \
  "echo '{\"tracker\": {\"window\": 0}}' > '$dir/zero.json'; '$finst' run --input '$dir/seq' --output '$dir/r3' --config '$dir/zero.json'"
check "a truncated frame is named" 1 "frame_00003.pcd" -- bash -c \
  "mkdir -p '$dir/cut' && cp '$dir/seq'/frame_0000[0-4].pcd '$dir/cut/' && truncate -s 5000 '$dir/cut/frame_00003.pcd' && '$finst' run --input '$dir/cut' --output '$dir/r4'"
check "every method runs" 0 "tracks.csv" -- bash -c \
  "'$finst' run --input '$dir/seq' --output '$dir/r5' --method feature && '$finst' run --input '$dir/seq' --output '$dir/r6' --method location"
head -1 "$dir/result/tracks.csv" | grep -q ',state,rectified$' && ok "tracks.csv says how each object was rectified" \
  || { echo "FAIL: tracks.csv header"; failures=$((failures + 1)); }
grep -q '"method": "proposed"' "$dir/result/run.json" && ok "the proposed method is the default" \
  || { echo "FAIL: default method"; failures=$((failures + 1)); }
check "an unknown method is a usage error" 2 "method" -- "$finst" run --input "$dir/seq" --output "$dir/r7" --method magic
check "a bad rectification key is named" 1 "rectification.graph.alpah" -- bash -c \
  "echo '{\"rectification\": {\"graph\": {\"alpah\": 0.5}}}' > '$dir/bad2.json'; '$finst' run --input '$dir/seq' --output '$dir/r8' --config '$dir/bad2.json'"

# Reliability (#9): hostile files are named, odd but valid folders run, the
# same input gives byte-identical outputs, the input is never written to.
mkdir -p "$dir/zero" "$dir/garbage" "$dir/mixed"
cp "$dir/seq/frame_00000.pcd" "$dir/zero/" && : > "$dir/zero/frame_00001.pcd"
check "a zero-byte frame is named" 1 "frame_00001.pcd" -- "$finst" run --input "$dir/zero" --output "$dir/r9"
head -c 4096 /dev/zero | tr '\0' '\251' > "$dir/garbage/frame_00000.pcd"
check "a binary-garbage frame is named" 1 "frame_00000.pcd" -- "$finst" run --input "$dir/garbage" --output "$dir/r10"
cp "$dir/seq/frame_00000.pcd" "$dir/mixed/a_00.pcd"
cp "$(dirname "$0")/../fuzz/corpus/pcd/ascii_xyz.pcd" "$dir/mixed/a_01.pcd"  # 12 points, x y z only
cp "$dir/seq/frame_00002.pcd" "$dir/mixed/a_02.pcd"
check "frames of other point types and sizes in one folder" 0 "3 frames" -- "$finst" run --input "$dir/mixed" --output "$dir/r11"
sizes() { for f in "$1"/*.pcd; do grep -a -m1 '^POINTS' "$f"; done | tr '\n' ' '; }
[ "$(sizes "$dir/mixed")" = "$(sizes "$dir/r11")" ] && ok "each labelled frame has its input's size" \
  || { echo "FAIL: sizes $(sizes "$dir/mixed") vs $(sizes "$dir/r11")"; failures=$((failures + 1)); }
mkdir -p "$dir/nan"
{ printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA ascii\n'
  for _ in $(seq 12); do echo "nan nan nan"; done; } > "$dir/nan/f0.pcd"
check "an organized all-NaN frame is all background" 0 "1 frames" -- "$finst" run --input "$dir/nan" --output "$dir/r13"
[ "$(wc -l < "$dir/r13/tracks.csv")" -eq 1 ] && ok "an all-NaN frame has no objects" \
  || { echo "FAIL: objects in an all-NaN frame"; failures=$((failures + 1)); }
"$finst" run --input "$dir/seq" --output "$dir/r12" >/dev/null 2>&1
identical=1
for f in "$dir/result"/*.pcd "$dir/result/tracks.csv"; do cmp -s "$f" "$dir/r12/$(basename "$f")" || identical=0; done
[ "$identical" -eq 1 ] && ok "two runs give byte-identical frames and tracks.csv" \
  || { echo "FAIL: a second run differs"; failures=$((failures + 1)); }
[ "$contents" = "$(cd "$dir/seq" && find . -type f -exec md5sum {} + | sort | md5sum)" ] \
  && ok "no run wrote into its input folder" || { echo "FAIL: the input folder's files changed"; failures=$((failures + 1)); }

# Progress: on a terminal only (script(1) gives the command one), never when piped.
if command -v script >/dev/null 2>&1; then
  tty_out=$(script -qec "'$finst' sim --scenario apart --seed 2 --frames 30 --output '$dir/tty_seq'" /dev/null 2>&1)
  grep -q "frame 30/30" <<<"$tty_out" && grep -q "frames/s" <<<"$tty_out" && grep -q "ETA" <<<"$tty_out" \
    && ok "progress on a terminal: frame i/N, frames/s, ETA" || { echo "FAIL: no progress on a terminal"; failures=$((failures + 1)); }
  piped_err=$("$finst" sim --scenario apart --seed 2 --frames 30 --output "$dir/tty_seq" 2>&1 >/dev/null | cat)
  [ -z "$piped_err" ] && ok "no progress when piped" || { echo "FAIL: progress when piped: $piped_err"; failures=$((failures + 1)); }
fi

# What a user sees (#8): render and report.
check "render beside the truth" 0 "3 images" -- \
  "$finst" render --input "$dir/result" --truth "$dir/seq" --output "$dir/png" --every 10
[ "$(ls "$dir/png"/*.png | wc -l)" -eq 3 ] && head -c 8 "$dir/png/frame_00000.png" | grep -q PNG \
  && ok "three PNG files" || { echo "FAIL: render outputs"; failures=$((failures + 1)); }
check "render into the input is refused" 1 "input folder" -- \
  "$finst" render --input "$dir/result" --output "$dir/result/png"
check "render with a truth of another length is refused" 1 "frames, but the truth" -- \
  "$finst" render --input "$dir/result" --truth "$dir/cut" --output "$dir/png2"
check "render of unorganized frames says so" 1 "a_01.pcd: not an organized cloud" -- \
  "$finst" render --input "$dir/r11" --output "$dir/png3"
check "render of a missing folder names it" 1 "$dir/nowhere" -- "$finst" render --input "$dir/nowhere" --output "$dir/png4"
check "render --every 0 is a usage error" 2 "every" -- "$finst" render --input "$dir/result" --output "$dir/png5" --every 0
check "report of three methods" 0 "report.html" -- "$finst" report --truth "$dir/seq" --ignore-hand \
  --result "$dir/result" --result "$dir/r5" --result "$dir/r6" --output "$dir/report"
[ "$(grep -o 'class="plot pmota"' "$dir/report/report.html" | wc -l)" -eq 3 ] && ok "one PMOTA plot per method" \
  || { echo "FAIL: PMOTA plots in the report"; failures=$((failures + 1)); }
check "report prints the Table I summary" 0 "^feature " -- "$finst" report --truth "$dir/seq" \
  --result "$dir/result" --result "$dir/r5" --output "$dir/report"
check "report without truth has times only" 0 "report.html" -- "$finst" report --result "$dir/result" --output "$dir/report2"
check "report --ignore-hand needs the truth" 1 "--truth" -- "$finst" report --ignore-hand --result "$dir/result" --output "$dir/report3"
check "report of a result that is not of this truth" 1 "frames, but the truth" -- \
  "$finst" report --truth "$dir/cut" --result "$dir/result" --output "$dir/report4"
check "report without --result is a usage error" 2 "result" -- "$finst" report --output "$dir/report5"
check "report into a result folder is refused" 1 "input folder" -- "$finst" report --result "$dir/result" --output "$dir/result"
check "report into a folder finst did not make is refused" 1 "not empty" -- "$finst" report --result "$dir/result" --output "$dir/mixed"

# Labels alone (--fields label): the same labels, a fraction of the bytes; eval,
# render and report read either form; the frames they label come from run.json.
check "run --fields label" 0 "labels of each frame" -- "$finst" run --input "$dir/seq" --output "$dir/lab" --fields label
grep -q '"fields": "label"' "$dir/lab/run.json" && ok "run.json says the frames hold labels only" \
  || { echo "FAIL: run.json fields"; failures=$((failures + 1)); }
whole_kb=$(du -sk "$dir/result" | cut -f1); lab_kb=$(du -sk "$dir/lab" | cut -f1)
[ "$lab_kb" -lt $((whole_kb / 10)) ] && ok "labels alone: ${lab_kb} kB against ${whole_kb} kB whole" \
  || { echo "FAIL: labels alone take ${lab_kb} kB, whole frames ${whole_kb} kB"; failures=$((failures + 1)); }
check "labels alone equal the whole frames' labels" 0 "PMOTA mean 1.0000" -- \
  "$finst" eval --truth "$dir/result" --result "$dir/lab"
[ "$("$finst" eval --truth "$dir/seq" --result "$dir/lab" --ignore-hand)" = "$("$finst" eval --truth "$dir/seq" --result "$dir/result" --ignore-hand)" ] \
  && ok "eval scores labels alone as the whole frames" || { echo "FAIL: eval of labels alone differs"; failures=$((failures + 1)); }
check "render of labels alone" 0 "3 images" -- "$finst" render --input "$dir/lab" --truth "$dir/seq" --output "$dir/png_lab" --every 10
cmp -s "$dir/png/frame_00010.png" "$dir/png_lab/frame_00010.png" && ok "the same image as of the whole frames" \
  || { echo "FAIL: render of labels alone differs"; failures=$((failures + 1)); }
check "render of labels alone into their frames' folder is refused" 1 "input folder" -- \
  "$finst" render --input "$dir/lab" --output "$dir/seq/png"
check "render of labels alone whose frames are gone names --frames" 1 "--frames" -- bash -c \
  "cp -r '$dir/lab' '$dir/lab_moved' && sed -i 's#\"input_frames\": \"[^\"]*\"#\"input_frames\": \"$dir/gone\"#' '$dir/lab_moved/run.json' && '$finst' render --input '$dir/lab_moved' --output '$dir/png_gone'"
check "render --frames names them" 0 "3 images" -- "$finst" render --input "$dir/lab_moved" --frames "$dir/seq" --output "$dir/png_frames" --every 10
check "report of labels alone beside whole frames" 0 "report.html" -- "$finst" report --truth "$dir/seq" --ignore-hand \
  --result "$dir/lab" --result "$dir/result" --output "$dir/report_lab"

check "bench prints Table I" 0 "proposed" -- "$finst" bench --scenarios apart --seeds 7 --frames 30
if [ "$build" != sanitized ]; then
  check "bench --ceiling: objects never in contact are all known at once" 0 "ceiling  *1\.0000" -- "$finst" bench --scenarios apart --seeds 7 --frames 30 --methods location --ceiling
  check "bench --objects: a scenario variation" 0 "4 objects" -- "$finst" bench --scenarios apart --seeds 7 --frames 30 --methods location --objects 4
  check "bench --objects list: a block per count" 0 "apart/4 " -- "$finst" bench --scenarios apart --seeds 7 --frames 30 --methods location --objects 2,4
fi
check "bench --objects list: unstacking skips two" 0 "unstacking/2 (skipped" -- "$finst" bench --scenarios unstacking --seeds 7 --frames 30 --methods location --objects 2,3
check "bench refuses a bad seed list" 1 "--seeds" -- "$finst" bench --seeds 1,x --frames 30
check "bench refuses unstacking two objects" 1 "--objects" -- "$finst" bench --scenarios unstacking --seeds 7 --frames 30 --objects 2
check "bench refuses an object count out of range" 1 "--objects" -- "$finst" bench --scenarios apart --seeds 7 --frames 30 --objects 3,9
check "bench refuses too few frames" 1 "" -- "$finst" bench --scenarios apart --seeds 1 --frames 3

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
