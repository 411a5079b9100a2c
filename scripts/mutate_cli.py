#!/usr/bin/env python3
"""Mutation campaign through the command-line tools (docs/RELIABILITY.md).

For each input kind, takes a valid seed file, writes N mutated copies (byte flips, truncations,
insertions, duplicated and deleted spans, chosen by a seeded RNG) and runs the tool that reads
that kind on each. Every run must end with status 0 (the mutation was harmless) or 2 (bad input,
named). Anything else is a finding: 3 (internal error), a signal (crash), or a timeout (hang).
Prints a table kind / runs / 0 / 2 / other / crash / hang and exits 1 if any finding.

Usage: scripts/mutate_cli.py [--per-kind N] [--seed S] [--kinds a,b] [--timeout SEC] [--keep DIR]
Run from the repository root after the build (build/src/avin, build/avin_benchmark).
"""
import argparse
import os
import random
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
AVIN = os.path.join(ROOT, "build", "src", "avin")
BENCH = os.path.join(ROOT, "build", "avin_benchmark")


def mutate(data, rng):
    """One to four random edits of the bytes."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(6)
        if not b:
            b = bytearray(rng.randbytes(rng.randint(1, 16)))
            continue
        i = rng.randrange(len(b))
        if op == 0:
            b[i] ^= 1 << rng.randrange(8)
        elif op == 1:
            b[i] = rng.choice([0, 0xff, 0x7f, 0x80, ord('-'), ord('9'), ord('\n'), ord(':')])
        elif op == 2:
            del b[i:]
        elif op == 3:
            b[i:i] = rng.randbytes(rng.randint(1, 32))
        elif op == 4:
            j = min(len(b), i + rng.randint(1, 64))
            b[i:i] = b[i:j] * rng.randint(1, 8)
        else:
            del b[i:min(len(b), i + rng.randint(1, 64))]
    return bytes(b)


def setup(work):
    """Seed files and the command that reads each kind (the mutated file replaces {f})."""
    def run(*args):
        subprocess.run(args, cwd=work, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    run(AVIN, "generate", "--kind", "grid2d", "--size", "16", "--train", "2", "--val", "1", "--test", "0",
        "--tasks", "2", "--out", "d", "--quiet")
    run(AVIN, "train", "--arch", "VIN", "--size", "16", "--features", "8", "--epochs", "1", "--train",
        "d/grid2d_16_train.avds", "--val", "d/grid2d_16_val.avds", "--out", "t.pt", "--threads", "1")
    with open(os.path.join(work, "m.map"), "w") as f:
        f.write("type octile\nheight 4\nwidth 6\nmap\n......\n.@@...\n...@..\n......\n")
    with open(os.path.join(work, "m.scen"), "w") as f:
        f.write("version 1\n0\tm.map\t6\t4\t0\t0\t5\t3\t6.24264\n0\tm.map\t6\t4\t5\t0\t0\t3\t6.24264\n")
    shutil.copy(os.path.join(ROOT, "maps", "depot.yaml"), os.path.join(work, "depot.yaml"))
    shutil.copy(os.path.join(ROOT, "maps", "depot.pgm"), os.path.join(work, "depot.pgm"))
    shutil.copy(os.path.join(ROOT, "maps", "centauro.yaml"), os.path.join(work, "centauro.yaml"))
    with open(os.path.join(work, "depot.yaml")) as f:
        depot = f.read()
    with open(os.path.join(work, "pgm.yaml"), "w") as f:
        f.write(depot.replace("depot.pgm", "mut.pgm"))
    with open(os.path.join(work, "e.cfg"), "w") as f:
        f.write("[problem]\nname = g\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 1\n"
                "[benchmark]\ntime_limit = 0.5\nmem_limit = 500\nrun_count = 1\n[planner]\nlatticeastar =\n")
    plan = [AVIN, "plan", "--start", "2,2,0", "--goal", "6,4,0"]
    return {
        "map_yaml": ("depot.yaml", plan + ["--map", "{f}"], ".yaml"),
        "pgm": ("depot.pgm", plan + ["--map", "pgm.yaml"], ".pgm"),  # pgm.yaml names mut.pgm
        "movingai_map": ("m.map", [AVIN, "plan", "--mode", "2d", "--start", "0.5,0.5", "--goal", "5.5,3.5",
                                   "--map", "{f}"], ".map"),
        "movingai_scen": ("m.scen", [AVIN, "eval", "--model", "t.pt", "--map", "m.map", "--scen", "{f}",
                                     "--timed", "0"], ".scen"),
        "footprint": ("centauro.yaml", plan + ["--map", "depot.yaml", "--footprint", "{f}"], ".yaml"),
        "dataset": ("d/grid2d_16_train.avds", [AVIN, "show", "{f}"], ".avds"),
        "model": ("t.pt", [AVIN, "eval", "--model", "{f}", "--data", "d/grid2d_16_val.avds", "--timed", "0"], ".pt"),
        "cfg": ("e.cfg", [BENCH, "--no-env-plugins", "--no-db", "-q", "{f}"], ".cfg"),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--per-kind", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--kinds", default="")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--keep", default="", help="copy findings into this folder")
    a = ap.parse_args()
    if a.per_kind < 1 or a.timeout <= 0:
        ap.error("--per-kind and --timeout must be positive")
    for exe in (AVIN, BENCH):
        if not os.access(exe, os.X_OK):
            sys.exit(f"mutate_cli: {exe} not built (run scripts/test.sh or cmake --build build)")
    work = tempfile.mkdtemp(prefix="avin_mutate_")
    try:
        kinds = setup(work)
        chosen = [k for k in kinds if not a.kinds or k in a.kinds.split(",")]
        rng = random.Random(a.seed)
        rows, findings = [], 0
        for kind in chosen:
            seed_file, cmd, ext = kinds[kind]
            with open(os.path.join(work, seed_file), "rb") as f:
                seed = f.read()
            # The unmutated seed must pass, or every mutation would only repeat its error.
            path = os.path.join(work, f"mut{ext}")
            with open(path, "wb") as f:
                f.write(seed)
            good = subprocess.run([c.replace("{f}", path) for c in cmd], cwd=work, capture_output=True, text=True,
                                  timeout=a.timeout)
            if good.returncode != 0:
                sys.exit(f"mutate_cli: the seed of {kind} fails (status {good.returncode}): {good.stderr[-400:]}")
            counts = {"0": 0, "2": 0, "other": 0, "crash": 0, "hang": 0}
            for n in range(a.per_kind):
                path = os.path.join(work, f"mut{ext}")
                with open(path, "wb") as f:
                    f.write(mutate(seed, rng))
                args = [c.replace("{f}", path) for c in cmd]
                try:
                    rc = subprocess.run(args, cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        timeout=a.timeout).returncode
                    key = "0" if rc == 0 else "2" if rc == 2 else "crash" if rc < 0 or rc >= 128 else "other"
                except subprocess.TimeoutExpired:
                    key = "hang"
                counts[key] += 1
                if key in ("other", "crash", "hang"):
                    findings += 1
                    print(f"finding: {kind} #{n}: {key} (rc {rc if key != 'hang' else 'timeout'})", flush=True)
                    if a.keep:
                        os.makedirs(a.keep, exist_ok=True)
                        shutil.copy(path, os.path.join(a.keep, f"{kind}-{n}{ext}"))
            rows.append((kind, a.per_kind, counts))
            print(f"{kind}: done", file=sys.stderr, flush=True)
        print(f"{'kind':<14} {'runs':>6} {'exit 0':>7} {'exit 2':>7} {'other':>6} {'crash':>6} {'hang':>5}")
        for kind, runs, c in rows:
            print(f"{kind:<14} {runs:>6} {c['0']:>7} {c['2']:>7} {c['other']:>6} {c['crash']:>6} {c['hang']:>5}")
        return 1 if findings else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
