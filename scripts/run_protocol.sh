#!/usr/bin/env bash
# Runs the paper's two experiments in the simulator and analyses them:
#
#   scripts/run_protocol.sh [--quick] [OUT_DIR] [-- EXTRA cbmpc_protocol OPTIONS]
#
#   OUT_DIR   default results/protocol (gitignored); gets subjects.csv, trials.csv, timing.csv,
#             collisions.csv, timeseries/, the figures and report.md
#   --quick   the small fixture: 2 subjects, obstacle task only (16 trials, a few seconds)
#   after --   passed to cbmpc_protocol, e.g. -- --seed 7 --jobs 1
#
# The full protocol is 12 subjects x 2 controllers x 8 trials = 192 trials; about 4 minutes on
# 2 cores. The binary is ${IWANDER_BUILD_DIR:-<repo>/build}/cbmpc_protocol; only when it is
# missing is scripts/build.sh run (which builds into <repo>/build). The analysis runs under
# /usr/bin/python3 (numpy, scipy, pandas, statsmodels, matplotlib from Debian).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${IWANDER_BUILD_DIR:-$root/build}"
quick=()
out_dir=""
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=(--quick) ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}"; exit 0 ;;
    -*) echo "run_protocol.sh: unknown option $1" >&2; exit 2 ;;
    *) if [ -n "$out_dir" ]; then echo "run_protocol.sh: one OUT_DIR only" >&2; exit 2; fi
       out_dir="$1" ;;
  esac
  shift
done
out_dir="${out_dir:-$root/results/protocol}"

tool="$build_dir/cbmpc_protocol"
if [ ! -x "$tool" ]; then
  echo "run_protocol.sh: $tool missing, running scripts/build.sh"
  "$root/scripts/build.sh"
fi
if [ ! -x "$tool" ]; then
  echo "run_protocol.sh: still no $tool (scripts/build.sh builds into $root/build;" \
       "set IWANDER_BUILD_DIR to the build directory that has it)" >&2
  exit 1
fi

mkdir -p "$out_dir"
started=$(date +%s)
"$tool" "${quick[@]}" --out "$out_dir" "${extra[@]}"
/usr/bin/python3 "$root/scripts/analyze_protocol.py" "$out_dir"
echo "run_protocol.sh: done in $(( $(date +%s) - started )) s; report: $out_dir/report.md"
