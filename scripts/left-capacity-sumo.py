#!/usr/bin/env python3
"""The permitted-left capacity of SUMO's drivers against the plant's, on a grid of opposing
flows: the table of docs/validation.md ("The permitted-left capacity in SUMO"), and the gap
settings of the plant that come closest to it.

Approach N carries left-turners only, 1500 veh/h, so that its lane L always queues; approach S
carries throughs only at the opposing flow v_o (Poisson, its three lanes); E and W carry none.
The paper's geometry and plan (three 300-m lanes, 120-s cycle, phase A's green 56 s, 4-s
yellow, no all-red). Per v_o and seed, `sifrc export-sumo --plan 56` writes the vehicles for
SUMO 1.28, whose stop-line loops (`stopline.xml`) give each left-turner's crossing, and
`sifrc simulate --plan 56` runs the plant on the same vehicles under each setting of the grid
(`critical_gap_s`, `follow_up_s`, `left_gap_s`, `sneakers`), whose periods.csv gives lane 1L's
departures. Both count the left-turners that cross from the second period to the end of the
arrivals (the first fills lane L). The fit is the setting with the least mean absolute
relative error over the grid of v_o; the table shows the five best and the setting of `--config`
(default: the realistic scenario's).

Usage: python3 scripts/left-capacity-sumo.py [--sifrc target/release/sifrc] [--seeds 3] [--opposing 200,...]
         [--config configs/abshar-realistic.toml] [--out results/left-capacity]
Writes OUT/left-capacity.md and OUT/left-capacity.json. Needs `sumo` on the PATH.
"""

import argparse
import csv
import itertools
import json
import os
import statistics
import sys

from sumo_runs import run, stop_line_leaves
from sumo_scenario import approach_tables, read_config

OPPOSING = "200,400,600,900,1200"  # veh/h on approach S
LEFTS_PER_H, PERIODS, PERIOD_S, GREEN = 1500, 8, 900, 56
GRID = {"critical_gap_s": [3, 4, 5], "follow_up_s": [2, 3, 4], "left_gap_s": [1, 2, 3], "sneakers": [1, 2]}


def scenario(opposing, plant):
    """Two hours of left-turners on N against `opposing` veh/h of throughs on S, with the
    plant settings `plant` (a dict of GRID's keys)."""
    text = f"""name = "left-capacity"
start = "06:00"
period_s = {PERIOD_S}
segments = ["06:00"]

[signal]
cycle_s = 120
yellow_s = 4
min_green_s = 5

[plant]
saturation_headway_s = 2
vehicle_spacing_m = 7
detector_distance_m = 150
lane_choice = "shortest"
""" + "".join(f"{k} = {v}\n" for k, v in plant.items()) + """
[arrivals]
headways = "poisson"
"""
    per_period = lambda per_h: [round(per_h * PERIOD_S / 3600)] * PERIODS
    return text + approach_tables([("N", 1.0, 0.0, per_period(LEFTS_PER_H)), ("E", 0.0, 0.0, [0] * PERIODS),
                                   ("S", 0.0, 0.0, per_period(opposing)), ("W", 0.0, 0.0, [0] * PERIODS)])


def per_hour(count):
    return count / ((PERIODS - 1) * PERIOD_S / 3600)


def sumo_capacity(sifrc, folder, toml, seed):
    """SUMO's left-turners per hour crossing lane N-L's stop line after the first period."""
    run([sifrc, "export-sumo", "-c", toml, "--plan", str(GREEN), "--seed", str(seed), "--backend", "cpu",
         "--tail-s", "0", "--out", folder])
    run(["sumo", "-c", "sifrc.sumocfg", "--no-step-log", "--no-warnings"], cwd=folder)
    end = PERIODS * PERIOD_S
    return per_hour(sum(1 for lane, t, _ in stop_line_leaves(folder) if lane == "in_N_2" and PERIOD_S <= t < end))


def plant_capacity(sifrc, folder, toml, seed):
    """The plant's left-turners per hour leaving lane 1L after the first period."""
    run([sifrc, "simulate", "-c", toml, "--plan", str(GREEN), "--seed", str(seed), "--backend", "cpu",
         "--out", folder])
    with open(os.path.join(folder, "periods.csv")) as f:
        return per_hour(sum(int(r["departed_1L"]) for r in csv.DictReader(f) if int(r["period"]) >= 1))


def write_toml(path, opposing, plant):
    with open(path, "w") as f:
        f.write(scenario(opposing, plant))
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sifrc", default="target/release/sifrc")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--opposing", default=OPPOSING, help=f"opposing flows, veh/h [default: {OPPOSING}]")
    ap.add_argument("--config", default="configs/abshar-realistic.toml",
                    help="scenario whose gap settings the table shows beside the best")
    ap.add_argument("--out", default="results/left-capacity")
    args = ap.parse_args()
    plant = read_config(args.config).get("plant", {})
    if any(k not in plant for k in GRID):
        sys.exit(f"left-capacity-sumo: {args.config}: [plant] must set each of {', '.join(GRID)}")
    shipped = {k: plant[k] for k in GRID}
    os.makedirs(args.out, exist_ok=True)
    seeds = range(1, args.seeds + 1)
    try:
        opposing = [int(v) for v in args.opposing.split(",")]
    except ValueError:
        sys.exit(f"left-capacity-sumo: --opposing {args.opposing}: expected flows in veh/h, such as 200,1200")
    settings = [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]
    if shipped not in settings:
        settings.append(shipped)
    sumo, plant = {}, {}
    for v in opposing:
        toml = write_toml(os.path.join(args.out, f"opposing-{v}.toml"), v, settings[0])
        sumo[v] = statistics.mean(sumo_capacity(args.sifrc, os.path.join(args.out, f"opposing-{v}-seed-{s}"), toml, s)
                                  for s in seeds)
        for i, setting in enumerate(settings):
            toml = write_toml(os.path.join(args.out, "plant.toml"), v, setting)
            plant[(i, v)] = statistics.mean(plant_capacity(args.sifrc, os.path.join(args.out, "plant"), toml, s)
                                            for s in seeds)
        print(f"v_o = {v} veh/h: SUMO {sumo[v]:.0f} left-turners/h", flush=True)
    error = {i: statistics.mean(abs(plant[(i, v)] / sumo[v] - 1) for v in opposing) for i in range(len(settings))}
    ranked = sorted(error, key=error.get)
    label = lambda s: f"c = {s['critical_gap_s']}, f = {s['follow_up_s']}, gap {s['left_gap_s']}, sneakers {s['sneakers']}"
    shown = ranked[:5] + [i for i in [settings.index(shipped)] if i not in ranked[:5]]
    name = lambda i: label(settings[i]) + (f" ({os.path.basename(args.config)})" if settings[i] == shipped else "")
    lines = ["| v_o (veh/h) | SUMO | " + " | ".join(name(i) for i in shown) + " |",
             "|---|---|" + "---|" * len(shown)]
    for v in opposing:
        lines.append(f"| {v} | {sumo[v]:.0f} | " + " | ".join(f"{plant[(i, v)]:.0f}" for i in shown) + " |")
    lines.append("| mean abs. error | | " + " | ".join(f"{100 * error[i]:.1f} %" for i in shown) + " |")
    md = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "left-capacity.md"), "w") as f:
        f.write(md)
    with open(os.path.join(args.out, "left-capacity.json"), "w") as f:
        json.dump({"seeds": args.seeds, "sumo": sumo,
                   "plant": [{**settings[i], "capacity": {v: plant[(i, v)] for v in opposing},
                              "mean_abs_error": error[i]} for i in ranked]}, f, indent=1)
    print(md)


if __name__ == "__main__":
    main()
