#!/usr/bin/env bash
# Measures survfuse side by side with independent peers on the same input, in one run, and
# prints ratios:
#   - decode of the simulated `thesis` feed (1 h, 83 370 records) to JSON lines:
#     survfuse decode vs the CroatiaControl `asterix` CLI (built here from the
#     asterix_decoder source distribution; needs g++ and the expat headers, libexpat1-dev)
#   - typed decode in memory: survfuse (`survfuse bench decode`) vs libasterix (Python)
#   - one step (predict + Joseph-form update) of the 18-state bias-augmented filter
#     (4 trajectory states + 6 bias terms × 2 radars, a 2-D measurement): survfuse
#     (`cargo bench --bench estimate`, criterion) vs filterpy's KalmanFilter of the same size
# Makes its own venv and build folder under ${SURVFUSE_PEERS:-target/peers}; needs network
# access to the package registry the first time.
set -euo pipefail
cd "$(dirname "$0")/.."
root="${SURVFUSE_PEERS:-$PWD/target/peers}"
mkdir -p "$root"
bin="${CARGO_TARGET_DIR:-$PWD/target}/release/survfuse"
echo "== building survfuse (release)"
cargo build --release --quiet
work="$root/work"
mkdir -p "$work"
"$bin" simulate --scenario thesis --out "$work/sim" >/dev/null 2>&1
input="$work/sim/asterix.ast"

venv="$root/venv"
if [ ! -x "$venv/bin/python" ]; then
    echo "== venv $venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q --disable-pip-version-check libasterix==0.36.3 filterpy==1.4.5 numpy
fi
echo "== the CroatiaControl asterix CLI"
scripts/build-asterix-cli.sh "$root/asterix-cli"
cli="$root/asterix-cli/asterix"
ini="$root/asterix-cli/config/asterix.ini"

# best of three wall-clock runs, seconds
best() {
    local b=""
    for _ in 1 2 3; do
        local t0 t1
        t0=$(date +%s.%N)
        "$@" >/dev/null 2>&1
        t1=$(date +%s.%N)
        b=$(python3 -c "import sys; t=float(sys.argv[2])-float(sys.argv[1]); b=sys.argv[3]; print(t if b=='' or t<float(b) else b)" "$t0" "$t1" "$b")
    done
    echo "$b"
}
records=$("$bin" decode "$input" --format summary 2>&1 | awk '/: [0-9]+ records$/ {s += $2} END {print s}')
ours_jsonl=$(best "$bin" decode "$input")
cc_jsonl=$(best "$cli" -d "$ini" -j -f "$input")
cc_records=$("$cli" -d "$ini" -j -f "$input" 2>/dev/null | wc -l)

ours_typed=$("$bin" bench decode 2>/dev/null | awk '/^decode/ {for (i=1;i<=NF;i++) if ($i=="M") {print $(i-1)*1e6; exit}}')
lib_typed=$(cd / && "$venv/bin/python" - "$input" <<'PY'
import sys, time
from asterix.base import Bits, RawDatablock
import asterix.generated as gen
data = open(sys.argv[1], "rb").read()
specs = {21: gen.Cat_021_2_6, 34: gen.Cat_034_1_29, 48: gen.Cat_048_1_31}
t0 = time.perf_counter(); n = 0; pos = 0
while pos < len(data):
    size = int.from_bytes(data[pos + 1:pos + 3], "big")
    db = RawDatablock.parse(Bits.from_bytes(data[pos:pos + size]))[0]
    pos += size
    n += len(specs[db.get_category()].cv_uap.parse(db.get_raw_records()))
print(n / (time.perf_counter() - t0))
PY
)
ours_step=$(cargo bench --quiet --bench estimate -- "18 states" 2>/dev/null | awk '/time:/ {gsub(/\[/,""); print $2, $3; exit}')
py_step=$(cd / && "$venv/bin/python" - <<'PY'
import time, numpy as np
from filterpy.kalman import KalmanFilter
rng = np.random.default_rng(1)
kf = KalmanFilter(dim_x=18, dim_z=2)
kf.F = np.eye(18); kf.F[0, 2] = kf.F[1, 3] = 4.8
kf.Q = np.eye(18) * 1e-3
kf.H = rng.normal(size=(2, 18))
kf.R = np.eye(2) * 40.0 ** 2
kf.P = np.eye(18) * 100.0
z = np.zeros(2)
n = 20000
t0 = time.perf_counter()
for _ in range(n):
    kf.predict(); kf.update(z)
print((time.perf_counter() - t0) / n * 1e6)
PY
)
python3 - "$records" "$cc_records" "$ours_jsonl" "$cc_jsonl" "$ours_typed" "$lib_typed" "$ours_step" "$py_step" <<'PY'
import sys
rec, ccrec, oj, cj, ot, lt, ostep, pstep = sys.argv[1:9]
rec, ccrec, oj, cj, ot, lt, pstep = int(rec), int(ccrec), float(oj), float(cj), float(ot), float(lt), float(pstep)
v, unit = ostep.split()
os_us = float(v) * {"ns": 1e-3, "µs": 1.0, "us": 1.0, "ms": 1e3}[unit]
print(f"input: the simulated thesis feed, {rec} records ({ccrec} lines from the asterix CLI)")
print(f"{'figure':<44} {'survfuse':>14} {'peer':>14} {'ratio':>8}")
print(f"{'decode → JSON lines, wall (asterix CLI)':<44} {oj:>12.3f} s {cj:>12.3f} s {cj/oj:>7.1f}×")
print(f"{'typed decode in memory (libasterix)':<44} {ot/1e6:>10.2f} M/s {lt/1e3:>10.1f} k/s {ot/lt:>7.0f}×")
print(f"{'18-state filter step (filterpy)':<44} {os_us:>11.2f} µs {pstep:>11.1f} µs {pstep/os_us:>7.0f}×")
PY
