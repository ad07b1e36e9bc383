#!/usr/bin/env bash
# ctest port_replay_bit_equal: a synthetic record from the host tools (build-port), replayed on
# the Cortex-M7 in QEMU, must give the host's outputs bit for bit on every tick.
#   replay_bit_equal.sh HOST_TOOLS_DIR REPLAY_ELF WORK_DIR
set -euo pipefail
tools="$1" elf="$2" work="$3"
for t in make_record compare_outputs; do
  [[ -x "$tools/$t" ]] || { echo "missing $tools/$t: build port/cortex-m7/host_tools first"; exit 1; }
done
mkdir -p "$work"
"$tools/make_record" "$work/record.flrc" --ticks 2000
set +e
timeout 300 qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nographic -monitor none -serial none -icount shift=0 \
  -semihosting-config "enable=on,target=native,arg=replay,arg=$work/record.flrc,arg=$work/outputs.flrc" \
  -kernel "$elf" 2>&1
status=$?
set -e
[[ $status -eq 0 ]] || { echo "FAIL: the replay exited with $status"; exit 1; }
"$tools/compare_outputs" "$work/record.flrc" "$work/outputs.flrc"
