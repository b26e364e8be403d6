#!/usr/bin/env bash
# tests/robustness/gen_trials.sh — the robustness benchmark's trials, one line each on stdout.
#
#   gen_trials.sh [--smoke] [--seeds N] [--impulses "J1 J2 ..."]   (whole N s, default 5 10 15 20 30 45)
#
# A line is six tab-separated fields, all a trial needs (no file of its own, so that GNU
# parallel can hand it to another machine as it is):
#   id        unique, names the trial (e.g. push-walk-ss50-d045-j020)
#   group     push-walk push-stand model terrain climb sensor drive can gait
#   world     world-file directives (sil/sim/sim_worldfile.h) separated by ';', or '-': no
#             world file at all (the perfect robot, bit for bit the walk without --world)
#   scenario  a built-in scenario name, or 'steps:' and a step file's lines separated by ';'
#             (firmware/core/scenario.h)
#   seed      the world file's seed (every random draw of the run)
#   params    key=value pairs separated by ',' for the report (what was varied, and how much)
#
# The trials (--smoke: a handful, for make test):
#   push-walk  a push on the torso of rising impulse (--impulses, N s over 0.1 s) in 8
#              directions (0 forward, 90 left, from the pelvis heading) at 4 phases of the
#              third step of a 6-step walk (walk6: 0.15 m steps): mid double support (ds) and
#              single support at 20, 50 and 80% (ss20 ss50 ss80)
#   push-stand the same pushes on the standing robot (scenario stand, at t = 4.5 s)
#   model      the simulated body off the controller's table (link), friction and contact
#   terrain    a slope up, a slope down, a step up (box)
#   climb      the largest step and slope walked: three steps up of rise 0.02 .. 0.16 m
#              (0.25 m treads, the third 0.5 m long) and three down on the far side, with the
#              stairs scenario's gait (z_c 0.46 m); a 10 deg.. ramp: up 2 .. 16 deg for 1.25 m,
#              0.5 m flat, down again (z_c 0.50 m, the slope scenario's); footholds every 0.25 m
#              from x = 0.25, each mid-tread, the sole tilted as the ground under it
#   sensor, drive, can   imperfection kinds at 4 rising levels each; random ones at N seeds
#   gait       the default scenarios, and T_s, T_dbl, step length, turn and z_c across the
#              envelope, one at a time from walk6 (gait defaults: T_s 0.4, T_dbl 0.1, z_c 0.542)
set -eu
smoke=0
seeds=3
impulses="5 10 15 20 30 45"
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) smoke=1 ;;
    --seeds) seeds=${2:?}; shift ;;
    --impulses) impulses=${2:?}; shift ;;
    *) echo "gen_trials.sh: unknown option $1 (--smoke, --seeds N, --impulses LIST)" >&2; exit 2 ;;
  esac
  shift
done
case "$seeds" in ''|*[!0-9]*|0) echo "gen_trials.sh: --seeds wants a whole number >= 1" >&2; exit 2 ;; esac
for j in $impulses; do
  case "$j" in ''|*[!0-9]*|0) echo "gen_trials.sh: impulses are whole N s, 1..200: '$j'" >&2; exit 2 ;; esac
  [ "$j" -le 200 ] || { echo "gen_trials.sh: impulses are whole N s, 1..200: '$j'" >&2; exit 2; }
done

T=$'\t'
walk6="steps:0.15 0 0;0.15 0 0;0.15 0 0;0.15 0 0;0.15 0 0;0.15 0 0"
line() { printf '%s\n' "$1$T$2$T$3$T$4$T$5$T$6"; }   # id group world scenario seed params

# ---- pushes -------------------------------------------------------------------------------
push_trials() { # dirs phases impulses
  local d p j w
  for p in $2; do
    for d in $1; do
      for j in $3; do
        jj=$(printf '%03d' "$j")
        dd=$(printf '%03d' "$d")
        if [ "$p" = stand ]; then
          w="push t=4.5 impulse=$j dir=$d"
          line "push-stand-d$dd-j$jj" push-stand "$w" stand 1 "mode=stand,phase=stand,dir=$d,impulse=$j"
        else
          case "$p" in
            ds) w="push step=3 phase=ds impulse=$j dir=$d" ;;
            ss*) w="push step=3 phase=ss at=0.${p#ss} impulse=$j dir=$d" ;;
          esac
          line "push-walk-$p-d$dd-j$jj" push-walk "$w" "$walk6" 1 "mode=walk,phase=$p,dir=$d,impulse=$j"
        fi
      done
    done
  done
}

# ---- imperfection levels: kind, category, directive template with @ for the level's value ---
level_trials() { # category kind random(0/1) template v1 v2 v3 v4
  local cat=$1 kind=$2 rnd=$3 tpl=$4 lv=0 v s n
  shift 4
  n=1
  [ "$rnd" = 1 ] && n=$seeds
  for v in "$@"; do
    lv=$((lv + 1))
    for s in $(seq 1 "$n"); do
      line "$cat-$kind-l$lv-s$s" "$cat" "${tpl//@/$v}" "$walk6" "$s" "category=$cat,kind=$kind,level=$lv,value=$v"
    done
  done
}

if [ "$smoke" = 1 ]; then
  # one known to survive, one push no robot of 56 kg could take, one imperfection level,
  # one gait, one standing push: every part of the pipeline, a few seconds each
  line "gait-walk6" gait - "$walk6" 1 "gait=walk6,param=default,value=0"
  line "push-walk-ss50-d090-j150" push-walk "push step=3 phase=ss at=0.5 impulse=150 dir=90" "$walk6" 1 \
    "mode=walk,phase=ss50,dir=90,impulse=150"
  line "push-stand-d000-j005" push-stand "push t=4.5 impulse=5 dir=0" stand 1 "mode=stand,phase=stand,dir=0,impulse=5"
  line "sensor-encoder-noise-l1-s1" sensor "encoder noise=0.0005" "$walk6" 1 \
    "category=sensor,kind=encoder-noise,level=1,value=0.0005"
  exit 0
fi

push_trials "0 45 90 135 180 225 270 315" "ds ss20 ss50 ss80" "$impulses"
push_trials "0 45 90 135 180 225 270 315" "stand" "$impulses"

# ---- model error and terrain (walk6) ------------------------------------------------------
model() { line "model-$1" model "$2" "$walk6" 1 "model=$1,value=$3"; }
model torso-mass-0.8 "link torso mass=0.8" 0.8
model torso-mass-1.2 "link torso mass=1.2" 1.2
model torso-mass-1.5 "link torso mass=1.5" 1.5
model legs-mass-0.8 "link legs mass=0.8" 0.8
model legs-mass-1.2 "link legs mass=1.2" 1.2
model torso-inertia-2 "link torso inertia=2" 2
model torso-com-x+0.03 "link torso com=0.03,0,0" 0.03
model torso-com-x-0.03 "link torso com=-0.03,0,0" -0.03
model torso-com-y+0.02 "link torso com=0,0.02,0" 0.02
model shank-length-0.95 "link l_knee length=0.95;link r_knee length=0.95" 0.95
model shank-length-1.05 "link l_knee length=1.05;link r_knee length=1.05" 1.05
model ground-mu-0.3 "ground mu=0.3" 0.3
model ground-mu-0.6 "ground mu=0.6" 0.6
model ground-soft "ground cfm=1e-4 erp=0.1" 1e-4
model ground-bounce-0.5 "ground bounce=0.5" 0.5
terrain() { line "terrain-$1" terrain "$2" "$walk6" 1 "terrain=$1,value=$3"; }
terrain slope-up-3 "slope angle=3 x=0.3" 3
terrain slope-up-6 "slope angle=6 x=0.3" 6
terrain slope-down-3 "slope angle=-3 x=0.3" -3
terrain step-up-0.01 "box x=0.6 y=0 lx=0.6 ly=1 h=0.01" 0.01
terrain step-up-0.03 "box x=0.6 y=0 lx=0.6 ly=1 h=0.03" 0.03

# ---- climb: step height and slope angle (the stairs and slope scenarios' gaits) ------------
climb_step() { # rise
  local h=$1
  line "climb-step-$h" climb "stairs x=0.375 n=3 rise=$h tread=0.25 top=0.5 down=3 width=1.2" \
    "steps:z_c_m 0.46;0.25 0 0 0;0.25 0 0 $h;0.25 0 0 $h;0.25 0 0 $h;0.25 0 0 0;0.25 0 0 -$h;0.25 0 0 -$h;0.25 0 0 -$h;0.25 0 0 0" \
    1 "climb=step,value=$h"
}
climb_slope() { # degrees
  local a=$1 t r q h
  t=$(awk -v a="$a" 'BEGIN { printf "%.6f", sin(a * 3.14159265358979 / 180) / cos(a * 3.14159265358979 / 180) }')
  r=$(awk -v a="$a" 'BEGIN { printf "%.6f", a * 3.14159265358979 / 180 }')
  q=$(awk -v t="$t" 'BEGIN { printf "%.6f", 0.125 * t }')
  h=$(awk -v t="$t" 'BEGIN { printf "%.6f", 0.25 * t }')
  # footholds 0.25 (flat), 0.5 .. 1.5 on the way up (sole pitched -a: toe up), 1.75 and 2.0 on
  # the top, 2.25 .. 3.25 on the way down (+a), 3.5 flat
  line "climb-slope-$(printf '%02d' "$a")" climb "ramp x=0.375 angle=$a up=1.25 top=0.5 down=1.25 width=1.2" \
    "steps:z_c_m 0.50;0.25 0 0 0;0.25 0 0 $q -$r;0.25 0 0 $h -$r;0.25 0 0 $h -$r;0.25 0 0 $h -$r;0.25 0 0 $h -$r;0.25 0 0 $q 0;0.25 0 0 0 0;0.25 0 0 -$q $r;0.25 0 0 -$h $r;0.25 0 0 -$h $r;0.25 0 0 -$h $r;0.25 0 0 -$h $r;0.25 0 0 -$q 0;0.25 0 0 0" \
    1 "climb=slope,value=$a"
}
if [ $smoke = 0 ]; then
  for h in 0.02 0.04 0.06 0.08 0.10 0.12 0.14 0.16; do climb_step $h; done
  for a in 2 4 6 8 10 12 14 16; do climb_slope $a; done
fi

# ---- sensors, drives, CAN: 4 levels each ----------------------------------------------------
level_trials sensor encoder-noise 1 "encoder noise=@" 0.0005 0.001 0.002 0.005
level_trials sensor encoder-offset 0 "encoder offset=@" 0.005 0.01 0.02 0.05
level_trials sensor imu-noise 1 "imu noise=@" 0.002 0.005 0.01 0.03
level_trials sensor imu-rate-noise 1 "imu rate_noise=@" 0.01 0.05 0.1 0.3
level_trials sensor imu-bias 1 "imu bias=@" 0.01 0.03 0.1 0.3
level_trials sensor imu-latency 0 "imu latency=@" 2 5 10 20
level_trials drive bandwidth 0 "drive bandwidth=@" 500 200 100 50
level_trials drive delay 0 "drive delay=@" 1 2 5 10
level_trials drive viscous 0 "drive viscous=@" 0.5 1 2 5
level_trials drive coulomb 0 "drive coulomb=@" 0.5 1 2 5
level_trials drive backlash 0 "drive backlash=@" 0.002 0.005 0.01 0.02
level_trials drive late 0 "drive late=@" 1 2 3 5
level_trials can drop 1 "can drop=@" 0.001 0.01 0.03 0.1
level_trials can delay 0 "can delay=@" 1 2 3 5
level_trials can reorder 1 "can reorder=@" 0.01 0.05 0.1 0.3
level_trials can corrupt 1 "can corrupt=@" 0.001 0.01 0.03 0.1
level_trials can error 1 "can error=@" 0.001 0.01 0.1 0.5

# ---- the default scenarios and the gait envelope --------------------------------------------
for s in stand straight circle stop-and-go; do line "gait-$s" gait - "$s" 1 "gait=$s,param=scenario,value=0"; done
line "gait-walk6" gait - "$walk6" 1 "gait=walk6,param=default,value=0"
steps6() { # length lateral turn -> 6 steps
  local i out=""
  for i in 1 2 3 4 5 6; do out="$out;$1 $2 $3"; done
  printf '%s' "${out#;}"
}
for v in 0.3 0.5 0.6; do line "gait-t_single-$v" gait - "steps:t_single_s $v;$(steps6 0.15 0 0)" 1 "gait=T_s,param=t_single_s,value=$v"; done
for v in 0.05 0.2 0.3; do line "gait-t_double-$v" gait - "steps:t_double_s $v;$(steps6 0.15 0 0)" 1 "gait=T_dbl,param=t_double_s,value=$v"; done
for v in -0.15 0.05 0.25 0.3; do line "gait-length-$v" gait - "steps:$(steps6 "$v" 0 0)" 1 "gait=length,param=length_m,value=$v"; done
for v in 0.2 -0.4 0.4; do line "gait-turn-$v" gait - "steps:$(steps6 0.1 0 "$v")" 1 "gait=turn,param=turn_rad,value=$v"; done
for v in 0.48 0.51 0.56; do line "gait-z_c-$v" gait - "steps:z_c_m $v;$(steps6 0.15 0 0)" 1 "gait=z_c,param=z_c_m,value=$v"; done
