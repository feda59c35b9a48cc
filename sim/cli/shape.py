"""``arcloc shape <geometry> --from LANE --to LANE``: write an arc tangent to both lane ends as
the junction lane's ``shape`` into the geometry's ``.con.xml``."""

from __future__ import annotations

import argparse
import math

from sim.errors import ConfigError, display_path


def add_parsers(sub: argparse._SubParsersAction) -> None:
    shape = sub.add_parser("shape", help="write a junction lane's shape: an arc tangent to "
                           "both lane ends, into the geometry's .con.xml")
    shape.add_argument("geometry", help="the geometry folder's name")
    shape.add_argument("--from", dest="from_lane", required=True, metavar="LANE",
                       help="the lane arriving at the junction, <edge>_<index>")
    shape.add_argument("--to", dest="to_lane", required=True, metavar="LANE",
                       help="the lane leaving it, <edge>_<index>")
    shape.add_argument("--spacing", type=float, default=0.5, metavar="M",
                       help="shape point spacing [m] (default 0.5)")
    shape.set_defaults(handler=cmd_shape)


def cmd_shape(args: argparse.Namespace) -> int:
    from sim.scenario import loading
    from sim.scenario.junction_shape import shape_connection
    from sim.scenario.new import NAME

    if not 0.05 <= args.spacing <= 5.0:
        raise ConfigError("arcloc shape", "--spacing", f"must lie in 0.05..5 m, got "
                          f"{args.spacing:g}")
    root = args.scenarios_dir or loading.default_scenarios_root()
    known = sorted(p.parent.name for p in root.glob(f"*/{loading.GEOMETRY_FILE}"))
    if not NAME.match(args.geometry) or args.geometry not in known:
        raise ConfigError(root, "geometry", f"no geometry {args.geometry!r}; known: "
                          f"{', '.join(known)}")
    r = shape_connection(root / args.geometry, args.from_lane, args.to_lane, args.spacing)
    what = "wrote" if r.changed else "unchanged"
    arc = r.arc
    if math.isinf(arc.radius_m):
        form = "a straight line (the lane ends are aligned)"
    else:
        form = (f"{abs(arc.turn_deg):.1f} deg {'left' if arc.turn_deg > 0 else 'right'}, arc R "
                f"{arc.radius_m:.2f} m, straight {arc.straight_before_m:.2f} m before and "
                f"{arc.straight_after_m:.2f} m after")
    print(f"{what} {display_path(r.con_file)}: {args.from_lane} -> {args.to_lane}: {form}, "
          f"{len(arc.points)} points; on the rebuilt net "
          f"({', '.join(r.junction_lanes) or 'no junction lane'}) it lies within "
          f"{r.deviation_m:.3f} m of the arc, whose ends are the lane ends, tangent")
    return 0
