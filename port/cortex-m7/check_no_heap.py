#!/usr/bin/env python3
"""Fails when a Cortex-M7 ELF defines or references any heap allocator.

The port's rule (port/cortex-m7/README.md): no heap at all. The symbol table of the linked ELF
(arm-none-eabi-nm) must hold none of malloc, free, realloc, calloc, memalign and their newlib
reentrant forms (_malloc_r, ...), _sbrk / _sbrk_r / end-of-heap markers, nor any operator
new / delete (mangled _Znw*, _Zna*, _Zdl*, _Zda*). Exit 0 clean, 1 heap symbols found (with
--delete-on-failure the ELF is removed, so a failed build leaves nothing to run), 2 nm failed.
"""
import argparse
import os
import re
import subprocess
import sys

FORBIDDEN = re.compile(
    r"^(_?_?(malloc|free|realloc|calloc|memalign|aligned_alloc|posix_memalign|valloc|pvalloc|"
    r"reallocf|malloc_usable_size|mallinfo|mallopt|malloc_trim|cfree)(_r)?"
    r"|_sbrk(_r)?|sbrk|__malloc_.*|_malloc_.*|__sbrk_heap_end|_Zn[wa].*|_Zd[la].*)$")


def heap_symbols(nm, elf):
    out = subprocess.run([nm, "--format=posix", elf], check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        fields = line.split()
        if len(fields) >= 2 and FORBIDDEN.match(fields[0]):
            found.append((fields[0], fields[1]))
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("elf")
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--delete-on-failure", action="store_true")
    args = parser.parse_args()
    try:
        found = heap_symbols(args.nm, args.elf)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"check_no_heap: cannot read {args.elf}: {e}", file=sys.stderr)
        return 2
    if not found:
        print(f"check_no_heap: {os.path.basename(args.elf)}: no heap symbols")
        return 0
    for name, kind in found:
        what = "references" if kind in ("U", "w") else "defines"
        print(f"check_no_heap: heap symbol: {os.path.basename(args.elf)} {what} {name} ({kind})", file=sys.stderr)
    if args.delete_on_failure:
        os.remove(args.elf)
        print(f"check_no_heap: removed {args.elf}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
