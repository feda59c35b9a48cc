"""``arcloc route <geometry>/<maneuver>``: the maneuver's route on the built net — edge path, each
lane's [start, end] in route metres, junction lanes, bends with their tightest radius and safe
speed, and suggested maneuver/outage/run positions. Needs only the maneuver's ``[route]``."""

from __future__ import annotations

import argparse
import json

from sim.errors import ConfigError


def add_parsers(sub: argparse._SubParsersAction) -> None:
    route = sub.add_parser("route", help="show a maneuver's route on the built net (lanes in "
                           "route metres, bends, safe speeds, suggested positions)")
    route.add_argument("names", nargs="+", metavar="SCENARIO",
                       help="<geometry>/<maneuver> or <geometry> (all its maneuvers)")
    route.add_argument("--json", action="store_true", help="machine-readable output")
    route.add_argument("--lateral-accel", type=float, default=None, metavar="M_S2",
                       help="lateral acceleration of the safe speeds [m/s^2] (default 2.5)")
    route.set_defaults(handler=cmd_route)


def cmd_route(args: argparse.Namespace) -> int:
    from sim.scenario import loading
    from sim.scenario.curvature import SAFE_LATERAL_ACCEL_MPS2
    from sim.scenario.route_report import format_report, route_report

    accel = SAFE_LATERAL_ACCEL_MPS2 if args.lateral_accel is None else args.lateral_accel
    if not 0.1 <= accel <= 15.0:
        raise ConfigError("arcloc route", "--lateral-accel", f"must lie in 0.1..15 m/s^2, got "
                          f"{accel:g}")
    root = args.scenarios_dir or loading.default_scenarios_root()
    available = loading.discover(root)
    if not available:
        raise ConfigError(root, "", "no scenarios found (expected <geometry>/geometry.toml)")
    names = [n for name in args.names for n in loading.named(name, available, root)]
    reports = {}
    for name in names:
        built, depart = loading.load_maneuver_route(available[name])
        reports[name] = route_report(built, depart, accel)
    if args.json:
        print(json.dumps(reports if len(reports) > 1 else reports[names[0]], indent=1))
    else:
        print("\n\n".join(format_report(n, r) for n, r in reports.items()))
    return 0
