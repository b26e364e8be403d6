#!/usr/bin/env python3
"""stack_depth.py — the worst stack depth of a function through the objects gcc described.

    tests/bench/stack_depth.py ROOT FILE.ci...

Reads the call graphs gcc writes with -fcallgraph-info=su (one .ci file per object, VCG text:
a node per function with its frame size from -fstack-usage, an edge per call site) and sums the
frames along ROOT's deepest call path. A function called but defined in none of the files (the
C library's, libm's) is external: listed, its frame not counted. What a static sum cannot bound
is reported and makes the exit status 1: a call through a function pointer (gcc's
__indirect_call node), recursion (a cycle in the graph), a frame gcc calls dynamic without a
bound (alloca or a VLA). A frame marked "dynamic,bounded" counts with gcc's bound. A call
through a pointer whose targets are listed in INDIRECT (the caller's name, the functions it can
reach that way) counts as a call to the deepest of them; a listed target missing from the files
is unbounded too.

Prints, for make bench and tests/sil/test_stack_budget.sh:
    worst_bytes N
    path NAME (BYTES) > NAME (BYTES) > ...
    external NAME NAME ...           (called on some path from ROOT, not counted)
    unbounded WHAT                   (one line each; none: no such line)
Exit status: 0, 1 something unbounded was found, 2 bad usage or ROOT not in the files.
"""
import re
import sys

NODE = re.compile(r'^node: \{ title: "([^"]*)" label: "([^"]*)"')
EDGE = re.compile(r'^edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"')
FRAME = re.compile(r'\\n(\d+) bytes \(([a-z,]+)\)$')


# The core's calls through a function pointer, and every function each may call: gait_replan
# passes each re-planned landing through its caller's limit, and the one caller in the core
# (stepadj_update) passes stepadj.c's limit_cb.
INDIRECT = {"replan_land": ("limit_cb",)}

def load(paths):
    """Frames by title, the qualifier of each, and the callees of each title."""
    frame, qual, calls, name = {}, {}, {}, {}
    for p in paths:
        with open(p, encoding="utf-8", errors="replace") as f:
            for line in f:
                m = NODE.match(line)
                if m:
                    title, label = m.group(1), m.group(2)
                    name.setdefault(title, label.split("\\n", 1)[0])
                    fm = FRAME.search(label)
                    if fm:
                        frame[title] = int(fm.group(1))
                        qual[title] = fm.group(2)
                    continue
                m = EDGE.match(line)
                if m:
                    calls.setdefault(m.group(1), [])
                    if m.group(2) not in calls[m.group(1)]:
                        calls[m.group(1)].append(m.group(2))
    return frame, qual, calls, name


def main(argv):
    if len(argv) < 3:
        sys.stderr.write("usage: stack_depth.py ROOT FILE.ci...\n")
        return 2
    root, paths = argv[1], argv[2:]
    frame, qual, calls, name = load(paths)
    if root not in frame:
        sys.stderr.write("stack_depth: %s is not defined in the %d files given\n" % (root, len(paths)))
        return 2
    unbounded, external = [], set()
    best = {}      # title -> (depth in bytes, path as a list of titles)
    on_path = []   # the DFS stack, for the cycle report

    def depth(t):
        if t in best:
            return best[t]
        if t in on_path:
            cyc = on_path[on_path.index(t):] + [t]
            unbounded.append("recursion " + " > ".join(name.get(x, x) for x in cyc))
            return (0, [])
        if t == "__indirect_call":
            caller = name.get(on_path[-1], on_path[-1]) if on_path else "?"
            targets = [x for x in frame if name.get(x, x) in INDIRECT.get(caller, ())]
            if caller not in INDIRECT or len(targets) != len(INDIRECT[caller]):
                unbounded.append("indirect call (a function pointer) in " + caller)
                return (0, [])
            deepest = (0, [])
            for x in targets:
                d = depth(x)
                if d[0] > deepest[0]:
                    deepest = d
            return deepest
        if t not in frame:
            external.add(name.get(t, t))
            return (0, [])
        if qual[t] not in ("static", "dynamic,bounded"):
            unbounded.append("frame of %s: %s" % (name.get(t, t), qual[t]))
        on_path.append(t)
        deepest = (0, [])
        for c in calls.get(t, []):
            d = depth(c)
            if d[0] > deepest[0]:
                deepest = d
        on_path.pop()
        best[t] = (frame[t] + deepest[0], [t] + deepest[1])
        return best[t]

    total, path = depth(root)
    print("worst_bytes %d" % total)
    print("path " + " > ".join("%s (%d)" % (name.get(t, t), frame[t]) for t in path))
    if external:
        print("external " + " ".join(sorted(external)))
    for u in sorted(set(unbounded)):
        print("unbounded " + u)
    return 1 if unbounded else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
