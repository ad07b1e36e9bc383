#!/usr/bin/env python3
"""Footprint of the Cortex-M7 port: writes footprint.json and prints a table.

  port_report.py --elf build-cortex-m7/replay.elf --build-dir build-cortex-m7
                 [--stats OUTPUTS.stats.json] [--compare compare.json] --out DIR

flash_bytes: everything the image keeps in the code region (vector table, .text, .rodata,
.ARM.exidx/.extab, .init_array and the load image of .data); ram_bytes: .data + .bss; heap_bytes:
0, verified (check_no_heap.py: no allocator defined or referenced). stack_bytes: the static
worst case of VesselExecutive::step, the largest sum of frames along any call chain from it:
frames and edges from GCC's -fcallgraph-info=su (.ci files, the port's and the shared sources'),
and for library functions without them (newlib's libm and string functions, libgcc) from the
ELF's disassembly (push / vpush / sub sp prologues and bl / b.w calls). instructions_per_step:
from a QEMU run's statistics (the replay's OUTPUTS.stats.json): QEMU is not cycle-exact;
instructions counted with -icount, not cycles. Python standard library only.
"""
import argparse
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_no_heap  # noqa: E402

FLASH_SECTIONS = (".isr_vector", ".text", ".rodata", ".ARM.exidx", ".ARM.extab", ".init_array", ".data")
RAM_SECTIONS = (".data", ".bss")
STEP_LABEL = "VesselExecutive::step("
QEMU_NOTE = "QEMU is not cycle-exact; instructions counted with -icount, not cycles"


def sections(size_tool, elf):
    out = subprocess.run([size_tool, "-A", elf], check=True, capture_output=True, text=True).stdout
    result = {}
    for line in out.splitlines():
        fields = line.split()
        if len(fields) == 3 and fields[0].startswith(".") and fields[1].isdigit():
            result[fields[0]] = int(fields[1])
    return result


NODE = re.compile(r'^node: \{ title: "([^"]+)" label: "([^"]*)"(.*)\}\s*$')
EDGE = re.compile(r'^edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
FRAME = re.compile(r"\\n(\d+) bytes \((static|dynamic|dynamic,bounded)\)")


def read_callgraph(build_dir):
    """Frames (title -> (bytes, kind)), labels, and edges (title -> set of callees) from .ci files."""
    frames, labels, edges = {}, {}, {}
    for root, _, files in os.walk(build_dir):
        for name in files:
            if not name.endswith(".ci"):
                continue
            with open(os.path.join(root, name), encoding="utf-8", errors="replace") as f:
                for line in f:
                    m = NODE.match(line)
                    if m:
                        title, label = m.group(1), m.group(2)
                        labels.setdefault(title, label.split("\\n")[0])
                        fm = FRAME.search(label)
                        if fm:
                            old = frames.get(title, (0, "static"))
                            frames[title] = (max(old[0], int(fm.group(1))), fm.group(2))
                        continue
                    m = EDGE.match(line)
                    if m:
                        edges.setdefault(m.group(1), set()).add(m.group(2))
    return frames, labels, edges


FUNC = re.compile(r"^[0-9a-f]+ <([^>]+)>:$")
PUSH = re.compile(r"\b(push|stmdb)(?:\.w)?\s+(?:sp!,\s*)?\{([^}]*)\}")
VPUSH = re.compile(r"\bvpush\s+\{([^}]*)\}")
SUBSP = re.compile(r"\bsub(?:\.w|w)?\s+sp,\s*(?:sp,\s*)?#(\d+)")
CALL = re.compile(r"\b(?:bl|b\.w|b)\s+[0-9a-f]+ <([^>+]+)>")


def register_count(text, double=False):
    count = 0
    for part in text.split(","):
        part = part.strip()
        m = re.match(r"([rsd])(\d+)-[rsd](\d+)", part)
        count += int(m.group(3)) - int(m.group(2)) + 1 if m else (1 if part else 0)
    return count * (8 if double and "d" in text else 4)


def disassembly_frames(objdump, elf):
    """Prologue stack use and direct calls of every function in the ELF (for library code)."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True, capture_output=True,
                         text=True).stdout
    frames, calls, current = {}, {}, None
    for line in out.splitlines():
        m = FUNC.match(line.strip())
        if m:
            current = m.group(1)
            frames[current], calls[current] = 0, set()
            continue
        if current is None:
            continue
        for regex, double in ((PUSH, False), (VPUSH, True)):
            pm = regex.search(line)
            if pm:
                frames[current] += register_count(pm.groups()[-1], double)
        sm = SUBSP.search(line)
        if sm:
            frames[current] += int(sm.group(1))
        cm = CALL.search(line)
        if cm and cm.group(1) != current:
            calls[current].add(cm.group(1))
    return frames, calls


def worst_stack(root, frames, edges, asm_frames, asm_calls):
    """The deepest chain from root: (bytes, chain, notes)."""
    notes, memo, active = set(), {}, set()

    def frame_of(f):
        if f not in frames:  # a complete-object constructor or destructor is an alias of the base one
            alias = re.sub(r"([CD])1(E[v]?)", r"\g<1>2\2", f, count=1)
            f = alias if alias in frames else f
        if f in frames:
            if frames[f][1] != "static":
                notes.add(f"{f}: {frames[f][1]} stack")
            return frames[f][0], edges.get(f, set())
        name = f.replace("__builtin_", "").split(":")[-1]
        if name in asm_frames:
            return asm_frames[name], asm_calls.get(name, set())
        notes.add(f"{f}: no stack information (counted as 0)")
        return 0, set()

    def visit(f):
        if f in memo:
            return memo[f]
        if f in active:
            notes.add(f"recursion through {f}: the bound does not hold")
            return 0, [f]
        active.add(f)
        own, callees = frame_of(f)
        best = (0, [])
        for c in sorted(callees):
            depth = visit(c)
            if depth[0] > best[0]:
                best = depth
        active.discard(f)
        memo[f] = (own + best[0], [f] + best[1])
        return memo[f]

    total, chain = visit(root)
    return total, chain, sorted(notes)


def stack_report(build_dir, elf, objdump, args_cxxfilt):
    frames, labels, edges = read_callgraph(build_dir)
    roots = [t for t, label in labels.items() if STEP_LABEL in label and t in frames]
    if not roots:
        return {"error": "no .ci entry for VesselExecutive::step (build with -fcallgraph-info=su)"}
    asm_frames, asm_calls = disassembly_frames(objdump, elf)
    total, chain, notes = worst_stack(roots[0], frames, edges, asm_frames, asm_calls)
    names = demangle(args_cxxfilt, [f.replace("__builtin_", "").split(":")[-1] for f in chain])
    named = [{"function": name,
              "frame_bytes": frames[f][0] if f in frames else asm_frames.get(f.replace("__builtin_", "").split(":")[-1], 0)}
             for f, name in zip(chain, names)]
    return {"bytes": total, "chain": named, "notes": notes,
            "method": "static: -fcallgraph-info=su frames summed along the deepest call chain from "
                      "VesselExecutive::step; library frames from the ELF's prologues"}


def demangle(cxxfilt, symbols):
    """Readable names without parameter lists (the symbols as they are if c++filt fails)."""
    try:
        out = subprocess.run([cxxfilt], input="\n".join(symbols), check=True, capture_output=True,
                             text=True).stdout.splitlines()
    except (OSError, subprocess.CalledProcessError):
        return symbols
    names = []
    for line in out:
        depth, cut = 0, len(line)
        for k, ch in enumerate(line):  # the first top-level '(' that opens the parameters
            if ch == "(" and depth == 0 and k > 0 and line[k - 1] not in " :":
                cut = k
                break
            depth += ch == "<"
            depth -= ch == ">"
        names.append(line[:cut] + line[line.find(" [clone"):] if " [clone" in line else line[:cut])
    return names


MAP_ONE_LINE = re.compile(r"^ (\.[\w.$]+)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)")
MAP_NAME_ONLY = re.compile(r"^ (\.[\w.$]+)\s*$")
MAP_CONTINUED = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)")
ORIGINS = (("libflotilla_core_m7.a", "core"), ("libflotilla_m7_runtime.a", "port"), ("replay.dir", "port"),
           ("libc.a", "newlib"), ("libm.a", "newlib"), ("libgcc.a", "libgcc"))


def footprint_by_origin(map_path):
    """Flash and RAM bytes per origin (the shared core sources, the port's harness, newlib, libgcc)
    from the linker map's input sections."""
    result = {}
    if not os.path.exists(map_path):
        return result
    with open(map_path, encoding="utf-8", errors="replace") as f:
        lines = f.read().split("Linker script and memory map", 1)[-1].splitlines()
    pending = None
    for line in lines:
        m = MAP_ONE_LINE.match(line)
        if m:
            name, size, path = m.group(1), int(m.group(3), 16), m.group(4)
        elif pending and MAP_CONTINUED.match(line):
            c = MAP_CONTINUED.match(line)
            name, size, path = pending, int(c.group(2), 16), c.group(3)
        else:
            n = MAP_NAME_ONLY.match(line)
            pending = n.group(1) if n else None
            continue
        pending = None
        kind = "ram" if name.startswith((".data", ".bss")) else "flash"
        if name.startswith(".data"):
            kind = "ram_and_flash"  # .data's initial values are in flash too
        if size == 0 or name.startswith((".debug", ".comment", ".ARM.attributes")):
            continue
        origin = next((o for key, o in ORIGINS if key in path), "other")
        entry = result.setdefault(origin, {"flash_bytes": 0, "ram_bytes": 0})
        if kind in ("flash", "ram_and_flash"):
            entry["flash_bytes"] += size
        if kind in ("ram", "ram_and_flash"):
            entry["ram_bytes"] += size
    return result


def symbol_size(nm, elf, fragment):
    out = subprocess.run([nm, "-S", "-C", elf], check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        fields = line.split(None, 3)
        if len(fields) == 4 and fragment in fields[3]:
            return int(fields[1], 16)
    return None


def load_json(path):
    if not path:
        return None
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def build_report(args):
    sec = sections(args.size, args.elf)
    heap = check_no_heap.heap_symbols(args.nm, args.elf)
    report = {
        "target": "Cortex-M7 (FPv5-D16, hard float), QEMU mps2-an500",
        "elf": os.path.abspath(args.elf),
        "sections": {k: v for k, v in sec.items() if k in FLASH_SECTIONS + RAM_SECTIONS},
        "flash_bytes": sum(sec.get(s, 0) for s in FLASH_SECTIONS),
        "ram_bytes": sum(sec.get(s, 0) for s in RAM_SECTIONS),
        "by_origin": footprint_by_origin(os.path.splitext(args.elf)[0] + ".map"),
        "executive_object_bytes": symbol_size(args.nm, args.elf, "g_executive_storage"),
        "heap_bytes": 0,
        "heap_symbols": [name for name, _ in heap],
        "heap_free": not heap,
        "stack": stack_report(args.build_dir, args.elf, args.objdump, args.cxxfilt),
    }
    report["stack_bytes"] = report["stack"].get("bytes")
    stats = load_json(args.stats)
    if stats:
        report["instructions_per_step"] = {
            "mean": stats["instructions_per_step_mean"], "min": stats["instructions_per_step_min"],
            "max": stats["instructions_per_step_max"], "ticks": stats["ticks"],
            "resolution_instructions": round(stats["instructions_per_systick_x1000"] / 1000),
            "icount": bool(stats["icount"]), "note": QEMU_NOTE}
        report["stack_measured_bytes"] = stats.get("step_stack_high_water_bytes")
        report["replay_bit_equal_to_record"] = stats["mismatched_ticks"] == 0 and stats["ticks"] > 0
    comparison = load_json(args.compare)
    if comparison:
        report["host_comparison"] = comparison
    return report


def print_table(r):
    rows = [("flash (code region)", f"{r['flash_bytes']} B"), ("RAM (.data + .bss)", f"{r['ram_bytes']} B")]
    for origin, e in sorted(r.get("by_origin", {}).items()):
        rows.append((f"  of which {origin}", f"flash {e['flash_bytes']} B, RAM {e['ram_bytes']} B"))
    if r.get("executive_object_bytes"):
        rows.append(("  the VesselExecutive object", f"{r['executive_object_bytes']} B (in the port's .bss)"))
    rows += [("heap", f"{r['heap_bytes']} B ({'no allocator symbols' if r['heap_free'] else 'HEAP SYMBOLS FOUND'})"),
            ("step stack, static worst case", f"{r['stack_bytes']} B")]
    if "stack_measured_bytes" in r:
        rows.append(("step stack, measured in QEMU", f"{r['stack_measured_bytes']} B"))
    ips = r.get("instructions_per_step")
    if ips:
        rows.append(("instructions per step", f"mean {ips['mean']}, max {ips['max']} over {ips['ticks']} ticks "
                                              f"(+-{ips['resolution_instructions']})"))
        rows.append(("bit-equal to the host record", "yes" if r["replay_bit_equal_to_record"] else "NO"))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
    if ips:
        print(f"  ({QEMU_NOTE})")
    for note in r["stack"].get("notes", []):
        print(f"  stack note: {note}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--elf", required=True)
    parser.add_argument("--build-dir", required=True, help="where the .ci / .su files are")
    parser.add_argument("--stats", help="the replay's OUTPUTS.stats.json")
    parser.add_argument("--compare", help="compare_outputs --json result")
    parser.add_argument("--out", required=True, help="directory for footprint.json")
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--size", default="arm-none-eabi-size")
    parser.add_argument("--objdump", default="arm-none-eabi-objdump")
    parser.add_argument("--cxxfilt", default="arm-none-eabi-c++filt")
    args = parser.parse_args()
    report = build_report(args)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "footprint.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    print(f"footprint of {os.path.basename(args.elf)} -> {path}")
    print_table(report)
    return 0 if report["heap_free"] and report["stack_bytes"] is not None else 1


if __name__ == "__main__":
    sys.exit(main())
