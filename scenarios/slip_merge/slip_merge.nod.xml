<?xml version="1.0" encoding="UTF-8"?>
<!-- arcloc slip_merge (slip_lane's nodes; E_out1 has three lanes, see the edges): four-arm priority intersection C of two 45 mph, 2+2-lane arterials (as four_way)
     with a channelized free-flow right turn for the northbound approach. The slip lane leaves the
     rightmost northbound lane at node D, 90.8 m before C, and rejoins the eastbound cross road at
     node M, 54.2 m east of C, as an added third lane. Its centre line is a variable-curvature
     right turn of 90 deg: clothoid to R 200 m, arc R 200 m, clothoid to R 20 m, arc R 20 m,
     clothoid to R 60 m, arc R 60 m, clothoid to straight (113.7 m). Metric coordinates [m], x east,
     y north, C at the origin; north-south is the major road. -->
<nodes>
    <location netOffset="0.00,0.00" convBoundary="-410.00,-410.00,410.00,410.00" origBoundary="-10000,-10000,10000,10000" projParameter="+proj=tmerc +lat_0=40.0006 +lon_0=-82.991 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>
    <node id="C" x="0.00" y="0.00" type="priority" radius="14.0"/>
    <node id="D" x="0.00" y="-90.830" type="priority"/>
    <node id="M" x="54.218" y="0.00" type="priority"/>
    <node id="S" x="0.00" y="-400.00" type="dead_end"/>
    <node id="N" x="0.00" y="400.00" type="dead_end"/>
    <node id="E" x="400.00" y="0.00" type="dead_end"/>
    <node id="W" x="-400.00" y="0.00" type="dead_end"/>
</nodes>
