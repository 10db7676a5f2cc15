#!/usr/bin/env python3
"""Floating-point work and bytes moved per particle-step of the DEM core.

This machine's virtual CPU has no performance counters (`perf stat` reports
cycles and instructions as "not supported"), so the work is counted from the
code the core executes: callgrind records how often every machine instruction
ran (--dump-instr=yes), objdump names each instruction, and this script
classifies them:

- flops: add, sub, mul, div, sqrt, min, max count one per lane, a fused
  multiply-add two per lane (4 lanes for a ymm double, 2 for xmm, 1 for sd);
- bytes: every instruction with a memory operand moves its operand's width
  (32 bytes for ymm, 16 xmm, 8 scalar double / 64-bit register, ...), split
  into loads and stores. This is traffic between the core and its L1 cache,
  not DRAM traffic.

The count is the difference of two runs of the dense bed (--long and --short
steps; by default the benchmark's 20000 steps after the first), so the set-up
cancels and what remains is the step loop, over the same steps that
run_bench.sh times. With `liggghts` installed, LIGGGHTS 3.8 runs the same
scene and steps under callgrind too, and its instructions per particle-step
(all of them: it is not ours to classify) are set beside ours: a ratio that
the machine's noise does not touch.
A short dependent-add loop estimates the core's clock, so that the rates can
be set against the machine's peak (Zen 3: 16 double flops, 64 bytes loaded
and 32 stored per cycle). Usage:

    bench/dense_bed/count_work.py [--rig build/app/rig] [--seconds S]

The rates use CPU time (user time of the runs and of the clock probe), so
another job on the machine shares the core without changing the result much;
--seconds gives the time of the counted steps instead (run_bench.sh's loop
time of 20000 steps, on a quiet machine).
"""
import argparse
import collections
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DT = 5e-7
BENCH_STEPS = 20000


def scene_with_steps(src, dst, steps):
    with open(src) as f:
        text = f.read()
    text, n = re.subn(r"(?m)^  duration: .*$", "  duration: %.10g" % (steps * DT), text)
    if n != 1:
        sys.exit("count_work: no 'duration:' line in %s" % src)
    with open(dst, "w") as f:
        f.write(text)


def callgrind(rig, scene, work, tag):
    out = os.path.join(work, "cg." + tag)
    subprocess.run(["valgrind", "--tool=callgrind", "--dump-instr=yes", "--dump-line=no",
                    "--callgrind-out-file=" + out, rig, "run", scene, "--out", os.path.join(work, "o" + tag),
                    "--force", "-q", "-j", "1"], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def self_counts(path, object_name):
    """Executed count of every instruction address of one object (self cost only)."""
    names = {}
    counts = collections.Counter()
    other = 0
    current_ob = None
    skip_next = False
    addr = 0
    with open(path) as f:
        for line in f:
            if line[0] in "0123456789+-*":
                if skip_next:  # the inclusive cost of a call, not this instruction's
                    skip_next = False
                    continue
                pos, _, cost = line.partition(" ")
                if pos.startswith("0x"):
                    addr = int(pos, 16)
                elif pos[0] == "+":
                    addr += int(pos[1:])
                elif pos[0] == "-":
                    addr -= int(pos[1:])
                n = int(cost) if cost.strip() else 0
                if current_ob == object_name:
                    counts[addr] += n
                else:
                    other += n
                continue
            if line.startswith(("ob=", "cob=")):  # a name is defined at its first use, by either
                m = re.match(r"c?ob=\((\d+)\)\s*(.*)", line.strip())
                if m.group(2):
                    names[m.group(1)] = m.group(2)
                if line[0] == "o":
                    current_ob = names.get(m.group(1))
            elif line.startswith("calls="):
                skip_next = True
    return counts, other


REG_BYTES = {"ymm": 32, "xmm": 16}
GPR64 = re.compile(r"%r(?:[a-d]x|[sd]i|[sb]p|\d+)\b")
GPR32 = re.compile(r"%e(?:[a-d]x|[sd]i|[sb]p)\b|%r\d+d\b")
FLOP = re.compile(r"^v?(add|sub|mul|div|sqrt|min|max)(p|s)([ds])$")
FMA = re.compile(r"^vf(n?)m(add|sub|addsub|subadd)(132|213|231)(p|s)([ds])$")


def lanes(kind, prec, ops):
    if kind == "s":
        return 1
    width = 32 if "%ymm" in ops else 16
    return width // (8 if prec == "d" else 4)


def operand_bytes(mn, ops):
    if "%ymm" in ops:
        return 32
    if mn.startswith("vbroadcastsd") or mn.endswith("sd") or mn in ("vmovq", "movq"):
        return 8
    if mn.endswith("ss") or mn.startswith("vbroadcastss") or mn in ("vmovd", "movd"):
        return 4
    if mn.startswith("vinsertf128") or mn.startswith("vextractf128"):
        return 16
    if "%xmm" in ops:
        return 16
    if GPR64.search(ops) or mn.endswith("q") or mn in ("push", "pop", "call", "ret"):
        return 8
    if GPR32.search(ops) or mn.endswith("l"):
        return 4
    if mn.endswith("w"):
        return 2
    return 1 if mn.endswith("b") else 8


def decode(rig):
    """address -> (mnemonic, operands) of the executable, AT&T syntax."""
    insn = {}
    fn = "?"
    p = subprocess.run(["objdump", "-d", "-C", "--no-show-raw-insn", rig], check=True, capture_output=True, text=True)
    for line in p.stdout.splitlines():
        f = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if f:
            fn = short_name(f.group(1))
            continue
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m:
            ops = re.sub(r"<.*>", "", m.group(3)).split("#")[0].strip()  # a target's name is not an operand
            insn[int(m.group(1), 16)] = (m.group(2), ops, fn)
    return insn


def short_name(name):
    """A demangled function name without its template arguments and parameters."""
    out, depth = [], 0
    for ch in name:
        if ch in "<(":
            depth += 1
        elif ch in ">)":
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return "".join(out).replace("void ", "").split(" [")[0].strip()


def classify(counts, insn, by_function):
    t = collections.Counter()
    unknown = 0
    for addr, n in counts.items():
        if addr not in insn:
            unknown += n
            continue
        mn, ops, fn = insn[addr]
        if by_function is not None:
            c = by_function.setdefault(fn, collections.Counter())
            before = dict(t)
        t["instructions"] += n
        m, f = FLOP.match(mn), FMA.match(mn)
        if f:
            t["flops"] += 2 * lanes(f.group(4), f.group(5), ops) * n
            t["fma_instructions"] += n
        elif m and not mn.startswith("vmov"):
            t["flops"] += lanes(m.group(2), m.group(3), ops) * n
        if "(" in ops and not mn.startswith(("lea", "nop", "prefetch")):
            b = operand_bytes(mn, ops) * n
            dst_is_mem = ops.rstrip().endswith(")")
            if mn.startswith(("push", "call")):
                t["store_bytes"] += b
            elif mn.startswith(("pop", "ret")):
                t["load_bytes"] += b
            elif dst_is_mem and not mn.startswith(("cmp", "test", "vucomi", "ucomi", "vcomi", "bt")):
                t["store_bytes"] += b
                if not mn.startswith(("mov", "vmov", "vextract", "set", "stos", "vmaskmov")):
                    t["load_bytes"] += b  # read-modify-write
            else:
                t["load_bytes"] += b
        if by_function is not None:
            for k, v in t.items():
                c[k] += v - before.get(k, 0)
    t["unknown"] = unknown
    return t


def child_cpu_seconds(cmd):
    """User CPU time of a command: on a busy machine the core is shared, the clock is not."""
    t0 = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - t0


def clock_hz(work):
    """Cycles per second from chains of ten dependent adds (one add per cycle)."""
    src = os.path.join(work, "clock.c")
    with open(src, "w") as f:
        f.write("int main(int c, char** v) { unsigned long x = c; long n = 200000000L;\n"
                "  __asm__ volatile(\"1:\\n\\t\" " + "\"add $1,%0\\n\\t\" " * 10 +
                "\"dec %1\\n\\tjnz 1b\" : \"+r\"(x), \"+r\"(n));\n  return x == 0; }\n")
    exe = os.path.join(work, "clock")
    subprocess.run(["cc", "-O1", src, "-o", exe], check=True)
    return 2e9 / min(child_cpu_seconds([exe]) for _ in range(3))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rig", default=os.path.join(ROOT, "build", "app", "rig"))
    ap.add_argument("--short", type=int, default=1, help="steps of the short run (default 1)")
    ap.add_argument("--long", type=int, default=BENCH_STEPS + 1,
                    help="steps of the long run (default %d: the benchmark's steps)" % (BENCH_STEPS + 1))
    ap.add_argument("--no-liggghts", action="store_true", help="do not count LIGGGHTS' instructions")
    ap.add_argument("--seconds", type=float,
                    help="time of the counted steps (--long minus --short) on 1 thread, s; run_bench.sh's "
                         "loop time of its 20000 steps fits the defaults (default: CPU time measured here)")
    args = ap.parse_args()
    for tool in ("valgrind", "objdump", "cc"):
        if not shutil.which(tool):
            sys.exit("count_work: needs %s (apt-get install valgrind binutils gcc)" % tool)
    settled = os.path.join(HERE, "settled_state.yaml")
    if not os.path.exists(settled):
        sys.exit("count_work: %s is missing; run bench/dense_bed/run_bench.sh 1 once to make it" % settled)
    work = tempfile.mkdtemp(prefix="count_work.")
    try:
        subprocess.run([sys.executable, os.path.join(HERE, "make_bed.py"), "--settled", settled, "--outdir", work],
                       check=True, stdout=subprocess.DEVNULL)
        scene = os.path.join(work, "bed_scene.yaml")
        grains = sum(1 for line in open(scene) if line.startswith("  - {position"))
        counted = {}
        for tag, steps in (("short", args.short), ("long", args.long)):
            s = os.path.join(work, "scene_%s.yaml" % tag)
            scene_with_steps(scene, s, steps)
            counted[tag] = self_counts(callgrind(args.rig, s, work, tag), os.path.abspath(args.rig))
        if not args.seconds:  # CPU time of the counted steps: the two runs' difference, median of 3
            runs = []
            for _ in range(3):
                t = [child_cpu_seconds([args.rig, "run", os.path.join(work, "scene_%s.yaml" % tag), "--out",
                                        os.path.join(work, "ob"), "--force", "-q", "-j", "1"])
                     for tag in ("short", "long")]
                runs.append(t[1] - t[0])
            args.seconds = sorted(runs)[1]
        peer = None
        if not args.no_liggghts and shutil.which("liggghts"):
            # The same scene and steps in LIGGGHTS 3.8: all its instructions, libraries included.
            ir = []
            for steps in (args.short, args.long):
                out = os.path.join(work, "lig.%d" % steps)
                subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, "liggghts", "-log", "none",
                                "-echo", "none", "-in", os.path.join(HERE, "liggghts.in"), "-var", "data",
                                os.path.join(work, "bed.data"), "-var", "nsteps", str(steps)],
                               check=True, cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                ir.append(int(re.search(r"^summary: (\d+)", open(out).read(), re.M).group(1)))
            peer = (ir[1] - ir[0]) / (grains * (args.long - args.short))
        insn = decode(args.rig)
        ca, oa = counted["short"]
        cb, ob = counted["long"]
        diff = collections.Counter(cb)
        diff.subtract(ca)
        by_function = {}
        t = classify(diff, insn, by_function)
        ps = grains * (args.long - args.short)
        per = {k: v / ps for k, v in t.items()}
        outside = (ob - oa) / ps
        rate = ps / args.seconds
        hz = clock_hz(work)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print("dense bed: %d grains, steps %d..%d counted (callgrind) and timed: %.3f s on 1 thread"
          % (grains, args.short, args.long, args.seconds))
    print("per particle-step, step loop (rig executable):")
    print("  instructions         %8.1f   (+ %.1f in libraries)" % (per["instructions"], outside))
    print("  double flops         %8.1f   (%.1f fused multiply-add instructions)"
          % (per["flops"], per["fma_instructions"]))
    print("  bytes loaded (L1)    %8.1f" % per["load_bytes"])
    print("  bytes stored (L1)    %8.1f" % per["store_bytes"])
    if peer:
        print("  LIGGGHTS 3.8, same scene and steps: %.1f instructions (all of them), %.2fx ours"
              % (peer, peer / (per["instructions"] + outside)))
    if per["unknown"] > 0.01 * per["instructions"]:
        print("  (%.1f executed instructions not found in objdump)" % per["unknown"])
    print("by function (per particle-step; the largest by instructions):")
    print("  %-44s %8s %8s %8s %8s" % ("function", "instr.", "flops", "loaded", "stored"))
    for fn, c in sorted(by_function.items(), key=lambda kv: -kv[1]["instructions"])[:8]:
        print("  %-44s %8.1f %8.1f %8.1f %8.1f" % (fn[:44], c["instructions"] / ps, c["flops"] / ps,
                                                 c["load_bytes"] / ps, c["store_bytes"] / ps))
    cycles = hz / rate
    print("clock (dependent adds): %.2f GHz; particle-steps/s %.3e; %.0f cycles per particle-step" % (hz / 1e9, rate, cycles))
    print("against the core's peak (Zen 3 per cycle: 16 double flops, 64 B loaded, 32 B stored, 6 instructions):")
    print("  flops/cycle          %8.2f   (%4.1f%% of 16)" % (per["flops"] / cycles, 100 * per["flops"] / cycles / 16))
    print("  loaded B/cycle       %8.2f   (%4.1f%% of 64)" % (per["load_bytes"] / cycles, 100 * per["load_bytes"] / cycles / 64))
    print("  stored B/cycle       %8.2f   (%4.1f%% of 32)" % (per["store_bytes"] / cycles, 100 * per["store_bytes"] / cycles / 32))
    ipc = (per["instructions"] + outside) / cycles
    print("  instructions/cycle   %8.2f   (%4.1f%% of 6)" % (ipc, 100 * ipc / 6))


if __name__ == "__main__":
    main()
