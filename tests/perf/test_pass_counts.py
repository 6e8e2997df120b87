#!/usr/bin/python3
"""perf/pass_counts.py's counting rules, on known instructions and a small callgrind file: the
floating-point operations of an instruction by its lanes, and the per-instruction costs of a
callgrind profile with its relative positions and call lines."""

import importlib.util
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location(
    "pass_counts", os.path.join(HERE, "..", "..", "perf", "pass_counts.py"))
pc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pc)

failures = []


def check(what, got, want):
    if got != want:
        failures.append(f"{what}: got {got}, want {want}")


# One operation a lane: 8 doubles in a zmm, 4 in a ymm, 2 in an xmm, 1 scalar; an FMA is two.
check("vmulpd zmm", pc.flops_of("vmulpd", "%zmm1,%zmm2,%zmm3"), 8)
check("vaddpd ymm", pc.flops_of("vaddpd", "%ymm1,%ymm2,%ymm3"), 4)
check("subpd xmm", pc.flops_of("subpd", "%xmm1,%xmm2"), 2)
check("vdivsd", pc.flops_of("vdivsd", "%xmm1,%xmm2,%xmm3"), 1)
check("vsqrtpd zmm", pc.flops_of("vsqrtpd", "%zmm1,%zmm2"), 8)
check("vfmadd231pd ymm", pc.flops_of("vfmadd231pd", "%ymm1,%ymm2,%ymm3"), 8)
check("vfnmsub213sd", pc.flops_of("vfnmsub213sd", "%xmm1,%xmm2,%xmm3"), 2)
# Moves, gathers, compares, integer and single-precision work are no double operations.
for mnemonic in ["vmovapd", "vgatherqpd", "vcmppd", "vpaddq", "vaddps", "vmaxpd", "add", "imul"]:
    check(mnemonic, pc.flops_of(mnemonic, "%zmm1,%zmm2,%zmm3"), 0)

# A callgrind profile: absolute and relative instruction positions, a call whose inclusive cost
# line is not the caller's own, a function named once and then by its number.
profile = """version: 1
positions: instr
events: Ir
ob=(1) /bin/x
fn=(1) bool gbm::kernels::zone_pass<false>(int)
0x1000 5
+4 7
* 1
calls=3 0x2000
+2 100
+3 2
fn=(2) other
0x3000 9
fn=(1)
0x1000 10
"""
with tempfile.NamedTemporaryFile("w", suffix=".out", delete=False) as f:
    f.write(profile)
costs = pc.parse_callgrind(f.name)
os.unlink(f.name)
zone = costs["bool gbm::kernels::zone_pass<false>(int)"]
check("absolute and repeated positions", zone.get(0x1000), 15)
check("relative position", zone.get(0x1004), 8)  # "+4 7" and "* 1"
check("the call's cost is left out", zone.get(0x1006), None)
check("after the call", zone.get(0x1009), 2)
check("the other function", costs["other"], {0x3000: 9})

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("pass_counts.py: counting rules hold")
