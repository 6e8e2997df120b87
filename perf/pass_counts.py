#!/usr/bin/python3
"""Instructions and floating-point operations per item of each pass of the cycle, counted.

Runs `gbm-perf cycle` at 1 thread under callgrind (Valgrind), collecting only inside the three
pass kernels (kernels/zone_pass.hpp, contact_pass.hpp, point_pass.hpp), with a count per machine
instruction (--dump-instr=yes). Each executed instruction is then looked up in the binary's
disassembly (objdump) and its floating-point operations counted: an add, subtract, multiply,
divide or square root of doubles is one operation a lane (8 lanes in a zmm register, 4 in a ymm,
2 in an xmm packed, 1 scalar), a fused multiply-add two. Masked lanes count as full lanes, so a
masked remainder is counted high. Divided by the items each pass runs over and the cycles run,
this gives instructions and operations per zone, per sub-contact and per grid point. Two runs are
counted, one with fewer timed cycles than the other, and the difference is divided: building a
solver and warming it up run the kernels too, and the difference leaves that out.
The timed cycles measure one in ten (--chunk 10), as gbm-perf cycle's timings do.

Valgrind 3.19 runs no AVX-512, so the counts come from a build for x86-64-v3 (AVX2, no FMA
contraction, as every build here): the operations per item are the same as the native build's
(the same arithmetic in wider registers), the instructions per item are the AVX2 build's.

  /usr/bin/python3 perf/pass_counts.py [--build build/counts] [--grains 5300] [--cycles 50]
      [--cycles-short 10] [--out perf/pass_counts.json]

The build: cmake -S . -B build/counts -DCMAKE_BUILD_TYPE=Release -DGBM_NATIVE=OFF
  -DCMAKE_CXX_FLAGS="-march=x86-64-v3 -g" && cmake --build build/counts --target gbm-perf
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

PASSES = {
    # pass -> (its kernels' names, the item it runs over in gbm-perf's JSON); the sub-contacts'
    # stage runs the bonded faces' kernel and, with contact search, the search-made contacts' one
    "zones": (("gbm::kernels::zone_pass",), "zones"),
    "sub_contacts": (("gbm::kernels::face_contact_pass", "gbm::kernels::point_contact_pass"),
                     "sub_contacts"),
    "grid_points": (("gbm::kernels::point_pass",), "grid_points"),
}
SOLVERS = 2  # gbm-perf cycle runs a 1-thread and an N-thread solver side by side

ARITH = re.compile(r"^v?(add|sub|mul|div|sqrt)(p|s)d$")
FMA = re.compile(r"^vf(n?)m(add|sub)(132|213|231)(p|s)d$")


def lanes(mnemonic, operands):
    """Doubles one instruction operates on."""
    scalar = mnemonic.endswith("sd")
    if scalar:
        return 1
    if "zmm" in operands:
        return 8
    if "ymm" in operands:
        return 4
    return 2


def flops_of(mnemonic, operands):
    if ARITH.match(mnemonic):
        return lanes(mnemonic, operands)
    if FMA.match(mnemonic):
        return 2 * lanes(mnemonic, operands)
    return 0


def parse_callgrind(path):
    """{function name: {address: executed count}} for the functions collected."""
    names = {}
    costs = {}
    fn = None
    skip_next = False
    last = 0
    with open(path) as f:
        for raw in f:
            line = raw.rstrip("\n")
            if not line:
                continue
            if line.startswith("fn="):
                m = re.match(r"fn=\((\d+)\)(?: (.*))?", line)
                if m.group(2):
                    names[m.group(1)] = m.group(2)
                fn = names[m.group(1)]
                costs.setdefault(fn, {})
                continue
            if line.startswith("calls="):
                skip_next = True  # the next cost line is the call's inclusive cost
                continue
            if line[0] in "0123456789+-*":
                parts = line.split()
                pos = parts[0]
                if pos.startswith("0x"):
                    addr = int(pos, 16)
                elif pos.startswith("+"):
                    addr = last + int(pos[1:], 16 if pos[1:].startswith("0x") else 10)
                elif pos.startswith("-"):
                    addr = last - int(pos[1:], 16 if pos[1:].startswith("0x") else 10)
                elif pos == "*":
                    addr = last
                else:
                    addr = int(pos)
                last = addr
                if skip_next:
                    skip_next = False
                    continue
                if fn is not None and len(parts) > 1:
                    costs[fn][addr] = costs[fn].get(addr, 0) + int(parts[1])
                continue
            # ob=, fl=, cob=, cfn=, cfi=, summary lines: positions keep their last value
            if line.startswith(("cfn=", "cfi=", "cob=")):
                m = re.match(r"cfn=\((\d+)\)(?: (.*))?", line)
                if m and m.group(2):
                    names[m.group(1)] = m.group(2)
    return costs


def symbols(binary):
    """{demangled name: start address} of the binary's functions."""
    out = subprocess.run(["nm", "-C", binary], check=True, capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]+) [tTwW] (.*)$", line)
        if m:
            table.setdefault(m.group(2), int(m.group(1), 16))
    return table


def disassembly(binary, start, stop):
    """{address: (mnemonic, operands)} between two addresses of the binary."""
    out = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", f"--start-address={start:#x}",
         f"--stop-address={stop:#x}", binary], check=True, capture_output=True, text=True).stdout
    code = {}
    for line in out.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m:
            code[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return code


def count_run(binary, syms, grains, cycles):
    """Instructions and operations each pass executed in one `gbm-perf cycle` run, with its JSON."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        cmd = ["valgrind", "--tool=callgrind", "--dump-instr=yes", "--dump-line=no",
               "--compress-pos=no", "--collect-atstart=no", f"--callgrind-out-file={out}"]
        cmd += [f"--toggle-collect=*{k}<*" for kernels, _ in PASSES.values() for k in kernels]
        cmd += [binary, "cycle", "--grains", str(grains), "--threads", "1", "--cycles",
                str(cycles), "--repeat", "1", "--chunk", "10", "--counts", ""]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"callgrind failed ({run.returncode}):\n{run.stderr[-3000:]}")
        bench = json.loads(run.stdout[run.stdout.index("{"):])
        costs = parse_callgrind(out)
    passes = {}
    for name, (kernels, _) in PASSES.items():
        instructions = 0
        flops = 0
        arithmetic = 0  # floating-point arithmetic instructions, a packed one counted once
        functions = []
        for fn, per_addr in costs.items():
            # callgrind names a template instance with its return type first: "bool gbm::...".
            if not any(k + "<" in fn for k in kernels) or not per_addr:
                continue
            functions.append(fn)
            instructions += sum(per_addr.values())
            # callgrind's addresses are the loaded ones: the function's entry is its lowest
            # executed address; the symbol table gives the same entry in the file.
            base = syms.get(fn)
            if base is None:
                sys.exit(f"no symbol for {fn}")
            lo, hi = min(per_addr), max(per_addr)
            shift = lo - base
            code = disassembly(binary, lo - shift, hi - shift + 16)
            for addr, count in per_addr.items():
                ins = code.get(addr - shift)
                if ins is None:
                    sys.exit(f"{fn}: no instruction at {addr - shift:#x}")
                f = flops_of(*ins)
                flops += count * f
                arithmetic += count if f else 0
        passes[name] = {"instructions": instructions, "flops": flops, "arithmetic": arithmetic,
                        "functions": sorted(functions)}
    return {"bench": bench, "passes": passes}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(root, "build", "counts"))
    p.add_argument("--grains", type=int, default=5300)
    p.add_argument("--cycles", type=int, default=50, help="timed cycles of the longer run")
    p.add_argument("--cycles-short", type=int, default=10, help="timed cycles of the shorter run")
    p.add_argument("--out", default=os.path.join(here, "pass_counts.json"))
    a = p.parse_args()
    binary = os.path.join(a.build, "perf", "gbm-perf")
    if not os.path.exists(binary):
        sys.exit(f"{binary} is not built: see the build line of this script's help (-h)")
    syms = symbols(binary)
    short, long_ = (count_run(binary, syms, a.grains, c) for c in (a.cycles_short, a.cycles))
    bench = long_["bench"]
    # The difference of two runs is the timed cycles' alone: building a solver and warming it up
    # run the kernels too (a single 10-cycle run counted twice the instructions per zone), and
    # the shorter run has that work as well.
    cycles = SOLVERS * (a.cycles - a.cycles_short)
    result = {"benchmark": "pass_counts", "build": "x86-64-v3 (AVX2), -ffp-contract=off",
              "grains": bench["grains"], "cycles_counted": cycles, "chunk": 10,
              "command": " ".join(["/usr/bin/python3 perf/pass_counts.py", "--grains",
                                   str(a.grains), "--cycles", str(a.cycles), "--cycles-short",
                                   str(a.cycles_short)]),
              "passes": {}}
    for name, (_, item) in PASSES.items():
        items = bench[item] * cycles
        ins = long_["passes"][name]["instructions"] - short["passes"][name]["instructions"]
        flops = long_["passes"][name]["flops"] - short["passes"][name]["flops"]
        arithmetic = long_["passes"][name]["arithmetic"] - short["passes"][name]["arithmetic"]
        result["passes"][name] = {
            "item": {"zones": "zone", "sub_contacts": "sub-contact",
                     "grid_points": "grid point"}[name],
            "items_per_cycle": bench[item],
            "instructions_per_item": round(ins / items, 1),
            "flops_per_item": round(flops / items, 1),
            "arithmetic_instructions_per_item": round(arithmetic / items, 1),
            "functions": long_["passes"][name]["functions"],
        }
    text = json.dumps(result, indent=2)
    with open(a.out, "w") as f:
        f.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
