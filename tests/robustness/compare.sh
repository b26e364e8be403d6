#!/usr/bin/env bash
# tests/robustness/compare.sh — what changed between two robustness runs.
#
#   compare.sh OLD.json NEW.json
#
# Reads the two runs' robustness.json (report.sh's, with python3's json) and prints: the
# survived counts, every trial survived in one run and not in the other (old -> new), then
# those not survived in either whose first reason changed, every direction
# and phase whose largest impulse survived changed, and the trials survived in both whose COM
# tracking RMS moved by more than 20% and 1 mm or whose closure moved by more than 1 cm.
# Trials in one run only are listed as such. Exit status 0, or 2 for an unreadable file.
set -u
[ $# -eq 2 ] || { echo "usage: compare.sh OLD.json NEW.json" >&2; exit 2; }
python3 - "$1" "$2" <<'PY'
import json, sys

def load(path):
    """robustness.json with every number as the file writes it; exit 2 when it is not one"""
    try:
        with open(path) as f:
            doc = json.load(f, parse_float=str, parse_int=str)
        if doc.get("format") != "stride-robustness 1":
            raise ValueError
        return doc
    except (OSError, ValueError, AttributeError):
        print("compare.sh: %s is not a robustness.json" % path, file=sys.stderr)
        sys.exit(2)

old, new = load(sys.argv[1]), load(sys.argv[2])
runs = (old, new)
res = [{r["id"]: r for r in d.get("results", [])} for d in runs]
cells = [{(c["phase"], c["dir_deg"]): c["max_Ns"] for c in d.get("push_max", [])} for d in runs]
ids, seen = [], set()
for d in runs:
    for r in d.get("results", []):
        if r["id"] not in seen:
            seen.add(r["id"])
            ids.append(r["id"])
order = []
for d in runs:
    for c in d.get("push_max", []):
        k = (c["phase"], c["dir_deg"])
        if k not in order:
            order.append(k)

print("compare: old %s: %s of %s survived; new %s: %s of %s survived" % (
    old.get("label"), old.get("survived"), old.get("trials"), new.get("label"), new.get("survived"), new.get("trials")))
ch = 0
other = []
for i in ids:
    if i not in res[0]:
        print("  %-34s only in the new run: %s" % (i, res[1][i]["outcome"])); ch += 1; continue
    if i not in res[1]:
        print("  %-34s only in the old run: %s" % (i, res[0][i]["outcome"])); ch += 1; continue
    a, b = res[0][i], res[1][i]
    if a["outcome"] != b["outcome"]:
        if "survived" in (a["outcome"], b["outcome"]):
            print("  %-34s %s -> %s" % (i, a["outcome"], b["outcome"]))
        else:
            other.append("    %-32s %s -> %s" % (i, a["outcome"], b["outcome"]))
        ch += 1
        continue
    if a["outcome"] == "survived" and a["com_rms_m"] is not None and b["com_rms_m"] is not None:
        r1, r2 = float(a["com_rms_m"]), float(b["com_rms_m"])
        c1, c2 = float(a["closure_m"]), float(b["closure_m"])
        if (abs(r2 - r1) > 0.001 and abs(r2 - r1) > 0.2 * r1) or abs(c2 - c1) > 0.01:
            print("  %-34s COM rms %.1f -> %.1f mm, closure %.3f -> %.3f m" % (i, 1000 * r1, 1000 * r2, c1, c2))
            ch += 1
if other:
    print("  not survived in either run, for another reason (%d):" % len(other))
    print("\n".join(other))
for k in order:
    if k in cells[0] and k in cells[1] and cells[0][k] != cells[1][k]:
        print("  push %-8s dir %3s deg: largest impulse survived %s -> %s N s" % (k[0], k[1], cells[0][k], cells[1][k]))
        ch += 1
if ch == 0:
    print("  no trial changed its outcome, no push limit moved, tracking within 20% / 1 mm and closure within 1 cm")
PY
