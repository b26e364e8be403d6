#!/usr/bin/env bash
# tests/robustness/report.sh — the robustness benchmark's report from its trials' lines.
#
#   report.sh RESULTS.tsv OUTDIR [LABEL]
#
# RESULTS.tsv: run_trial.sh's lines, any order. Prints the tables on stdout and writes into
# OUTDIR:
#   robustness.json   every number: the run (LABEL, e.g. the commit), the largest impulse
#                     survived per direction and phase, the survival rate per imperfection
#                     level, closure and COM tracking per scenario, then every trial on a line
#                     of its own (compare.sh reads them)
#   push_polar.png    the largest impulse survived per direction, a curve per gait phase
#                     (walking) and standing
#   survival.png      survival rate against imperfection level, per kind (sensor, drive, CAN;
#                     level 0 is the perfect walk6)
#   scenarios.png     closure and COM tracking per scenario and gait
#   *.dat             the plots' data (gnuplot)
# The largest impulse survived in a direction and phase is the largest of the rising impulses
# below which every one was survived (0: the smallest was not); a larger one survived too is
# flagged with '*' (and max_any_Ns in the JSON).
set -eu
[ $# -ge 2 ] || { echo "usage: report.sh RESULTS.tsv OUTDIR [LABEL]" >&2; exit 2; }
res=$1 out=$2 label=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
[ -s "$res" ] || { echo "report.sh: no trial results in $res" >&2; exit 1; }
mkdir -p "$out"
rm -f "$out"/*.dat "$out"/*.png "$out/robustness.json"

sort -t $'\t' -k1,1 "$res" | awk -F'\t' -v out="$out" -v label="$label" '
function pget(p, k,   n, i, a, kv) {
  n = split(p, a, ",")
  for (i = 1; i <= n; i++) { split(a[i], kv, "="); if (kv[1] == k) return kv[2] }
  return ""
}
function jstr(s) { gsub(/\\/, "\\\\", s); gsub(/"/, "\\\"", s); return "\"" s "\"" }
function jnum(s) { return (s == "-" || s == "") ? "null" : s + 0 }
function deg(r) { return (r == "-" || r == "") ? "-" : sprintf("%.1f", r * 57.29577951308232) }
function ok(i) { return outc[i] == "survived" }
NF >= 16 {
  n++; id[n] = $1; grp[n] = $2; outc[n] = $3; why[n] = $4; clo[n] = $5; cloy[n] = $6
  rms[n] = $7; emax[n] = $8; tilt[n] = $9; touch[n] = $10; fault[n] = $11; wall[n] = $14; cpu[n] = $15
  par[n] = $16
  sumcpu += cpu[n]
  gn[$2]++; if (ok(n)) gs[$2]++; else { split($3, r1, ":"); rc[$2 SUBSEP $3]++ }
  if (!($2 in gseen)) { gseen[$2] = 1; gorder[++ng] = $2 }
  sumwall += $14
  if ($2 == "push-walk" || $2 == "push-stand") {
    cell = pget(par[n], "phase") SUBSEP pget(par[n], "dir"); J = pget(par[n], "impulse") + 0
    if (!(cell in ncell)) { ncell[cell] = 0 }
    k = ++ncell[cell]; cj[cell, k] = J; cok[cell, k] = ok(n); cwhy[cell, k] = $3
    phases[pget(par[n], "phase")] = 1; dirs[pget(par[n], "dir") + 0] = 1
  } else if ($2 == "sensor" || $2 == "drive" || $2 == "can") {
    kd = $2 SUBSEP pget(par[n], "kind"); lv = pget(par[n], "level") + 0
    if (!(kd in kseen)) { kseen[kd] = 1; korder[++nk] = kd }
    ln[kd, lv]++; if (ok(n)) ls[kd, lv]++; lval[kd, lv] = pget(par[n], "value")
    if (!ok(n)) lwhy[kd, lv] = lwhy[kd, lv] (lwhy[kd, lv] == "" ? "" : " ") $3
    if (lv > kmax[kd]) kmax[kd] = lv
  }
  if ($1 == "gait-walk6") base = n
}
END {
  if (n == 0) { print "report: no trial lines" > "/dev/stderr"; exit 1 }
  nsurv = 0; for (i = 1; i <= n; i++) if (ok(i)) nsurv++
  printf "robustness: %d trials, %d survived (%.0f%%); %.0f s of walksim CPU time (%.1f s a trial)%s\n", n, nsurv, 100 * nsurv / n, sumcpu, sumcpu / n, label == "" ? "" : " (" label ")"
  print ""
  printf "%-11s %9s  %s\n", "group", "survived", "why the others did not"
  for (g = 1; g <= ng; g++) {
    G = gorder[g]; w = ""
    for (rk in rc) { split(rk, pr, SUBSEP); if (pr[1] == G) w = w sprintf("%s %d, ", pr[2], rc[rk]) }
    sub(/, $/, "", w)
    printf "%-11s %4d/%-4d  %s\n", G, gs[G], gn[G], w
  }

  # ---- pushes: largest impulse survived per phase and direction -------------------------
  nph = split("ds ss20 ss50 ss80 stand", phl, " ")
  ndir = 0; for (d = 0; d < 360; d++) if (d in dirs) dl[++ndir] = d
  if (ndir > 0) {
    print ""
    print "largest impulse survived, N s over 0.1 s (direction from the pelvis heading: 0 forward, 90 left; * a larger one survived too)"
    printf "%-12s", "phase"; for (d = 1; d <= ndir; d++) printf " %6d", dl[d]; print ""
    for (p = 1; p <= nph; p++) {
      P = phl[p]; have = 0
      for (d = 1; d <= ndir; d++) if ((P SUBSEP dl[d]) in ncell) have = 1
      if (!have) continue
      printf "%-12s", P == "stand" ? "standing" : "walk " P
      php[++nphh] = P
      for (d = 1; d <= ndir; d++) {
        cell = P SUBSEP dl[d]
        if (!(cell in ncell)) { printf " %6s", "-"; continue }
        # sort the ladder by impulse
        m = ncell[cell]
        for (a = 1; a <= m; a++) { sj[a] = cj[cell, a]; so[a] = cok[cell, a]; sw[a] = cwhy[cell, a] }
        for (a = 2; a <= m; a++) for (b = a; b > 1 && sj[b - 1] > sj[b]; b--) {
          t = sj[b]; sj[b] = sj[b - 1]; sj[b - 1] = t; t = so[b]; so[b] = so[b - 1]; so[b - 1] = t
          t = sw[b]; sw[b] = sw[b - 1]; sw[b - 1] = t }
        mx = 0; any = 0; ff = ""; broke = 0; tried = ""
        for (a = 1; a <= m; a++) {
          tried = tried (a > 1 ? " " : "") sj[a]
          if (so[a]) { if (!broke) mx = sj[a]; any = sj[a] } else if (!broke) { broke = 1; ff = sw[a] }
        }
        pmx[cell] = mx; pany[cell] = any; pff[cell] = ff; ptried[cell] = tried
        printf " %5g%s", mx, (any > mx ? "*" : " ")
      }
      print ""
    }
    # the polar plot: a row per direction (the first again at 360), a column per phase
    F = out "/push_polar.dat"
    printf "dir" > F; for (p = 1; p <= nphh; p++) printf " %s", (php[p] == "stand" ? "standing" : "walk_" php[p]) >> F; print "" >> F
    for (d = 1; d <= ndir + 1; d++) {
      dd = d <= ndir ? dl[d] : 360
      printf "%d", dd >> F
      for (p = 1; p <= nphh; p++) { cell = php[p] SUBSEP dl[d <= ndir ? d : 1]; printf " %s", ((cell in pmx) ? pmx[cell] : "?") >> F }
      print "" >> F
    }
    print "first failure per phase (reason: directions):"
    for (p = 1; p <= nph; p++) {
      P = phl[p]; delete fr; line = ""
      for (d = 1; d <= ndir; d++) { cell = P SUBSEP dl[d]; if ((cell in pff) && pff[cell] != "") fr[pff[cell]] = fr[pff[cell]] " " dl[d] }
      for (r in fr) line = line sprintf("  %s:%s", r, fr[r])
      if (line != "") printf "  %-10s%s\n", P == "stand" ? "standing" : "walk " P, line
    }
  }

  # ---- imperfection levels --------------------------------------------------------------
  if (nk > 0) {
    print ""
    printf "survival per imperfection level (level 0: the perfect walk6 %s)\n", base ? outc[base] : "not run"
    printf "%-7s %-15s %-18s %-18s %-18s %-18s  %s\n", "", "kind", "level 1", "level 2", "level 3", "level 4", "why not"
    for (q = 1; q <= nk; q++) {
      kd = korder[q]; split(kd, pr, SUBSEP)
      printf "%-7s %-15s", pr[1], pr[2]; w = ""
      for (lv = 1; lv <= 4; lv++) {
        if (!((kd, lv) in ln)) { printf " %-18s", "-"; continue }
        printf " %-18s", sprintf("%s: %d/%d", lval[kd, lv], ls[kd, lv], ln[kd, lv])
        if (lwhy[kd, lv] != "") w = w " L" lv ": " lwhy[kd, lv]
      }
      printf " %s\n", w
    }
    # survival_CATEGORY.dat: a row per level (0: the perfect walk), a column per kind
    ncat = split("sensor drive can", cats, " ")
    for (ci = 1; ci <= ncat; ci++) {
      C = cats[ci]; F = out "/survival_" C ".dat"; hdr = "level"; nkc = 0
      for (q = 1; q <= nk; q++) { split(korder[q], pr, SUBSEP); if (pr[1] == C) { hdr = hdr " " pr[2]; kc[++nkc] = korder[q] } }
      if (nkc == 0) continue
      print hdr > F
      for (lv = 0; lv <= 4; lv++) {
        printf "%d", lv >> F
        for (q = 1; q <= nkc; q++) {
          if (lv == 0) printf " %s", (base ? (ok(base) ? 1 : 0) : "?") >> F
          else printf " %s", (((kc[q], lv) in ln) ? sprintf("%.3f", ls[kc[q], lv] / ln[kc[q], lv]) : "?") >> F
        }
        print "" >> F
      }
      close(F)
    }
  }

  # ---- climb: the largest step height and slope walked, rising values one at a time ----------
  for (kk = 1; kk <= 2; kk++) {
    ck = kk == 1 ? "step" : "slope"; cu = kk == 1 ? "m" : "deg"
    nc = 0; delete clmv; delete clmi
    for (i = 1; i <= n; i++) if (grp[i] == "climb" && pget(par[i], "climb") == ck) { nc++; clmv[nc] = pget(par[i], "value") + 0; clmi[nc] = i }
    if (nc == 0) continue
    for (a = 2; a <= nc; a++) for (b = a; b > 1 && clmv[b - 1] > clmv[b]; b--) {
      tv = clmv[b]; clmv[b] = clmv[b - 1]; clmv[b - 1] = tv; ti = clmi[b]; clmi[b] = clmi[b - 1]; clmi[b - 1] = ti
    }
    best = 0; ff = ""
    for (a = 1; a <= nc; a++) { if (ok(clmi[a]) && ff == "") best = clmv[a]; else if (!ok(clmi[a]) && ff == "") ff = sprintf("%g %s: %s", clmv[a], cu, outc[clmi[a]]) }
    if (!climbed) print ""
    climbed = 1
    printf "climb %-5s largest walked %g %s (of %g .. %g), first failure: %s\n", ck, best, cu, clmv[1], clmv[nc], ff == "" ? "none" : ff
  }

  # ---- model error, terrain, scenarios and gaits -----------------------------------------
  nsc = 0; for (i = 1; i <= n; i++) if (grp[i] == "model" || grp[i] == "terrain" || grp[i] == "climb" || grp[i] == "gait") nsc++
  if (nsc > 0) print ""
  if (nsc > 0) printf "%-30s %-22s %9s %8s %8s %9s %8s\n", "trial", "outcome", "closure", "yaw", "COM rms", "COM max", "tilt"
  if (nsc > 0) printf "%-30s %-22s %9s %8s %8s %9s %8s\n", "", "", "m", "deg", "mm", "mm", "deg"
  printf "" > (out "/scenarios.dat")
  for (i = 1; i <= n; i++) {
    if (grp[i] != "model" && grp[i] != "terrain" && grp[i] != "climb" && grp[i] != "gait") continue
    printf "%-30s %-22s %9s %8s %8s %9s %8s\n", id[i], outc[i], clo[i] == "-" ? "-" : sprintf("%.3f", clo[i]), deg(cloy[i]),
           rms[i] == "-" ? "-" : sprintf("%.1f", 1000 * rms[i]), emax[i] == "-" ? "-" : sprintf("%.1f", 1000 * emax[i]), deg(tilt[i])
    if (grp[i] == "gait") {
      nm = id[i]; sub(/^gait-/, "", nm)
      printf "\"%s\" %s %s %d\n", nm, clo[i] == "-" ? "NaN" : clo[i], rms[i] == "-" ? "NaN" : 1000 * rms[i], ok(i) >> (out "/scenarios.dat")
    }
  }

  # ---- JSON ------------------------------------------------------------------------------
  J = out "/robustness.json"
  printf "{\n  \"format\": \"stride-robustness 1\",\n  \"label\": %s,\n  \"trials\": %d,\n  \"survived\": %d,\n  \"trial_wall_s\": %.1f,\n  \"trial_cpu_s\": %.1f,\n", jstr(label), n, nsurv, sumwall, sumcpu > J
  printf "  \"groups\": [\n" >> J
  for (g = 1; g <= ng; g++) printf "    {\"group\": %s, \"trials\": %d, \"survived\": %d}%s\n", jstr(gorder[g]), gn[gorder[g]], gs[gorder[g]] + 0, (g < ng ? "," : "") >> J
  printf "  ],\n  \"push_max\": [\n" >> J
  c = 0; for (cell in pmx) c++
  k = 0
  for (p = 1; p <= nph; p++) for (d = 1; d <= ndir; d++) {
    cell = phl[p] SUBSEP dl[d]; if (!(cell in pmx)) continue
    k++
    printf "    {\"phase\": %s, \"dir_deg\": %d, \"max_Ns\": %g, \"max_any_Ns\": %g, \"first_failure\": %s, \"impulses_Ns\": \"%s\"}%s\n", jstr(phl[p]), dl[d], pmx[cell], pany[cell], jstr(pff[cell]), ptried[cell], (k < c ? "," : "") >> J
  }
  printf "  ],\n  \"survival\": [\n" >> J
  c = 0; for (q = 1; q <= nk; q++) for (lv = 1; lv <= 4; lv++) if ((korder[q], lv) in ln) c++
  k = 0
  for (q = 1; q <= nk; q++) for (lv = 1; lv <= 4; lv++) {
    kd = korder[q]; if (!((kd, lv) in ln)) continue
    split(kd, pr, SUBSEP); k++
    printf "    {\"category\": %s, \"kind\": %s, \"level\": %d, \"value\": %s, \"survived\": %d, \"trials\": %d}%s\n", jstr(pr[1]), jstr(pr[2]), lv, lval[kd, lv], ls[kd, lv] + 0, ln[kd, lv], (k < c ? "," : "") >> J
  }
  printf "  ],\n  \"results\": [\n" >> J
  for (i = 1; i <= n; i++)
    printf "    {\"id\": %s, \"group\": %s, \"outcome\": %s, \"reasons\": %s, \"closure_m\": %s, \"closure_yaw_rad\": %s, \"com_rms_m\": %s, \"com_err_max_m\": %s, \"tilt_max_rad\": %s, \"body_touch_ticks\": %s, \"ctrl_fault\": %s, \"wall_s\": %s, \"cpu_s\": %s, \"params\": %s}%s\n", jstr(id[i]), jstr(grp[i]), jstr(outc[i]), jstr(why[i]), jnum(clo[i]), jnum(cloy[i]), jnum(rms[i]), jnum(emax[i]), jnum(tilt[i]), jnum(touch[i]), jstr(fault[i]), jnum(wall[i]), jnum(cpu[i]), jstr(par[i]), (i < n ? "," : "") >> J
  printf "  ]\n}\n" >> J
}'

plots=""
if [ -s "$out/push_polar.dat" ]; then
  gnuplot -e "dat='$out/push_polar.dat'; out='$out/push_polar.png'" "$here/push_polar.gp" && plots="$plots $out/push_polar.png"
fi
if ls "$out"/survival_*.dat >/dev/null 2>&1; then
  gnuplot -e "dir='$out'; out='$out/survival.png'" "$here/survival.gp" && plots="$plots $out/survival.png"
fi
if [ -s "$out/scenarios.dat" ]; then
  gnuplot -e "dat='$out/scenarios.dat'; out='$out/scenarios.png'" "$here/scenarios.gp" && plots="$plots $out/scenarios.png"
fi
echo
echo "robustness: numbers $out/robustness.json; pictures$plots"
