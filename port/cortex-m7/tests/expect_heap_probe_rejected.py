#!/usr/bin/env python3
"""Builds the heap probe (tests/heap_probe.cpp, which calls malloc) and passes only if the build
fails BECAUSE the no-heap check rejected it, and left no ELF behind."""
import argparse
import os
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--elf", required=True)
    args = parser.parse_args()
    run = subprocess.run(["cmake", "--build", args.build_dir, "--target", "heap_probe"],
                         capture_output=True, text=True)
    output = run.stdout + run.stderr
    if run.returncode == 0:
        print("FAIL: the heap probe built: the no-heap check did not reject malloc")
        return 1
    if "check_no_heap: heap symbol" not in output or "malloc" not in output:
        print("FAIL: the build failed, but not by the no-heap check:\n" + output[-3000:])
        return 1
    if os.path.exists(args.elf):
        print(f"FAIL: {args.elf} was left behind")
        return 1
    print("\n".join(line for line in output.splitlines() if "check_no_heap" in line))
    print("PASS: the no-heap check rejected the probe and removed its ELF")
    return 0


if __name__ == "__main__":
    sys.exit(main())
