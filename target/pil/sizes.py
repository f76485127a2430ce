#!/usr/bin/python3
"""Flash and RAM of the PIL firmware per component, from its GNU ld link map (issue 17 item 4).

What the linker kept after --gc-sections, attributed to the archive each input section came from:
controller/, supervisor/, node/, can/, the target's own code (startup, semihosting, the PIL loop), and
the toolchain's libraries (libgcc: software double precision; libm; newlib's libc; libstdc++).
Flash is .text + .rodata + .ARM.exidx + the initial values of .data; RAM is .data + .bss; the
stack is a fixed block (mps2_an386.ld) reported on its own, with the depth reached measured on the
target by stack painting (pil.json, each case's "target").
Usage: sizes.py FIRMWARE.map [--json]
"""
import json
import re
import sys

COMPONENTS = [("libemb_controller.a", "controller"), ("libemb_supervisor.a", "supervisor"),
              ("libemb_node.a", "node"), ("libemb_can.a", "can"), ("emb-pil.dir", "target"),
              ("emb-node-image.dir", "target"),
              ("libgcc.a", "libgcc"), ("libm.a", "libm"), ("libc_nano.a", "libc"), ("libc.a", "libc"),
              ("libstdc++", "libstdc++"), ("libnosys.a", "libc")]
FLASH_OUT = {".text", ".ARM.exidx"}
RAM_OUT = {".data", ".bss"}
LINE = re.compile(r"^\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(\S.*)$")
FILL = re.compile(r"^ \*fill\*\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)")
NAMED = re.compile(r"^ (\S+)\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(\S.*)$")


def component(path):
    for key, name in COMPONENTS:
        if key in path:
            return name
    return "other"


def from_map(path):
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        return {"error": str(e)}
    text = text[text.index("Linker script and memory map"):]
    flash, ram = {}, {}
    stack = 0
    out = None
    lo = hi = 0
    entries = []
    for line in text.splitlines():
        m = re.match(r"^(\.\S+)\s*(0x[0-9a-f]+)?\s*(0x[0-9a-f]+)?", line)
        if m and not line.startswith(" "):
            out = m.group(1)
            # The output section's extent: an input section listed outside it (a garbage-collected
            # one keeps its line with address 0) is not in the image.
            lo = int(m.group(2), 16) if m.group(2) else 0
            hi = lo + (int(m.group(3), 16) if m.group(3) else 0)
            if out == ".stack" and m.group(3):
                stack = int(m.group(3), 16)
            continue
        fm = FILL.match(line)
        if fm and out in FLASH_OUT | RAM_OUT:
            entries.append((out, int(fm.group(1), 16), int(fm.group(2), 16), "alignment fill"))
            continue
        mm = NAMED.match(line) or LINE.match(line)
        if not mm or out is None:
            continue
        addr, size, src = mm.groups()[-3:]
        size = int(size, 16)
        if not lo <= int(addr, 16) < hi:
            continue
        if size == 0 or not src.strip() or src.startswith("0x") or "=" in src:
            continue
        if out in FLASH_OUT or out in RAM_OUT:
            entries.append((out, int(addr, 16), size, component(src)))
    # Merged constants (.rodata.str1.4: SHF_MERGE) are listed per object at one address with their
    # size before merging: only the part of an entry past the end of the previous one is counted.
    entries.sort(key=lambda e: e[1])
    end = 0
    for out, addr, size, comp in entries:
        stop = addr + size
        size = max(0, stop - max(addr, end))
        end = max(end, stop)
        if out in FLASH_OUT or out == ".data":
            flash[comp] = flash.get(comp, 0) + size
        if out in RAM_OUT:
            ram[comp] = ram.get(comp, 0) + size
    names = sorted(set(flash) | set(ram), key=lambda c: -flash.get(c, 0))
    rows = [{"component": c, "flash_bytes": flash.get(c, 0), "ram_bytes": ram.get(c, 0)} for c in names]
    return {"components": rows, "flash_bytes": sum(flash.values()), "static_ram_bytes": sum(ram.values()),
            "stack_reserved_bytes": stack}


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    s = from_map(sys.argv[1])
    if "error" in s:
        print(f"sizes.py: {s['error']}", file=sys.stderr)
        return 2
    if "--json" in sys.argv:
        print(json.dumps(s, indent=2))
        return 0
    print(f"{'component':12s} {'flash B':>9s} {'RAM B':>8s}")
    for r in s["components"]:
        print(f"{r['component']:12s} {r['flash_bytes']:9d} {r['ram_bytes']:8d}")
    print(f"{'total':12s} {s['flash_bytes']:9d} {s['static_ram_bytes']:8d}  (+ {s['stack_reserved_bytes']} B stack)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
