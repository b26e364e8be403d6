#!/usr/bin/env bash
# tests/sil/test_sil_world.sh — walksim --world FILE on the straight walk, in process:
#  1. a bad world file: exit status 2, one message "FILE:LINE: ..." naming the bad line; a
#     missing file: exit status 2;
#  2. an empty world file (comments only) is the perfect robot: the same summary as none, and the
#     results name the file and the default seed;
#  3. a torso 30% heavier (`link torso mass=1.3`, the controller does not know): the run
#     completes and reports it: simulated mass 56 + 6 = 62 kg, COM tracking worse than the
#     perfect robot's, a fall only together with its evidence (tilt, body touches);
#  4. a box 1.2 m tall across the path at x = 1 m: a leg link runs into it after the walk has
#     started (a body touch, counted and named); the same box 2 m to the side changes nothing
#     (the same summary as no world file);
#  5. a plate 1 cm high under the whole walk: the soles end on it (z = 0.01 m, within 1 mm);
#  6. a 1 deg slope from x = 0.5 m up (and one down): the soles end at the slope's height under
#     them, (x - 0.5) tan(1 deg), within 1.5 mm.
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-world: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-world.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }
run() { # NAME [walksim args...]: summary in NAME.out, results NAME.json, trajectory NAME.csv
  local n=$1; shift
  "$W" --inproc --scenario straight --quiet --results "$dir/$n.json" --traj "$dir/$n.csv" --traj-every 100 \
    "$@" >"$dir/$n.out" 2>"$dir/$n.err"
}
summary() { sed 's/^walksim: //' "$dir/$1.out"; }

# the world files, then the runs two at a time (about 3 s each)
printf '# the perfect robot\n\n' >"$dir/empty.wf"
echo "link torso mass=1.3" >"$dir/heavy.wf"
echo "box x=1.0 y=0 lx=0.3 ly=1.0 h=1.2" >"$dir/wall.wf"
echo "box x=1.0 y=2.0 lx=0.3 ly=1.0 h=1.2" >"$dir/aside.wf"
echo "box x=0 y=0 lx=10 ly=10 h=0.01" >"$dir/plate.wf"
echo "slope angle=1 x=0.5" >"$dir/slope1.wf"
echo "slope angle=-1 x=0.5" >"$dir/slope-1.wf"
run none & run empty --world "$dir/empty.wf" & wait
run heavy --world "$dir/heavy.wf" & run wall --world "$dir/wall.wf" & wait
run aside --world "$dir/aside.wf" & run plate --world "$dir/plate.wf" & wait
run slope1 --world "$dir/slope1.wf" & run slope-1 --world "$dir/slope-1.wf" & wait

# 1. bad files
printf 'seed 3\n# a comment\nlink torso mass=9\n' >"$dir/bad.wf"
"$W" --inproc --scenario straight --quiet --world "$dir/bad.wf" >"$dir/bad.out" 2>"$dir/bad.err"
rc=$?
if [ $rc -eq 2 ] && grep -q "^walksim: $dir/bad.wf:3: link: mass=9: want a number in 0.2..5$" "$dir/bad.err" &&
   [ "$(wc -l <"$dir/bad.err")" -eq 1 ] && [ ! -s "$dir/bad.out" ]; then
  pass "sil-world: a bad world file: exit 2, '$(sed 's|.*/||' "$dir/bad.err")'"
else
  fail "sil-world: bad world file" "exit $rc, stderr '$(head -c 300 "$dir/bad.err")', want exit 2 and 'bad.wf:3: link: mass=9 ...'"
fi
"$W" --inproc --scenario straight --quiet --world "$dir/missing.wf" >/dev/null 2>"$dir/miss.err"
rc=$?
if [ $rc -eq 2 ] && grep -q "missing.wf: cannot open" "$dir/miss.err"; then
  pass "sil-world: a missing world file: exit 2 ($(sed 's|.*/||' "$dir/miss.err"))"
else
  fail "sil-world: missing world file" "exit $rc, stderr '$(head -c 300 "$dir/miss.err")', want exit 2 and 'cannot open'"
fi

# 2. none and empty
if [ -s "$dir/none.out" ] && cmp -s "$dir/none.out" "$dir/empty.out" && [ "$(val "$dir/empty.json" world)" = "$dir/empty.wf" ] &&
   [ "$(val "$dir/empty.json" seed)" = 1 ] && [ "$(val "$dir/none.json" world)" = null ] &&
   [ "$(val "$dir/none.json" body_touch_ticks)" = 0 ]; then
  pass "sil-world: an empty world file walks as none ($(summary none | sed 's/.*closure/closure/'))"
else
  fail "sil-world: empty world file" "'$(summary empty)' vs '$(summary none)', world '$(val "$dir/empty.json" world)' seed '$(val "$dir/empty.json" seed)'"
fi

# 3. a heavy torso
m=$(val "$dir/heavy.json" mass_kg)
c0=$(val "$dir/none.json" com_rms_m)
c1=$(val "$dir/heavy.json" com_rms_m)
fell=$(val "$dir/heavy.json" fell)
tilt=$(val "$dir/heavy.json" tilt_max_rad)
bt=$(val "$dir/heavy.json" body_touch_ticks)
if [ "$(val "$dir/heavy.json" all_exited)" = 1 ] && [ -n "$m" ] && [ -n "$bt" ] &&
   awk -v m="$m" -v a="$c0" -v b="$c1" -v f="$fell" -v t="$tilt" -v z="$(val "$dir/heavy.json" pelvis_z_min_m)" -v bt="$bt" 'BEGIN {
     if (m < 61.999 || m > 62.001 || !(b > a)) exit 1
     if (f == 0 && (bt != 0 || t > 15 * 3.14159265 / 180)) exit 1   # no fall: no evidence of one
     if (f == 1 && !(t > 15 * 3.14159265 / 180 || z < 0.528)) exit 1 # a fall: its evidence
     exit 0 }'; then
  pass "sil-world: torso +30%: ran to the end, mass $m kg, COM rms $c1 m (perfect $c0), fell $fell, tilt $tilt rad, body touches $bt ticks"
else
  fail "sil-world: torso +30%" "all exited '$(val "$dir/heavy.json" all_exited)', mass '$m' kg (want 62), COM rms '$c1' (want > '$c0'), fell '$fell' tilt '$tilt' body touches '$bt'"
fi

# 4. a tall box in the path, and the same box off it
bt=$(val "$dir/wall.json" body_touch_ticks)
fb=$(val "$dir/wall.json" first_touch_body)
ft=$(val "$dir/wall.json" first_touch_t_s)
tw=$(val "$dir/wall.json" t_walk_s)
if [ -n "$bt" ] && [ "$bt" -gt 0 ] && [[ "$fb" =~ ^[lr]_ ]] && awk -v t="$ft" -v w="$tw" 'BEGIN { exit !(t > w) }' &&
   grep -q "body touches $bt ticks (first $fb at " "$dir/wall.out"; then
  pass "sil-world: a box 1.2 m tall across the path: $fb ran into it at $ft s (walk from $tw s), body touches $bt ticks, fell $(val "$dir/wall.json" fell)"
else
  fail "sil-world: box in the path" "body touches '$bt', first '$fb' at '$ft' s (want > 0, a leg link, after $tw s); '$(summary wall)'"
fi
# (with terrain the summary ends in the touchdowns: the same walk up to them, every one on its tread)
if [ "$(sed 's/  touchdowns .*//' "$dir/aside.out")" = "$(cat "$dir/none.out")" ] &&
   grep -q '  touchdowns 11 on tread 11 max overhang 0.000 m  body-terrain collisions 0 ticks' "$dir/aside.out" &&
   [ "$(val "$dir/aside.json" body_touch_ticks)" = 0 ]; then
  pass "sil-world: the same box 2 m to the side changes nothing (the same summary as no world file)"
else
  fail "sil-world: box off the path" "'$(summary aside)' vs '$(summary none)'"
fi

# the soles' height at the end (last trajectory row): "xl zl xr zr"
soles() { awk -F, 'NR > 1 { r = $13 " " $15 " " $16 " " $18 } END { print r }' "$dir/$1.csv"; }

# 5. a plate under the whole walk
s=$(soles plate)
if [ -n "$s" ] && awk -v s="$s" 'BEGIN { split(s, a, " "); e1 = a[2] - 0.01; e2 = a[4] - 0.01
     exit !(e1 < 0.001 && e1 > -0.001 && e2 < 0.001 && e2 > -0.001 && a[1] > 1.2) }' &&
   [ "$(val "$dir/plate.json" body_touch_ticks)" = 0 ]; then
  pass "sil-world: a plate 1 cm high: the soles end on it (x z left, right: $s)"
else
  fail "sil-world: plate" "soles '$s' (want z 0.01 +- 0.001 m at x > 1.2), body touches '$(val "$dir/plate.json" body_touch_ticks)'"
fi

# 6. slopes from x = 0.5 m, 1 deg up and down
for a in 1 -1; do
  s=$(soles "slope$a")
  if [ -n "$s" ] && awk -v s="$s" -v a="$a" 'BEGIN { split(s, v, " "); t = a * 3.14159265358979 / 180
       e1 = v[2] - (v[1] - 0.5) * sin(t) / cos(t); e2 = v[4] - (v[3] - 0.5) * sin(t) / cos(t)
       exit !(v[1] > 1.0 && v[3] > 1.0 && e1 < 0.0015 && e1 > -0.0015 && e2 < 0.0015 && e2 > -0.0015) }'; then
    pass "sil-world: a $a deg slope from x = 0.5 m: the soles end at its height (x z left, right: $s)"
  else
    fail "sil-world: $a deg slope" "soles '$s' (want z = (x - 0.5) tan($a deg) +- 1.5 mm at x > 1); '$(summary "slope$a")'"
  fi
done
