#!/usr/bin/env bash
# Builds the Cortex-M7 replay (build-cortex-m7) and the host tools (build-port), replays a tick
# record in QEMU (mps2-an500, -icount shift=0) and compares its outputs with the record's, bit
# for bit. Leaves OUTPUTS (a kOutputs stream), OUTPUTS.stats.json and OUTPUTS.compare.json.
#
#   port/cortex-m7/build_and_run.sh RECORD.flrc OUTPUTS.flrc [--report DIR] [--no-build] [--timeout S]
#
# --report DIR also writes DIR/footprint.json (port_report.py). Exit status: the replay's (0 the
# outputs are bit-equal to the record's, 1 they differ, 2 the record or outputs failed, 3 a
# fault on the target), or 4 for a build or QEMU failure.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
m7_build="$root/build-cortex-m7"
host_build="$root/build-port"
report_dir="" build=1 timeout_s=600

[[ $# -ge 2 ]] || { sed -n '2,12p' "$0"; exit 4; }
record="$(realpath "$1")" outputs="$(realpath -m "$2")"
shift 2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --report) report_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 4 ;;
  esac
done
[[ -f "$record" ]] || { echo "no record: $record" >&2; exit 4; }
# Semihosting's command line is split at spaces.
[[ "$record$outputs" != *" "* ]] || { echo "paths with spaces cannot pass through semihosting" >&2; exit 4; }
mkdir -p "$(dirname "$outputs")"

if [[ $build -eq 1 ]]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # Not through ccache: a cache hit restores the object but not GCC's .ci call graph, and the
  # footprint's static stack bound reads the .ci files (an empty launcher clears a cached one).
  cmake -S "$here" -B "$m7_build" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/toolchain-cortex-m7.cmake" \
    -DCMAKE_CXX_COMPILER_LAUNCHER= >/dev/null || exit 4
  cmake --build "$m7_build" --target replay -j2 || exit 4
  cmake -S "$here/host_tools" -B "$host_build" "${launcher[@]}" >/dev/null || exit 4
  cmake --build "$host_build" -j2 || exit 4
fi

echo "== QEMU mps2-an500 (Cortex-M7), -icount shift=0: $record"
set +e
timeout "$timeout_s" qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nographic -monitor none -serial none \
  -icount shift=0 \
  -semihosting-config "enable=on,target=native,arg=replay,arg=$record,arg=$outputs" \
  -kernel "$m7_build/replay.elf" 2>&1  # QEMU writes the semihosting console to its stderr
status=$?
set -e
[[ $status -le 3 ]] || { echo "QEMU failed or timed out (status $status)" >&2; exit 4; }

if [[ -x "$host_build/compare_outputs" && -f "$outputs" ]]; then
  echo "== host record vs Cortex-M7 outputs"
  "$host_build/compare_outputs" "$record" "$outputs" --json "$outputs.compare.json" || true
fi
if [[ -n "$report_dir" ]]; then
  compare_arg=()
  [[ -f "$outputs.compare.json" ]] && compare_arg=(--compare "$outputs.compare.json")
  /usr/bin/python3 "$here/port_report.py" --elf "$m7_build/replay.elf" --build-dir "$m7_build" \
    --stats "$outputs.stats.json" "${compare_arg[@]}" --out "$report_dir" || exit 4
fi
exit "$status"
