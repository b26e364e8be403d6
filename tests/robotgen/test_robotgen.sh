#!/usr/bin/env bash
# tests/robotgen/test_robotgen.sh — robotgen, the robot table's generator: the paper's robot
# (firmware/robots/paper) gives a table equal field for field to the hand-typed one it replaced
# (tests/robotgen/paper_ref.c, compared by table_cmp.c); and a URDF or drive map with each kind of
# defect is refused with exit status 2, a message naming the joint, link or drive and the
# reason, and nothing written (an earlier table is left as it was); massless frames on fixed
# joints leave the table as it is. About 2 s of CPU (one python3 makes the defective copies,
# one gcc the comparison, robotgen runs 25 times; 3 s of CPU on a loaded machine).
# Prints PASS: / FAIL: lines for tests/run.
set -u
cd "$(dirname "$0")/../.." || exit 1
BUILDDIR=${BUILDDIR:-build}
RG=$BUILDDIR/host/robotgen
if [ ! -x "$RG" ]; then
  echo "FAIL: robotgen: $RG not built (make BUILDDIR=$BUILDDIR $RG)"
  exit 1
fi
URDF=firmware/robots/paper/robot.urdf
DRV=firmware/robots/paper/drives.txt
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

pass() { echo "PASS: robotgen: $1"; }
fail() { echo "FAIL: robotgen: $1: $2"; }

# the paper's robot: written, compiles warning-free, equals the hand-typed table
WARN="-std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wfloat-equal -Wundef -Wcast-align -Wswitch-enum -Wmissing-prototypes -Wstrict-prototypes"
if "$RG" --robot "$URDF" --drives "$DRV" -o "$tmp/good.c" 2>"$tmp/good.err"; then
  # shellcheck disable=SC2086
  if gcc $WARN -Ifirmware/core -Ihal tests/robotgen/table_cmp.c tests/robotgen/paper_ref.c \
       "$tmp/good.c" -o "$tmp/cmp" 2>"$tmp/cc.err" && "$tmp/cmp" >"$tmp/cmp.out"; then
    pass "the paper's robot: $(tail -1 "$tmp/cmp.out") from the hand-typed table"
  else
    fail "the paper's robot" "$(cat "$tmp/cc.err"; head -5 "$tmp/cmp.out" 2>/dev/null)"
  fi
  grep -q "ROBOT  $URDF" "$tmp/good.c" && grep -q "DRIVES $DRV" "$tmp/good.c" &&
    pass "the table names the URDF and the drive map it came from" ||
    fail "the table's header" "no ROBOT/DRIVES paths in it"
else
  fail "the paper's robot" "refused: $(cat "$tmp/good.err")"
fi

# The defective copies, all made by one python3 run (each a regular-expression edit of the
# paper's files): NAME.urdf from the URDF, NAME.txt from the drive map.
python3 - "$URDF" "$DRV" "$tmp" <<'EOF' || { fail "the defective copies" "python3 failed"; exit 1; }
import re, sys
urdf, drv, out = open(sys.argv[1]).read(), open(sys.argv[2]).read(), sys.argv[3]
S = re.S
edits = {
    "nojoint.urdf": re.sub(r'\s*<joint name="l_ankle_roll".*?</joint>', "",
                           re.sub(r'\s*<link name="l_foot">.*?</link>', "", urdf, flags=S), flags=S),
    "axes.urdf": re.sub(r'(name="l_hip_roll".*?<axis xyz=")1 0 0', r"\g<1>0 1 0",
                        re.sub(r'(name="l_hip_pitch".*?<axis xyz=")0 1 0', r"\g<1>1 0 0", urdf,
                               flags=S), flags=S),
    "hipaxes.urdf": re.sub(r'(name="r_hip_pitch".*?<origin xyz=")0 0 0', r"\g<1>0 0 -0.02", urdf, flags=S),
    "ankleaxes.urdf": re.sub(r'(name="l_ankle_roll".*?<origin xyz=")0 0 0', r"\g<1>0.01 0 0", urdf, flags=S),
    "mass.urdf": re.sub(r'(<link name="l_thigh">.*?<mass value=")5', r"\g<1>-5", urdf, flags=S),
    "nolimit.urdf": re.sub(r'(name="r_knee".*?)\s*<limit[^>]*/>', r"\g<1>", urdf, count=1, flags=S),
    "noeffort.urdf": re.sub(r'(name="l_ankle_pitch" type.*?<limit[^>]*?) effort="150"', r"\g<1>", urdf, flags=S),
    "tri.urdf": urdf.replace('ixx="0.5548333333333334"', 'ixx="0.7"'),
    "mirror.urdf": re.sub(r'(name="r_knee".*?<origin xyz=")0 0 -0.3', r"\g<1>0 0 -0.31", urdf, flags=S),
    "trunc.urdf": urdf[: len(urdf) // 2],
    "busload.txt": re.sub(r"drive r_hip_yaw +bus 2", "drive r_hip_yaw bus 1", drv),
    "dupid.txt": re.sub(r"(drive l_knee .*?motor )4 ", r"\g<1>5 ", drv),
    "nodrive.txt": re.sub(r"drive l_knee .*?gains 2000 40\n", "", drv, flags=S),
    "badnum.txt": drv.replace("tilt_limit_rad 0.35", "tilt_limit_rad 0.3x5"),
    "gear.txt": re.sub(r"(drive l_knee .*?gear )1 ", r"\g<1>10 ", drv, flags=S),
    "imuclash.txt": drv.replace("quat_id 0x0A1", "quat_id 0x104"),
    "unknownkey.txt": re.sub(r"(drive l_hip_yaw .*?)gear 1 ", r"\g<1>gearing 1 ", drv, flags=S),
    "nokey.txt": re.sub(r"(drive r_ankle_roll .*?)zero 0 ", r"\g<1>", drv, flags=S),
    "prismatic.urdf": urdf.replace('name="l_knee" type="revolute"', 'name="l_knee" type="prismatic"'),
}
# massless frames on fixed joints, as CAD exporters write them: a root base_link fixed to the
# body, an IMU frame on the body, a toe frame on a foot (accepted, left out of the table); and a
# fixed joint carrying a mass (refused)
frames = ('<link name="base_link"/>\n  <joint name="base_to_body" type="fixed">'
          '<parent link="base_link"/><child link="body"/><origin xyz="0 0 0.66"/></joint>\n'
          '  <link name="imu_link"/>\n  <joint name="imu_joint" type="fixed"><parent link="body"/>'
          '<child link="imu_link"/><origin xyz="0 0 0.3"/></joint>\n'
          '  <link name="l_toe"><visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link>\n'
          '  <joint name="l_toe_joint" type="fixed"><parent link="l_foot"/><child link="l_toe"/>'
          '<origin xyz="0.1 0 -0.11"/></joint>\n</robot>')
edits["frames.urdf"] = urdf.replace("</robot>", frames)
edits["fixedmass.urdf"] = edits["frames.urdf"].replace('<link name="imu_link"/>',
    '<link name="imu_link"><inertial><mass value="0.1"/>'
    '<inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>')
for name, text in edits.items():
    if text == (drv if name.endswith(".txt") else urdf):
        sys.exit("the edit for " + name + " changed nothing")
    open(out + "/" + name, "w").write(text)
EOF

# refused NAME URDF DRIVES WANT...: exit 2, every WANT (a fixed string) in the message, the
# earlier table untouched and no temporary file left
refused() {
  local name=$1 urdf=$2 drv=$3; shift 3
  cp "$tmp/good.c" "$tmp/out.c" 2>/dev/null || : >"$tmp/out.c"
  cp "$tmp/out.c" "$tmp/before.c"
  "$RG" --robot "$urdf" --drives "$drv" -o "$tmp/out.c" 2>"$tmp/err"
  local rc=$? msg
  msg=$(cat "$tmp/err")
  if [ "$rc" -ne 2 ]; then fail "$name" "exit $rc, wanted 2 ($msg)"; return; fi
  for w in "$@"; do
    if ! grep -qF -- "$w" "$tmp/err"; then fail "$name" "message '$msg' lacks '$w'"; return; fi
  done
  if ! cmp -s "$tmp/out.c" "$tmp/before.c" || [ -e "$tmp/out.c.tmp" ]; then
    fail "$name" "the output was touched"; return
  fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name" "more than one line: $msg"; return; fi
  pass "$name refused: $msg"
}

# massless frames on fixed joints change nothing in the table
if "$RG" --robot "$tmp/frames.urdf" --drives "$DRV" -o "$tmp/frames.c" 2>"$tmp/frames.err"; then
  if cmp -s <(tail -n +5 "$tmp/good.c") <(tail -n +5 "$tmp/frames.c"); then
    pass "a massless base_link, IMU and toe frame on fixed joints: the same table"
  else
    fail "massless frames on fixed joints" "the table differs: $(diff <(tail -n +5 "$tmp/good.c") <(tail -n +5 "$tmp/frames.c") | head -4)"
  fi
else
  fail "massless frames on fixed joints" "refused: $(cat "$tmp/frames.err")"
fi

refused "missing joint" \
  "$tmp/nojoint.urdf" \
  "$DRV" "the left leg (from joint l_hip_yaw) has 5 joints" "wants 6"
refused "wrong axis order" \
  "$tmp/axes.urdf" \
  "$DRV" "joint l_hip_roll" "hip roll" "axis (0 1 0), wants (1 0 0)"
refused "non-intersecting hip axes" \
  "$tmp/hipaxes.urdf" \
  "$DRV" "joint r_hip_pitch" "hip axes do not intersect" "0.02 m from joint r_hip_roll"
refused "non-intersecting ankle axes" \
  "$tmp/ankleaxes.urdf" \
  "$DRV" "joint l_ankle_roll" "ankle axes do not intersect"
refused "negative mass" \
  "$tmp/mass.urdf" \
  "$DRV" "link l_thigh" "mass -5 kg is not > 0"
refused "missing limit" \
  "$tmp/nolimit.urdf" \
  "$DRV" "joint r_knee" "no <limit>"
refused "limit without effort" \
  "$tmp/noeffort.urdf" \
  "$DRV" "joint l_ankle_pitch" "<limit> has no effort"
refused "inertia breaking the triangle inequality" \
  "$tmp/tri.urdf" \
  "$DRV" "link body" "triangle inequality"
refused "broken mirror symmetry" \
  "$tmp/mirror.urdf" \
  "$DRV" "joint r_knee" "not the mirror of l_knee"
refused "malformed XML" "$tmp/trunc.urdf" "$DRV" "not well-formed XML: line"
refused "missing URDF" "$tmp/none.urdf" "$DRV" "$tmp/none.urdf" "cannot open the URDF"
refused "missing drive map" "$URDF" "$tmp/none.txt" "$tmp/none.txt" "cannot open the drive map"
refused "bus over 80%" "$URDF" \
  "$tmp/busload.txt" \
  "bus 1 over 80% (joints l_knee, l_ankle_pitch, l_ankle_roll, r_hip_yaw)" "103.4% of 1 Mbit/s"
refused "duplicate motor id on a bus" "$URDF" \
  "$tmp/dupid.txt" \
  "drives l_knee and l_ankle_pitch: both motor id 5 on bus 1"
refused "joint without a drive" "$URDF" \
  "$tmp/nodrive.txt" \
  "joint l_knee: no drive in the drive map"
refused "drive map record with a bad number" "$URDF" \
  "$tmp/badnum.txt" \
  "safety tilt_limit_rad: '0.3x5' is not a number"
refused "a fixed joint carrying a mass" "$tmp/fixedmass.urdf" "$DRV" \
  "joint imu_joint: fixed, carrying link imu_link with a mass" "merge it into its parent's <inertial>"
refused "a prismatic joint" "$tmp/prismatic.urdf" "$DRV" "joint l_knee: type prismatic"
refused "a joint range the drive cannot encode" "$URDF" "$tmp/gear.txt" \
  "drive l_knee: the joint's limits 0..2.2 rad are 0..22 rad at the drive, outside its p range"
refused "an IMU id on a drive's" "$URDF" "$tmp/imuclash.txt" \
  "drive l_knee and the IMU: both use id 0x104 on bus 1"
refused "an unknown key in the drive map" "$URDF" "$tmp/unknownkey.txt" \
  "drive l_hip_yaw: unknown key 'gearing'"
refused "a drive without its zero" "$URDF" "$tmp/nokey.txt" "drive r_ankle_roll: no zero"
