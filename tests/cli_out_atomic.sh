#!/usr/bin/env bash
# plan --out is all-or-nothing, and output errors are errors. Usage: cli_out_atomic.sh CCPLAN WORKDIR
# Each case fails a run mid-way (bad option found late, a file-size limit standing in for a full
# disk, SIGTERM while trajectory.csv is being written, a full stdout) and checks that the target
# holds exactly what it held before: nothing new, nothing half-written, no temporary directory.
set -u
CCPLAN="$1"
WORK="$2"
rm -rf "$WORK" && mkdir -p "$WORK" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
snapshot() { (cd "$1" 2>/dev/null && find . -type f -exec md5sum {} + | sort) ; }
no_temp() { ls -A "$WORK" | grep -q 'ccplan-tmp' && fail "$1: a temporary directory was left: $(ls -A "$WORK")"; }

# A complete earlier run to protect.
"$CCPLAN" plan --out "$WORK/out" > /dev/null || fail "first run"
before=$(snapshot "$WORK/out")
[ -s "$WORK/out/trajectory.csv" ] && [ -s "$WORK/out/summary.json" ] || fail "first run wrote no files"

# 1. A failure found after planning (too short a duration; too many samples).
"$CCPLAN" plan --out "$WORK/out" --duration 0.5 > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "short duration: exit $rc"
"$CCPLAN" plan --out "$WORK/out" --period 1e-7 > "$WORK/stdout" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "tiny period: exit $rc"
grep -q "status solved" "$WORK/stdout" && fail "tiny period: printed solved before failing"
[ "$(snapshot "$WORK/out")" = "$before" ] || fail "a failed run changed the earlier output"
no_temp "failed run"

# 2. A full disk mid-way (a file-size limit makes the writes fail as ENOSPC would).
( ulimit -f 16; "$CCPLAN" plan --out "$WORK/out" --period 0.0001 --duration 60 > /dev/null 2>&1 ); rc=$?
[ $rc -eq 2 ] || fail "file-size limit: exit $rc"
[ "$(snapshot "$WORK/out")" = "$before" ] || fail "a full disk changed the earlier output"
( ulimit -f 16; "$CCPLAN" plan --out "$WORK/new" --period 0.0001 --duration 60 > /dev/null 2>&1 )
[ -e "$WORK/new" ] && fail "a full disk left a new directory"
no_temp "full disk"

# 3. SIGTERM while trajectory.csv is being written (about 50 M rows: many seconds).
"$CCPLAN" plan --out "$WORK/out" --period 0.00001 --duration 500 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 100); do
  ls -A "$WORK" | grep -q 'ccplan-tmp' && [ -n "$(find "$WORK" -path '*ccplan-tmp*' -name trajectory.csv -size +1k)" ] && break
  sleep 0.05
done
kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 143 ] || fail "SIGTERM: exit $rc (expected 143)"
[ "$(snapshot "$WORK/out")" = "$before" ] || fail "SIGTERM changed the earlier output"
no_temp "SIGTERM"

# 4. An unwritable stdout: exit 2 and the output directory is not committed.
"$CCPLAN" plan --json > /dev/full 2> /dev/null; rc=$?
[ $rc -eq 2 ] || fail "plan --json > /dev/full: exit $rc"
"$CCPLAN" fk 0.1,0.2,0.3,0.4 > /dev/full 2> /dev/null; rc=$?
[ $rc -eq 2 ] || fail "fk > /dev/full: exit $rc"
"$CCPLAN" plan --out "$WORK/full" > /dev/full 2> /dev/null
[ -e "$WORK/full" ] && fail "stdout error still committed --out"
no_temp "stdout error"

# 5. A run that writes fewer files removes the earlier run's extra ones (no mixing).
"$CCPLAN" plan --out "$WORK/out" --start 1.57,3.145,1.10,3.145 > /dev/null 2>&1; rc=$?
[ $rc -eq 1 ] || fail "invalid start: exit $rc"
[ -e "$WORK/out/trajectory.csv" ] && fail "a stale trajectory.csv was left next to the new summary"
grep -q '"status": "invalid_start"' "$WORK/out/summary.json" || fail "the new summary.json was not written"

# 6. Empty option values are refused, not taken as "not given".
for args in "plan --goal" "plan --goal-xyz" "plan --scene" "plan --out" "check 0,0,0,0 --scene" "ik 1,2,3 --axis"; do
  # shellcheck disable=SC2086
  out=$("$CCPLAN" $args "" 2>&1); rc=$?
  [ $rc -eq 2 ] || fail "$args \"\": exit $rc"
  echo "$out" | grep -q "empty value" || fail "$args \"\": $out"
done

no_temp "end"
[ $failures -eq 0 ] && echo "cli_out_atomic: all cases passed"
exit $((failures > 0))
