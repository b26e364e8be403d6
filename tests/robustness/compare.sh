#!/usr/bin/env bash
# tests/robustness/compare.sh — what changed between two robustness runs.
#
#   compare.sh OLD.json NEW.json
#
# Reads the two runs' robustness.json (report.sh: one trial, push cell or level a line) and
# prints: the survived counts, every trial survived in one run and not in the other (old ->
# new), then those not survived in either whose first reason changed, every direction
# and phase whose largest impulse survived changed, and the trials survived in both whose COM
# tracking RMS moved by more than 20% and 1 mm or whose closure moved by more than 1 cm.
# Trials in one run only are listed as such. Exit status 0, or 2 for an unreadable file.
set -u
[ $# -eq 2 ] || { echo "usage: compare.sh OLD.json NEW.json" >&2; exit 2; }
for f in "$1" "$2"; do
  grep -q '"format": "stride-robustness 1"' "$f" 2>/dev/null || { echo "compare.sh: $f is not a robustness.json" >&2; exit 2; }
done
awk '
function val(s, k,   r) {
  if (match(s, "\"" k "\": (\"[^\"]*\"|[^,}]*)")) { r = substr(s, RSTART + length(k) + 4, RLENGTH - length(k) - 4); gsub(/"/, "", r); return r }
  return ""
}
FNR == 1 { run++ }
/"label": / { lab[run] = val($0, "label") }
/"survived": [0-9]+,$/ && !/"id"/ && !/"group"/ { tot[run] = val($0, "survived") }
/"trials": [0-9]+,$/ && !/"group"/ { ntr[run] = val($0, "trials") }
/^    \{"id": / {
  id = val($0, "id"); o[run, id] = val($0, "outcome"); rms[run, id] = val($0, "com_rms_m"); clo[run, id] = val($0, "closure_m")
  if (!(id in seen)) { seen[id] = 1; ids[++nid] = id }
}
/^    \{"phase": / {
  c = val($0, "phase") " " val($0, "dir_deg"); pm[run, c] = val($0, "max_Ns")
  if (!(c in cseen)) { cseen[c] = 1; cells[++nc] = c }
}
END {
  printf "compare: old %s: %s of %s survived; new %s: %s of %s survived\n", lab[1], tot[1], ntr[1], lab[2], tot[2], ntr[2]
  ch = 0
  for (i = 1; i <= nid; i++) {
    id = ids[i]
    if (!((1, id) in o)) { printf "  %-34s only in the new run: %s\n", id, o[2, id]; ch++; continue }
    if (!((2, id) in o)) { printf "  %-34s only in the old run: %s\n", id, o[1, id]; ch++; continue }
    if (o[1, id] != o[2, id] && (o[1, id] == "survived" || o[2, id] == "survived")) {
      printf "  %-34s %s -> %s\n", id, o[1, id], o[2, id]; ch++; continue }
    if (o[1, id] != o[2, id]) { other = other sprintf("\n    %-32s %s -> %s", id, o[1, id], o[2, id]); nother++; ch++; continue }
    if (o[1, id] == "survived" && rms[1, id] != "null" && rms[2, id] != "null") {
      d = rms[2, id] - rms[1, id]; a = d < 0 ? -d : d
      e = clo[2, id] - clo[1, id]; e = e < 0 ? -e : e
      if ((a > 0.001 && a > 0.2 * rms[1, id]) || e > 0.01) {
        printf "  %-34s COM rms %.1f -> %.1f mm, closure %.3f -> %.3f m\n", id, 1000 * rms[1, id], 1000 * rms[2, id], clo[1, id], clo[2, id]; ch++ }
    }
  }
  if (nother) printf "  not survived in either run, for another reason (%d):%s\n", nother, other
  for (k = 1; k <= nc; k++) {
    c = cells[k]
    if (((1, c) in pm) && ((2, c) in pm) && pm[1, c] != pm[2, c]) {
      split(c, pd, " "); printf "  push %-8s dir %3s deg: largest impulse survived %s -> %s N s\n", pd[1], pd[2], pm[1, c], pm[2, c]; ch++ }
  }
  if (ch == 0) print "  no trial changed its outcome, no push limit moved, tracking within 20% / 1 mm and closure within 1 cm"
}' "$1" "$2"
