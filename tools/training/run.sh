#!/usr/bin/env bash
# Dome's training run, end to end (docs/training.md):
#   1. dome dataset        objects, views, ground truth, encoder images
#   2. train.py            lenet-15/12/3/4-relu and psn-196-relu (when its data exists)
#   3. dome pipeline-eval  precision and detections/s of the two-stage pipelines
#   4. evaluate.py         PR curves, recall at 90/99 % precision, plots, summary
#
#   tools/training/run.sh [SIZE] [--gripper NAME] [--out DIR] [--threads N] [--epochs N]
#     SIZE     tiny | small | default | large   (default: default; docs/training.md has times)
#     --gripper gpd-default (default) | robotiq-2f85
#     --out    run folder (default runs/SIZE-GRIPPER)
#     --threads N   generator / trainer threads (default 2)
#     --epochs N    maximum epochs (default by size: 3, 8, 8, 25; early stopping may end sooner)
# Finished stages are kept: rerunning resumes (dataset chunks and trained
# weights already present are skipped; delete the run folder to start over).
# Environment: DOME (the dome program, default build/dome), PYTHON (/usr/bin/python3).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
DOME="${DOME:-$ROOT/build/dome}"
PYTHON="${PYTHON:-/usr/bin/python3}"

SIZE=default
if [[ $# -gt 0 && "$1" != --* ]]; then SIZE="$1"; shift; fi
GRIPPER=gpd-default OUT="" THREADS=2 EPOCHS=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --gripper) GRIPPER="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --threads) THREADS="$2"; shift 2 ;;
    --epochs) EPOCHS="$2"; shift 2 ;;
    -h|--help) sed -n 2,18p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
case "$SIZE" in
  tiny) E=3 SCENES=4 ;; small) E=8 SCENES=10 ;; default) E=8 SCENES=30 ;; large) E=25 SCENES=60 ;;
  *) echo "run.sh: SIZE must be tiny, small, default or large" >&2; exit 1 ;;
esac
EPOCHS="${EPOCHS:-$E}"
OUT="${OUT:-$ROOT/runs/$SIZE-$GRIPPER}"
[[ -x "$DOME" ]] || { echo "run.sh: $DOME not found (build first, or set DOME)" >&2; exit 1; }
mkdir -p "$OUT/weights" "$OUT/reports" "$OUT/eval" "$OUT/logs"
TIMES="$OUT/timings.txt"
stage() {  # name command...: runs and records the wall time
  local name="$1"; shift
  local t0; t0=$(date +%s%N)
  "$@"
  local ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  printf '%s %d.%03d s\n' "$name" $((ms / 1000)) $((ms % 1000)) | tee -a "$TIMES"
}
echo "run.sh: size $SIZE, gripper $GRIPPER, $THREADS threads, up to $EPOCHS epochs -> $OUT"

stage dataset "$DOME" dataset --out "$OUT/data" --size "$SIZE" --gripper "$GRIPPER" --threads "$THREADS"

for m in lenet-15 lenet-12 lenet-3 lenet-4 psn-196; do
  [[ -f "$OUT/data/$m/manifest.json" ]] || continue
  w="$OUT/weights/$m-relu.dwt"
  if [[ -f "$w" ]]; then echo "run.sh: $w exists, skipped"; continue; fi
  stage "train-$m-relu" "$PYTHON" "$HERE/train.py" --data "$OUT/data/$m" --model "$m-relu" --out "$w" \
    --epochs "$EPOCHS" --patience 2 --threads "$THREADS" --report "$OUT/reports/$m-relu.json" 2>&1 | tee "$OUT/logs/train-$m-relu.log"
done

PIPES=""
for split in test_instances test_family; do
  j="$OUT/eval/pipelines-$split.json"
  stage "pipeline-eval-$split" "$DOME" pipeline-eval --weights-dir "$OUT/weights" --split "$split" \
    --scenes "$SCENES" --gripper "$GRIPPER" --json "$j"
  PIPES="$PIPES${PIPES:+,}$j"
done
stage evaluate "$PYTHON" "$HERE/evaluate.py" --run "$OUT" --out "$OUT/eval" --pipelines "$PIPES" --threads "$THREADS"
cat "$OUT/eval/summary.md"
echo "run.sh: done; stage times in $TIMES"
