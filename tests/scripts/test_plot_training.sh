#!/usr/bin/env bash
# scripts/plot_training.py: a good history gives a PNG; malformed histories give a clear error,
# a non-zero exit and no output file.
set -u
script="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail=0
header="epoch,cpu_seconds,wall_seconds,learning_rate,loss,train_accuracy,val_success,val_accuracy,val_path_difference"
printf '%s\n1,10.0,12.0,0.001,1.5,0.4,,,\n2,20.0,24.0,0.0009,1.2,0.5,0.3,0.5,0.04\n' "$header" > "$dir/good.pt.history.csv"
if ! /usr/bin/python3 "$script" "$dir/good.pt" --out "$dir/good.png" > "$dir/out" 2>&1; then
  echo "FAIL: good history: $(cat "$dir/out")"; fail=1
elif [ "$(head -c 4 "$dir/good.png" | od -An -c | tr -d ' ')" != "211PNG" ]; then
  echo "FAIL: good history: $dir/good.png is not a PNG"; fail=1
fi
expect_error() {  # name, file content, expected message part
  printf '%b' "$2" > "$dir/$1.history.csv"
  if /usr/bin/python3 "$script" "$dir/$1.history.csv" --out "$dir/$1.png" > "$dir/out" 2>&1; then
    echo "FAIL: $1: accepted"; fail=1
  elif ! grep -q -- "$3" "$dir/out"; then
    echo "FAIL: $1: message '$(cat "$dir/out")' lacks '$3'"; fail=1
  fi
  if [ -e "$dir/$1.png" ]; then echo "FAIL: $1: wrote an output file"; fail=1; fi
}
expect_error header "a,b,c\n1,2,3\n" "not a training history"
expect_error empty "" "not a training history"
expect_error fields "$header\n1,10.0,12.0\n" "line 2: 3 fields"
expect_error number "$header\n1,ten,12.0,0.001,1.5,0.4,,,\n" "line 2: a field is not a number"
expect_error norows "$header\n" "no rows"
expect_error binary '\x89PNG\x00\x01\x02' "not a training history"
/usr/bin/python3 "$script" "$dir/missing.pt" --out "$dir/m.png" > "$dir/out" 2>&1 && { echo "FAIL: missing file accepted"; fail=1; }
grep -q "missing.pt.history.csv" "$dir/out" || { echo "FAIL: missing file: message '$(cat "$dir/out")'"; fail=1; }
[ $fail -eq 0 ] && echo "plot_training.py: all checks passed"
exit $fail
