#!/usr/bin/env python3
"""How SUMO's drivers discharge a queue on sifrc's geometry: the headway table of
docs/validation.md ("Discharge headways"), and the start-up lost time l1 and extension e it
gives in whole seconds.

It builds a day of heavy constant demand on every approach (every through lane queues through
each red), exports it with `sifrc export-sumo --plan G` (the paper's geometry: three 300-m
lanes, 4-s yellow, no all-red) and runs SUMO 1.28 on it. From the stop-line loops
(`stopline.xml`, 1 m before the stop line) it takes the time each vehicle's rear leaves the loop
(the HCM measures headways as the rear axle crosses the stop line) and from the exported signal
program each lane's green onsets and ends. Per lane and green, h_1 is the first crossing's time
after green onset and h_k the k-th crossing's time after the (k-1)-th; a green counts when its
first ten vehicles cross back to back (every h_k under 4 s, the first within 6 s: a standing
queue, not arrivals). The saturation headway h_s is the mean of h_5..h_10 over those greens, the
start-up lost time l1 = sum over k = 1..4 of (h_k - h_s) (HCM), and the extension e = the mean
number of vehicles that cross after the green ends (in the yellow) in greens saturated to their
end (a crossing in its last 3 s, and a queue that the next green starts from), times h_s.

Left-turners in the junction: loops 1 m into every outgoing lane give when each vehicle left
the junction; a left-turner that entered it (left lane L's stop-line loop) during a green and
left it after the green ended waited inside and cleared in the yellow or the red (SUMO's
sneakers). The table counts them per green of each lane L in which some left-turner entered
the junction (in a locked-up junction none does, and those greens say nothing).

Usage: python3 scripts/discharge-sumo.py [--sifrc target/release/sifrc] [--green 56]
         [--flow 700] [--seeds 3] [--out results/discharge]
Writes OUT/discharge.md (the table) and OUT/discharge.json. Needs `sumo` on the PATH.
"""

import argparse
import json
import os
import statistics
import sys
import xml.etree.ElementTree as ET

from sumo_runs import run, stop_line_leaves
from sumo_scenario import approach_tables

CYCLE, YELLOW, PERIODS = 120, 4, 4
LEFT_SHARE, RIGHT_SHARE = 0.05, 0.15
LANES = {0: "R (rights and throughs)", 1: "M (throughs)"}
MAX_HEADWAY_S, MAX_FIRST_S = 4.0, 6.0


def scenario(flow):
    """An hour of `flow` vehicles per 15 min on every approach."""
    text = f"""name = "discharge"
start = "06:00"
period_s = 900
segments = ["06:00"]

[signal]
cycle_s = {CYCLE}
yellow_s = {YELLOW}
min_green_s = 5

[plant]
saturation_headway_s = 2
left_gap_s = 1
sneakers = 2
vehicle_spacing_m = 7
detector_distance_m = 150

[arrivals]
headways = "poisson"
"""
    return text + approach_tables((name, LEFT_SHARE, RIGHT_SHARE, [flow] * PERIODS) for name in "NESW")


def signal_times(folder):
    """Per incoming lane ("in_N_1"), its green intervals [(onset, end)] from the exported program."""
    links = {}
    for c in ET.parse(os.path.join(folder, "sifrc.net.xml")).getroot().iter("connection"):
        if c.get("tl") and c.get("from", "").startswith("in_"):
            links.setdefault(f"{c.get('from')}_{c.get('fromLane')}", set()).add(int(c.get("linkIndex")))
    logic = ET.parse(os.path.join(folder, "sifrc.tll.xml")).getroot().find("tlLogic")
    t = float(logic.get("offset", 0))
    phases = []
    for p in logic.iter("phase"):
        phases.append((t, float(p.get("duration")), p.get("state")))
        t += float(p.get("duration"))
    greens = {}
    for lane, idx in links.items():
        open_at = None
        for start, duration, state in phases:
            green = any(state[i] in "Gg" for i in idx)
            if green and open_at is None:
                open_at = start
            if not green and open_at is not None:
                greens.setdefault(lane, []).append((open_at, start))
                open_at = None
    return greens


def add_exit_loops(folder):
    """A loop 1 m into every outgoing lane (exits.xml): when each vehicle left the junction."""
    path = os.path.join(folder, "sifrc.add.xml")
    with open(path) as f:
        text = f.read()
    loops = "".join(f'    <instantInductionLoop id="exit_{d}_{k}" lane="out_{d}_{k}" pos="1" file="exits.xml"/>\n'
                    for d in "NESW" for k in range(3))
    with open(path, "w") as f:
        f.write(text.replace("</additional>", loops + "</additional>"))


def crossings(folder):
    """Per lane, the sorted times at which a vehicle's rear left its stop-line loop."""
    out = {}
    for lane, t, _ in stop_line_leaves(folder):
        out.setdefault(lane, []).append(t)
    return {lane: sorted(ts) for lane, ts in out.items()}


def left_turners_in_junction(folder):
    """Per green of a lane L in which a left-turner entered the junction: those that left the
    junction after it ended (waiting inside, they clear in the yellow or the red)."""
    lefts = {v.get("id") for v in ET.parse(os.path.join(folder, "sifrc.rou.xml")).getroot().iter("vehicle")
             if v.get("route").endswith("_left")}
    exits = {}
    for e in ET.parse(os.path.join(folder, "exits.xml")).getroot().iter("instantOut"):
        if e.get("state") == "enter":
            exits.setdefault(e.get("vehID"), float(e.get("time")))
    entered = {}
    for lane, t, vid in stop_line_leaves(folder):
        if vid in lefts and lane.endswith("_2"):
            entered.setdefault(lane, []).append((t, exits.get(vid, float("inf"))))
    per_green = []
    for lane, intervals in signal_times(folder).items():
        if not lane.endswith("_2"):
            continue
        for onset, end in intervals:
            inside = [(t, out) for t, out in entered.get(lane, []) if onset <= t < end]
            if inside:  # a left-turner moved in this green (none does in a locked-up junction)
                per_green.append(sum(1 for _, out in inside if out >= end))
    return per_green


def measure(folder):
    """(per lane index: the h_1..h_10 of every queued green; vehicles crossing in each saturated yellow)."""
    greens, crossed = signal_times(folder), crossings(folder)
    headways = {k: [] for k in LANES}
    in_yellow = {k: [] for k in LANES}
    for lane, intervals in greens.items():
        k = int(lane.rsplit("_", 1)[1])
        if k not in LANES:
            continue
        times = crossed.get(lane, [])
        queued = [any(onset <= t < onset + MAX_FIRST_S for t in times) for onset, _ in intervals]
        for j, (onset, end) in enumerate(intervals):
            during = [t for t in times if onset <= t < end]
            first = during[:10]
            if len(first) == 10:
                h = [first[0] - onset] + [b - a for a, b in zip(first, first[1:])]
                if h[0] < MAX_FIRST_S and max(h[1:]) < MAX_HEADWAY_S:
                    headways[k].append(h)
            # Saturated to its end: crossing until its last 3 s, and a queue left for the next
            # green; whatever crossed in its yellow (none included) counts.
            if during and during[-1] >= end - 3.0 and j + 1 < len(intervals) and queued[j + 1]:
                in_yellow[k].append(sum(1 for t in times if end <= t < end + YELLOW))
    return headways, in_yellow


def fit(headways, in_yellow):
    rows = [statistics.mean(h[i] for h in headways) for i in range(10)]
    h_s = statistics.mean(rows[4:10])
    l1 = sum(rows[i] - h_s for i in range(4))
    n_yellow = statistics.mean(in_yellow) if in_yellow else 0.0
    return {"greens": len(headways), "headways": rows, "saturation_headway_s": h_s,
            "start_up_lost_s": l1, "saturated_yellows": len(in_yellow),
            "vehicles_in_yellow": n_yellow, "extension_s": n_yellow * h_s}


def table(fits):
    lines = ["| vehicle k | " + " | ".join(f"lane {LANES[k]}" for k in fits) + " |",
             "|---|" + "---|" * len(fits)]
    for i in range(10):
        lines.append(f"| h_{i + 1} | " + " | ".join(f"{f['headways'][i]:.2f}" for f in fits.values()) + " |")
    for key, label in [("greens", "queued greens"), ("saturation_headway_s", "h_s = mean h_5..h_10 (s)"),
                       ("start_up_lost_s", "l1 = sum (h_k - h_s), k <= 4 (s)"),
                       ("saturated_yellows", "saturated greens' yellows"),
                       ("vehicles_in_yellow", "vehicles crossing in the yellow"),
                       ("extension_s", "e = those x h_s (s)")]:
        fmt = (lambda v: str(v)) if isinstance(next(iter(fits.values()))[key], int) else (lambda v: f"{v:.2f}")
        lines.append(f"| {label} | " + " | ".join(fmt(f[key]) for f in fits.values()) + " |")
    return "\n".join(lines) + "\n"


def sneaker_table(per_green):
    """How many left-turners cleared from inside the junction after each green of a lane L."""
    n = len(per_green)
    lines = ["| left-turners clearing after the green | greens with a left-turner | share |", "|---|---|---|"]
    for k in range(max(per_green) + 1):
        count = sum(1 for x in per_green if x == k)
        lines.append(f"| {k} | {count} | {100 * count / n:.1f} % |")
    lines.append(f"| mean | {n} | {statistics.mean(per_green):.2f} per green |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sifrc", default="target/release/sifrc")
    ap.add_argument("--green", type=int, default=56, help="phase A's green of the fixed plan (s)")
    ap.add_argument("--flow", type=int, default=700, help="vehicles per 15 min on every approach")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", default="results/discharge")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    toml = os.path.join(args.out, "discharge.toml")
    with open(toml, "w") as f:
        f.write(scenario(args.flow))
    headways, in_yellow = {k: [] for k in LANES}, {k: [] for k in LANES}
    sneakers = []
    for seed in range(1, args.seeds + 1):
        folder = os.path.join(args.out, f"seed-{seed}")
        run([args.sifrc, "export-sumo", "-c", toml, "--plan", str(args.green), "--seed", str(seed),
             "--backend", "cpu", "--tail-s", "0", "--out", folder])
        add_exit_loops(folder)
        run(["sumo", "-c", "sifrc.sumocfg", "--no-step-log", "--no-warnings"], cwd=folder)
        h, y = measure(folder)
        sneakers += left_turners_in_junction(folder)
        for k in LANES:
            headways[k] += h[k]
            in_yellow[k] += y[k]
        print(f"seed {seed}: " + ", ".join(f"lane {k}: {len(h[k])} queued greens" for k in LANES), flush=True)
    if not all(headways.values()):
        sys.exit("discharge-sumo: no green with ten queued vehicles on some lane; raise --flow")
    fits = {k: fit(headways[k], in_yellow[k]) for k in LANES}
    md = table(fits) + "\n" + sneaker_table(sneakers)
    with open(os.path.join(args.out, "discharge.md"), "w") as f:
        f.write(md)
    with open(os.path.join(args.out, "discharge.json"), "w") as f:
        json.dump({"green_s": args.green, "flow_per_15min": args.flow, "seeds": args.seeds,
                   "lanes": {LANES[k]: v for k, v in fits.items()},
                   "left_turners_clearing_after_green": sneakers}, f, indent=1)
    print(md)


if __name__ == "__main__":
    main()
