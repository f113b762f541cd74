#!/usr/bin/env bash
# Side-by-side dam break: PySPH 1.0b2 (dam_break_2d, --scheme wcsph, OpenMP) and sphflume,
# same geometry (1 m x 2 m column, 4 m tank), same dx, same c0 = 10 sqrt(2 g H), same end time,
# on 1 and 2 threads, back to back. Prints wall times, steps and the front error of each
# against Martin & Moyce after a best time shift.
#
# usage: benches/peers/compare_dam_break.sh DX TF PYTHON [ANALYSIS_PYTHON]
#   PYTHON: a python with pysph 1.0b2 built with OpenMP and *without* h5py (PySPH 1.0b2's HDF5
#   writer segfaults with current h5py; without it, it writes .npz). ANALYSIS_PYTHON: numpy +
#   h5py, to read sphflume's particles.h5 (default: PYTHON).
set -euo pipefail
DX=${1:-0.01}
TF=${2:-0.2}
PY=${3:-python3}
APY=${4:-$PY}
shift $(( $# < 4 ? $# : 4 ))
HERE=$(cd "$(dirname "$0")" && pwd)
TOP=$(cd "$HERE/../.." && pwd)
WORK=$(mktemp -d)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WORK"' EXIT; echo "work dir: $WORK"
EX=$("$PY" -c 'import pysph.examples.dam_break_2d as m; print(m.__file__)')
# The example takes h, m (and the scheme's initial h0, which sizes its NNPS cells) from its
# module-level dx = 0.03 whatever --dx says: set that constant to DX. (Patching only the
# particles' h and m leaves h0 at 0.039 and the run blows up after ~100 steps at dx = 0.01.)
sed -e "s/^dx = 0.03$/dx = $DX/" "$EX" > "$WORK/dam_break_2d.py"
grep -q "^dx = $DX$" "$WORK/dam_break_2d.py" || { echo "patch failed" >&2; exit 1; }
C0=$("$PY" -c 'import math; print(10*math.sqrt(2*9.81*2.0))')
# Output every ~0.01 s for the front (PySPH's dt = 0.125 h / c0).
PFREQ=$("$PY" -c "print(max(1, round(0.01/(0.125*1.3*$DX/$C0))))")
echo "dx=$DX tf=$TF c0=$C0 pfreq=$PFREQ"
cargo build --release --quiet --manifest-path "$TOP/Cargo.toml"
BIN="$TOP/target/release/sphflume"
# The dam break's own scene (without one, `run` runs the embedded flume quick start).
SCENE="$TOP/pipelines/dam_break.toml"
for T in 2 1; do
  cd "$WORK"
  S=$(date +%s.%N)
  OMP_NUM_THREADS=$T "$PY" dam_break_2d.py --scheme wcsph --dx "$DX" --tf "$TF" --openmp \
      --pfreq "$PFREQ" -d "$WORK/pysph_out_$T" > "$WORK/pysph_$T.log" 2>&1 || echo "pysph exit $?"
  E=$(date +%s.%N)
  echo "pysph threads=$T wall=$(echo "$E - $S" | bc) s"
  S=$(date +%s.%N)
  "$BIN" -q --threads "$T" run "$SCENE" --out "$WORK/sph_$T" --set fluid.spacing="$DX" --set fluid.sound_speed=62.65 \
      --set time.end="$TF" --set output.hdf5=false --set output.vtk=false \
      --set output.diagnostics_every_step=true "$@" 2> "$WORK/sph_$T.log" || echo "sphflume exit $?"
  E=$(date +%s.%N)
  echo "sphflume threads=$T wall=$(echo "$E - $S" | bc) s steps=$(tail -n 1 "$WORK/sph_$T/diagnostics.csv" | cut -d, -f3)"
done
for T in 2 1; do
  echo "pysph threads=$T: $(grep -E 'Run took' "$WORK/pysph_out_$T/dam_break_2d.log" | tail -1 | sed 's/.*|//'), last output: $(grep -E 'Writing output' "$WORK/pysph_out_$T/dam_break_2d.log" | tail -1 | sed 's/.*Writing output at //')"
done
# Fronts: PySPH from its output files, sphflume from a separate (untimed) run with HDF5 frames
# every 0.01 s; sphflume runs are deterministic, so the front is that of the timed run.
"$BIN" -q run "$SCENE" --out "$WORK/sph_front" --set fluid.spacing="$DX" --set fluid.sound_speed=62.65 \
    --set time.end="$TF" --set output.vtk=false --set output.interval=0.01 "$@" 2> /dev/null
REF="$TOP/verification/dam_break/reference/martin_moyce_1952_table2_front_n2eq2_a2.25in.csv"
"$PY" "$HERE/front_error.py" pysph "$WORK/pysph_out_2" "$REF" "$DX"
"$APY" "$HERE/front_error.py" sphflume "$WORK/sph_front/particles.h5" "$REF" "$DX"
