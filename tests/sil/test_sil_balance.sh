#!/usr/bin/env bash
# tests/sil/test_sil_balance.sh — the stabiliser (stab.h, walksim --stab) on the simulated robot,
# in process. Each push is run twice, open loop (--no-stab) and with the stabiliser, so the
# comparison is shown:
#  1. a push of 17.5 N s forward on the torso for 0.1 s at mid single support of step 4 of the
#     straight walk (0.3 m/s of the 56 kg robot): the open-loop controller falls under it (it
#     survives 10 N s there), the stabiliser walks on (it survives 22.5 N s);
#  2. the same backward at 15 N s (open loop falls at 10 and 15 N s, though not at 12.5; the
#     stabiliser survives up to 17.5);
#  3. the default walks with the stabiliser on: straight and circle without a fall, COM within
#     2 cm RMS of the pattern, tilt under 3 deg, the circle closed within 5 cm and 2 deg.
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-balance: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-balance.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }

# run NAME WORLDLINE ARGS...: the straight walk with one push; prints "fell tilt_deg"
run() {
  local name=$1 line=$2
  shift 2
  echo "$line" >"$dir/$name.world"
  "$W" --inproc --scenario straight --world "$dir/$name.world" --results "$dir/$name.json" "$@" \
    >"$dir/$name.out" 2>"$dir/$name.err"
  echo "$(val "$dir/$name.json" fell) $(awk -v t="$(val "$dir/$name.json" tilt_max_rad)" 'BEGIN { printf "%.1f", t * 180 / 3.14159265 }')"
}

push() {
  local what=$1 line=$2
  read -r f0 t0 <<<"$(run "${what}_open" "$line" --no-stab)"
  read -r f1 t1 <<<"$(run "${what}_stab" "$line" --stab)"
  if [ "$f0" = 1 ] && [ "$f1" = 0 ]; then
    pass "sil-balance: $what push ($line): open loop fell (max tilt $t0 deg), the stabiliser walked on (max tilt $t1 deg)"
  else
    fail "sil-balance: $what push ($line)" "fell open loop '$f0' (want 1), with the stabiliser '$f1' (want 0)"
  fi
}
push forward "push step=4 phase=ss impulse=17.5 dir=0"
push backward "push step=4 phase=ss impulse=15 dir=180"

# 3. the default walks with the stabiliser
for s in straight circle; do
  "$W" --inproc --scenario "$s" --stab --results "$dir/$s.json" >"$dir/$s.out" 2>"$dir/$s.err"
  rc=$?
  f=$(val "$dir/$s.json" fell); c=$(val "$dir/$s.json" com_rms_m); t=$(val "$dir/$s.json" tilt_max_rad)
  if [ "$s" = circle ]; then
    d=$(val "$dir/$s.json" closure_m); y=$(val "$dir/$s.json" closure_yaw_rad)
  else
    d=0; y=0
  fi
  if [ $rc -eq 0 ] && [ "$f" = 0 ] && awk -v c="$c" -v t="$t" -v d="$d" -v y="$y" 'BEGIN {
       exit !(c <= 0.02 && t < 3 * 3.14159265 / 180 && d <= 0.05 && y <= 2 * 3.14159265 / 180 && y >= -2 * 3.14159265 / 180) }'; then
    pass "sil-balance: $s with the stabiliser ($(tail -n 1 "$dir/$s.out" | sed 's/.*closure/closure/; s/  min foot.*max tilt/, max tilt/; s/  est COM.*//'))"
  else
    fail "sil-balance: $s with the stabiliser" "exit $rc, fell '$f', COM rms '$c' m (<= 0.02), tilt '$t' rad (< 3 deg), closure '$d' m '$y' rad (circle: <= 0.05 m, 2 deg)"
  fi
done
