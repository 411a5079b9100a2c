#!/usr/bin/env bash
# scripts/success_by_detour.py: a good tasks CSV gives the band table; malformed files give a clear
# error naming the file (and line) and a non-zero exit.
set -u
script="$1"
python=${2:-python3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
header="model,environment,task,start_x,start_y,start_h,goal_x,goal_y,goal_h,expert_actions,optimal_cost,expert_first_action,network_first_action,outcome,steps,cost"
# Task 1: straight diagonal free (detour 0: 3 sqrt(2) rounded down when printed, success); task 2: 4 cells
# away, cost 8 (detour 100 %, fails).
printf '%s\nm.pt,0,0,16,16,0,19,19,0,3,4.2426406871,1,1,success,3,4.2426406871\nm.pt,0,1,16,16,0,16,20,0,8,8,2,6,oscillation,3,3\n' \
  "$header" > "$dir/good.csv"
if ! "$python" "$script" "$dir/good.csv" > "$dir/out" 2>&1; then
  echo "FAIL: good file: $(cat "$dir/out")"; fail=1
else
  grep -q "success 50.0 %" "$dir/out" || { echo "FAIL: good file: overall success: $(cat "$dir/out")"; fail=1; }
  grep -q "< 5 %  *1  *50.0%  *100.0 %" "$dir/out" || { echo "FAIL: good file: band < 5 %: $(cat "$dir/out")"; fail=1; }
  grep -q ">= 50 %  *1  *50.0%  *0.0 %" "$dir/out" || { echo "FAIL: good file: band >= 50 %: $(cat "$dir/out")"; fail=1; }
fi
# The current header (with the collision column) and the one before it both read.
printf '%s,collision\nm.pt,0,0,16,16,0,19,19,0,3,4.2426406871,1,1,success,3,4.2426406871,\nm.pt,0,1,16,16,0,16,20,0,8,8,2,6,collision,3,3,pose\n' \
  "$header" > "$dir/current.csv"
if ! "$python" "$script" "$dir/current.csv" > "$dir/out" 2>&1 || ! grep -q "success 50.0 %" "$dir/out"; then
  echo "FAIL: file with the collision column: $(cat "$dir/out")"; fail=1
fi
expect_error() {  # name, file content, expected message part
  printf '%b' "$2" > "$dir/$1.csv"
  if "$python" "$script" "$dir/$1.csv" > "$dir/out" 2>&1; then
    echo "FAIL: $1: accepted"; fail=1
  elif ! grep -q -- "$3" "$dir/out" || ! grep -q -- "$1.csv" "$dir/out"; then
    echo "FAIL: $1: message '$(cat "$dir/out")' lacks '$3' or the file name"; fail=1
  fi
}
expect_error header "a,b,c\n1,2,3\n" "not a tasks CSV"
expect_error empty "" "not a tasks CSV"
expect_error fields "$header\nm.pt,0,0,16\n" "line 2: 4 fields"
expect_error number "$header\nm.pt,0,0,16,16,0,x,16,0,4,4,0,0,success,4,4\n" "line 2: a coordinate"
expect_error outcome "$header\nm.pt,0,0,16,16,0,20,16,0,4,4,0,0,teleported,4,4\n" "unknown outcome"
expect_error same "$header\nm.pt,0,0,16,16,0,16,16,0,4,4,0,0,success,4,4\n" "start = goal"
expect_error short "$header\nm.pt,0,0,16,16,0,20,16,0,4,2,0,0,success,4,4\n" "not at least the octile"
expect_error norows "$header\n" "no task rows"
expect_error binary '\x89PNG\x00\xff\xfe' "not a tasks CSV"
"$python" "$script" "$dir/missing.csv" > "$dir/out" 2>&1 && { echo "FAIL: missing file accepted"; fail=1; }
grep -q "missing.csv: cannot read" "$dir/out" || { echo "FAIL: missing file: message '$(cat "$dir/out")'"; fail=1; }
[ $fail -eq 0 ] && echo "success_by_detour.py: all checks passed"
exit $fail
