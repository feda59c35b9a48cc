<?xml version="1.0" encoding="UTF-8"?>
<!-- arcloc slip_merge connections (slip_lane's, with E_out1 lane i -> E_out2 lane i: the slip lane
     merges into lane 0). At C: lane 0 serves straight (+ right, except northbound whose right
     turn is the slip lane), lane 1 straight + left; no U-turns. The diverge (S_in1 lane 0 -> slip) and
     the merge (slip -> E_out2 lane 0) carry explicit internal-lane shapes (points every 0.5 m) cut
     from the slip-lane design centre line between the netconvert lane ends (regenerate if the edges
     change). -->
<connections>
    <connection from="S_in1" to="S_in2" fromLane="0" toLane="0"/>  <!-- continue -->
    <connection from="S_in1" to="S_in2" fromLane="1" toLane="1"/>  <!-- continue -->
    <connection from="S_in1" to="slip" fromLane="0" toLane="0"
                shape="5.400,-94.830 5.400,-94.330 5.400,-93.830 5.400,-93.330 5.400,-92.830 5.400,-92.330 5.400,-91.830 5.400,-91.330 5.400,-90.830 5.400,-90.330 5.400,-89.830 5.400,-89.330 5.400,-88.830 5.400,-88.330 5.401,-87.830 5.401,-87.330 5.400,-86.830"/>  <!-- diverge into the slip lane -->
    <connection from="slip" to="E_out2" fromLane="0" toLane="0"
                shape="52.720,-9.000 53.220,-9.000 53.720,-9.000 54.220,-9.000 54.720,-9.000 55.220,-9.000 55.720,-9.000"/>  <!-- slip lane merges into lane 0 (yields) -->
    <connection from="E_out1" to="E_out2" fromLane="0" toLane="0"/>  <!-- the lane the slip merges into -->
    <connection from="E_out1" to="E_out2" fromLane="1" toLane="1"/>  <!-- continue -->
    <connection from="E_out1" to="E_out2" fromLane="2" toLane="2"/>  <!-- continue -->
    <connection from="S_in2" to="N_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="S_in2" to="N_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="S_in2" to="W_out" fromLane="1" toLane="1"/>  <!-- left -->
    <connection from="E_in" to="N_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="E_in" to="W_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="E_in" to="W_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="E_in" to="S_out" fromLane="1" toLane="1"/>  <!-- left -->
    <connection from="N_in" to="W_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="N_in" to="S_out" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="N_in" to="S_out" fromLane="1" toLane="1"/>  <!-- straight -->
    <connection from="N_in" to="E_out1" fromLane="1" toLane="2"/>  <!-- left -->
    <connection from="W_in" to="S_out" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="W_in" to="E_out1" fromLane="0" toLane="0"/>  <!-- straight -->
    <connection from="W_in" to="E_out1" fromLane="0" toLane="1"/>  <!-- straight -->
    <connection from="W_in" to="E_out1" fromLane="1" toLane="2"/>  <!-- straight -->
    <connection from="W_in" to="N_out" fromLane="1" toLane="1"/>  <!-- left -->
</connections>
