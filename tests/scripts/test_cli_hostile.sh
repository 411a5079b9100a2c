#!/usr/bin/env bash
# Hostile-input reproducers for the command-line tools (issue "Hostile inputs"): each one must end
# with exit status 2 and a message that names the input, within a few seconds (no hang, no crash, no
# "internal error"). The binary reproducers are built here by python3 (standard library only).
# Usage: test_cli_hostile.sh AVIN AVIN_BENCHMARK REPO_ROOT PYTHON3
set -uo pipefail
AVIN=$1 BENCH=$2 ROOT=$3 PY=$4
W=$(mktemp -d /tmp/avin_cli_hostile.XXXXXX)
trap 'rm -rf "$W"' EXIT
cd "$W"
failures=0

# expect2 NAME NEEDLE CMD...: status 2, NEEDLE in the output, done within 60 s.
expect2() {
  local name=$1 needle=$2; shift 2
  timeout 60 "$@" > out.txt 2>&1
  local rc=$?
  if [ "$rc" -ne 2 ] || ! grep -qF -- "$needle" out.txt; then
    echo "FAIL $name: status $rc (want 2), output lacks '$needle':"; tail -c 600 out.txt; echo
    failures=$((failures + 1))
  else
    echo "ok   $name"
  fi
}
# refuse NEEDLE: the last output must not contain NEEDLE (a secret of the input file).
refuse() {
  if grep -qF -- "$1" out.txt; then echo "FAIL: the message quotes the input file ('$1')"; failures=$((failures + 1)); fi
}

mkfifo fifo fifo.yaml; mkdir adir adir.pgm; ln -s loop loop
"$AVIN" generate --kind grid2d --size 16 --train 3 --val 2 --test 0 --tasks 2 --out d --quiet > /dev/null
DATA=d/grid2d_16_train.avds
MODEL=$ROOT/models/vin_grid2d_32.pt

"$PY" - "$MODEL" <<'PYEOF'
import struct, sys, zipfile, zlib
# A PNG whose IDAT holds a zlib block of the reserved type 3 (stb fails without a reason).
def chunk(kind, data):
    return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
ihdr = struct.pack('>IIBBBBB', 8, 8, 8, 0, 0, 0, 0)
open('type3.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', b'\x78\x01\x07\0\0\0\0') + chunk(b'IEND', b''))
open('type3.yaml', 'w').write('image: type3.png\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n')
# A model with one tensor record emptied (the zip stays valid), and one with a flipped code byte.
src = zipfile.ZipFile(sys.argv[1])
def rewrite(out, change):
    with zipfile.ZipFile(out, 'w', zipfile.ZIP_STORED) as z:
        for info in src.infolist():
            z.writestr(info.filename, change(info.filename, src.read(info.filename)))
rewrite('emptied.pt', lambda n, b: b'' if n.endswith('/data/2') else b)
raw = bytearray(open(sys.argv[1], 'rb').read())
code = bytearray(raw); at = code.find(b'def '); code[at + 1] ^= 0x01  # one changed byte in the TorchScript code
open('code.pt', 'wb').write(bytes(code))
raw[len(raw) // 2] ^= 0x5a
open('flipped.pt', 'wb').write(bytes(raw))
# A secret where a map image belongs, and a 4000 x 4000 map at 0.2 m for SE(2).
open('shadow', 'w').write('root:$6$SECRETHASH:19000:0:99999:7:::\n')
open('shadow.yaml', 'w').write('image: shadow\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n')
open('huge.pgm', 'wb').write(b'P5 4000 4000 255\n' + b'\xfe' * (4000 * 4000))
open('huge.yaml', 'w').write('image: huge.pgm\nresolution: 0.2\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n')
# Footprints of the wrong YAML shape.
open('listkey.yaml', 'w').write('[a, b]: 1\nwheels:\n  - {x: 0.4, y: 0.4, length: 0.1, width: 0.1}\n')
open('listname.yaml', 'w').write('name: [a]\nwheels:\n  - {x: 0.4, y: 0.4, length: 0.1, width: 0.1}\n')
PYEOF

# --- maps, footprints, numbers (avin plan) ---
PLAN=(plan --start 1,1 --goal 3,3 --mode 2d)
expect2 png-zlib-type3     "type3.png"       "$AVIN" "${PLAN[@]}" --map type3.yaml
expect2 map-secret         "shadow"          "$AVIN" "${PLAN[@]}" --map shadow.yaml; refuse SECRET
expect2 map-fifo           "not a regular"   "$AVIN" "${PLAN[@]}" --map fifo.yaml
expect2 map-dir            "not a regular"   "$AVIN" "${PLAN[@]}" --map adir.pgm
expect2 se2-4000           "lattice states"  "$AVIN" plan --start 1,1,0 --goal 3,3,0 --map huge.yaml
expect2 footprint-listkey  "listkey.yaml"    "$AVIN" plan --start 1,1,0 --goal 3,3,0 --map "$ROOT/maps/depot.yaml" --footprint listkey.yaml
expect2 footprint-listname "listname.yaml"   "$AVIN" plan --start 1,1,0 --goal 3,3,0 --map "$ROOT/maps/depot.yaml" --footprint listname.yaml
expect2 footprint-dir      "adir"            "$AVIN" plan --start 1,1,0 --goal 3,3,0 --map "$ROOT/maps/depot.yaml" --footprint adir
expect2 footprint-fifo     "fifo"            "$AVIN" plan --start 1,1,0 --goal 3,3,0 --map "$ROOT/maps/depot.yaml" --footprint fifo
expect2 resolution-nan     "--resolution"    "$AVIN" "${PLAN[@]}" --map "$ROOT/maps/depot.yaml" --resolution nan
expect2 resolution-neg     "--resolution"    "$AVIN" "${PLAN[@]}" --map "$ROOT/maps/depot.yaml" --resolution -1
expect2 resolution-huge    "--resolution"    "$AVIN" "${PLAN[@]}" --map "$ROOT/maps/depot.yaml" --resolution 1e9
expect2 parse-error        "--size"          "$AVIN" generate --size abc

# --- datasets and generation ---
expect2 dataset-fifo       "fifo"            "$AVIN" show fifo
expect2 dataset-devzero    "/dev/zero"       "$AVIN" show /dev/zero
expect2 dataset-dir        "adir"            "$AVIN" show adir
expect2 generate-huge      "MiB"             "$AVIN" generate --kind grid2d --size 1024 --train 100000 --val 0 --test 0 --out g
expect2 generate-overwrite "--force"         "$AVIN" generate --kind grid2d --size 16 --train 3 --val 2 --test 0 --out d --quiet
expect2 generate-badout    "--out"           "$AVIN" generate --kind grid2d --size 16 --train 1 --val 0 --test 0 --out fifo/x

# --- models and checkpoints ---
EVAL=(eval --data "$DATA")
expect2 model-emptied      "emptied.pt"      "$AVIN" "${EVAL[@]}" --model emptied.pt
expect2 model-code         "code.pt"         "$AVIN" "${EVAL[@]}" --model code.pt
expect2 model-flipped      "flipped.pt"      "$AVIN" "${EVAL[@]}" --model flipped.pt
expect2 model-fifo         "fifo"            "$AVIN" "${EVAL[@]}" --model fifo
expect2 model-loop         "loop"            "$AVIN" "${EVAL[@]}" --model loop
expect2 model-dir          "adir"            "$AVIN" "${EVAL[@]}" --model adir
TRAIN=(train --arch VIN --size 16 --features 8 --val d/grid2d_16_val.avds --out t.pt --threads 1)
"$AVIN" "${TRAIN[@]}" --epochs 1 --train "$DATA" > /dev/null 2>&1
expect2 resume-other-data  "other training data" "$AVIN" "${TRAIN[@]}" --epochs 2 --train d/grid2d_16_val.avds
expect2 checkpoint-loop    "loop"            "$AVIN" "${TRAIN[@]}" --epochs 1 --train "$DATA" --checkpoint loop

# --- the 2D move rule of avin eval ---
expect2 eval-cross-world   "corner cutting"  "$AVIN" eval --model "$ROOT/models/avin2d_grid2d_32_f64_cc.pt" --data "$DATA"
printf 'type octile\nheight 2\nwidth 4\nmap\n.@..\n@...\n' > m.map
printf 'version 1\n0\tm.map\t4\t2\t0\t0\t1\t1\t1.41421356\n0\tm.map\t4\t2\t2\t0\t3\t1\t1.41421356\n' > m.scen
if timeout 60 "$AVIN" eval --model t.pt --map m.map --scen m.scen --timed 0 > out.txt 2>&1 &&
   grep -qF "1 tasks (without corner cutting, from the models' cards); dropped 1 unreachable" out.txt; then
  echo "ok   eval-movingai-rule-from-card"
else
  echo "FAIL eval-movingai-rule-from-card:"; tail -c 600 out.txt; echo; failures=$((failures + 1))
fi

# --- avin_benchmark ---
cfg() {  # cfg FILE PLANNER-LINES...
  local f=$1; shift
  printf '[problem]\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 1\n[benchmark]\ntime_limit = 1\nmem_limit = 1000\nrun_count = 1\n' > "$f"
  printf '[planner]\n' >> "$f"; printf '%s\n' "$@" >> "$f"
}
cfg bad_model.cfg "avinguided.model = emptied.pt"
cfg bad_name.cfg "latticeastar =" $'latticeastar.name = A\xff'
expect2 cfg-fifo           "not a regular"   "$BENCH" --no-env-plugins fifo
expect2 cfg-corrupt-model  "line 10"         "$BENCH" --no-env-plugins --no-db bad_model.cfg
expect2 cfg-name-not-utf8  "UTF-8"           "$BENCH" --no-env-plugins --no-db bad_name.cfg

if [ "$failures" -ne 0 ]; then echo "$failures reproducer(s) failed"; exit 1; fi
echo "all reproducers exit 2 naming their input"
