# Pictures from a SIL log's CSV files (plot_log.sh sets csv, out, walk, truth, joints).
set datafile separator ","
set terminal pngcairo size 1200,900 font ",10" noenhanced
W = csv."/STRIDE_WALK.csv"
T = csv."/STRIDE_SIM_TRUTH.csv"
J = csv."/STRIDE_JOINTS.csv"

# ---- top view ---------------------------------------------------------------------------
set output out."/log_top.png"
set title "Top view: COM, pelvis and footholds"
set xlabel "x [m]"; set ylabel "y [m]"
set size ratio -1
set key outside right
set grid
cmd = ""
if (walk) { cmd = cmd."W using (column('com_pattern_m_0')):(column('com_pattern_m_1')) with lines lw 2 lc rgb '#1f77b4' title 'pattern COM', " }
if (walk) { cmd = cmd."W using (column('com_est_m_0')):(column('com_est_m_1')) with lines lc rgb '#2ca02c' title 'estimated COM', " }
if (truth) { cmd = cmd."T using (column('com_m_0')):(column('com_m_1')) with lines lc rgb '#d62728' title 'simulated COM', " }
if (truth) { cmd = cmd."T using (column('pelvis_m_0')):(column('pelvis_m_1')) with lines dt 2 lc rgb '#9467bd' title 'pelvis', " }
cmd = cmd."csv.'/planned.dat' using 1:($3 >= 0 ? $2 : 1/0) with points pt 4 ps 2 lc rgb 'black' title 'planned footholds', "
cmd = cmd."csv.'/placed.dat' using 1:($3 >= 0 ? $2 : 1/0) with points pt 2 ps 1.5 lc rgb '#ff7f0e' title 'placed footholds'"
eval "plot ".cmd
unset size

# ---- x and y against time -------------------------------------------------------------------
set output out."/log_xy.png"
set size noratio
set multiplot layout 2,2 title "COM position and velocity against time"
set key inside top left
set xlabel "t [s]"
do for [ax = 0:1] {
    name = ax == 0 ? "x" : "y"
    set title name." position"; set ylabel name." [m]"
    cmd = ""
    if (walk) { cmd = cmd."W using (column('t_s')):(column('com_pattern_m_".ax."')) with lines lw 2 title 'pattern', " }
    if (walk) { cmd = cmd."W using (column('t_s')):(column('com_est_m_".ax."')) with lines title 'estimated', " }
    if (truth) { cmd = cmd."T using (column('t_s')):(column('com_m_".ax."')) with lines title 'simulated', " }
    if (truth) { cmd = cmd."T using (column('t_s')):(column('pelvis_m_".ax."')) with lines dt 2 title 'pelvis', " }
    if (strlen(cmd) == 0) { cmd = "0 notitle, " }
    eval "plot ".cmd[1:strlen(cmd)-2]
    set title name." velocity"; set ylabel "v".name." [m/s]"
    cmd = ""
    if (walk) { cmd = cmd."W using (column('t_s')):(column('com_vel_pattern_mps_".ax."')) with lines lw 2 title 'pattern', " }
    if (walk) { cmd = cmd."W using (column('t_s')):(column('com_vel_est_mps_".ax."')) with lines title 'estimated', " }
    if (truth) { cmd = cmd."T using (column('t_s')):(column('com_vel_mps_".ax."')) with lines title 'simulated', " }
    if (strlen(cmd) == 0) { cmd = "0 notitle, " }
    eval "plot ".cmd[1:strlen(cmd)-2]
}
unset multiplot

# ---- joints -----------------------------------------------------------------------------
if (joints) {
    set output out."/log_joints.png"
    set multiplot layout 2,1 title "Joint angles and torques (measured)"
    set key outside right
    names = "l_hip_yaw l_hip_roll l_hip_pitch l_knee l_ank_pitch l_ank_roll r_hip_yaw r_hip_roll r_hip_pitch r_knee r_ank_pitch r_ank_roll"
    set title "angles"; set ylabel "q [rad]"; set xlabel "t [s]"
    plot for [j = 0:11] J using (column('t_s')):(column('q_rad_'.j)) every 5 with lines title word(names, j + 1)
    set title "torques"; set ylabel "tau [Nm]"
    plot for [j = 0:11] J using (column('t_s')):(column('tau_Nm_'.j)) every 5 with lines title word(names, j + 1)
    unset multiplot
}
