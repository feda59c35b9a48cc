<?xml version="1.0" encoding="UTF-8"?>
<!-- arcloc skew_t edges: one 3.5 m lane per direction; major road W-K-E 40 mph (priority 3),
     minor road S-K 35 mph (priority 2). -->
<edges>
    <edge id="W_in" from="W" to="K" priority="3" numLanes="1" speed="17.88" width="3.50"/>
    <edge id="K_W" from="K" to="W" priority="3" numLanes="1" speed="17.88" width="3.50"/>
    <edge id="E_in" from="E" to="K" priority="3" numLanes="1" speed="17.88" width="3.50"/>
    <edge id="K_E" from="K" to="E" priority="3" numLanes="1" speed="17.88" width="3.50"/>
    <edge id="S_in" from="S" to="K" priority="2" numLanes="1" speed="15.65" width="3.50"/>
    <edge id="K_S" from="K" to="S" priority="2" numLanes="1" speed="15.65" width="3.50"/>
</edges>
