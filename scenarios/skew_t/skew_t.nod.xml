<?xml version="1.0" encoding="UTF-8"?>
<!-- arcloc skew_t (worked example of a new geometry, not a paper scenario): a skewed T. The
     minor road arrives from the south-south-west heading 70 deg (20 deg off north) and meets the
     east-west major road at K; turning left onto it westbound is a 110 deg turn. K's corner
     radius (12 m) makes the junction large enough for a drivable turn; its junction lane is the
     arc written by arcloc shape from lane S_in_0 to K_W_0 (skew_t.con.xml).
     Metric coordinates [m], x east, y north, K at the origin. -->
<nodes>
    <location netOffset="0.00,0.00" convBoundary="-400.00,-400.00,400.00,400.00" origBoundary="-10000,-10000,10000,10000" projParameter="+proj=tmerc +lat_0=39.9738 +lon_0=-82.9985 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>
    <node id="K" x="0.00" y="0.00" type="priority" radius="12"/>
    <node id="W" x="-400.00" y="0.00" type="dead_end"/>
    <node id="E" x="400.00" y="0.00" type="dead_end"/>
    <node id="S" x="-136.808" y="-375.877" type="dead_end"/>
</nodes>
