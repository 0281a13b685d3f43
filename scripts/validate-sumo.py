#!/usr/bin/env python3
"""sifrc against Eclipse SUMO on a grid of fixed splits: the validation of docs/validation.md.

Each demand state (constant flows for half an hour, then half an hour with no arrivals) is a
scenario made from --config (its signal, plant, detector, arrival and crosswalk settings,
with the state's demand, at a 120-s cycle; default configs/abshar-realistic.toml). For every
state, every seed and every phase-A green of the grid that the state's minimum and pedestrian
greens allow, it runs `sifrc simulate --plan G` and
SUMO on `sifrc export-sumo --plan G` (the very vehicles sifrc simulated, same arrival times
and movements), and prints per state: both optima, Spearman's rho of the two mean delay
curves, the regret (SUMO's delay at sifrc's optimum over SUMO's best), the delay level ratio,
the lane-L queue area of both and the share of through vehicles that use lane L.

Measures, over the same window (the demand, then the clearing periods). sifrc: the area under its vertical queues (veh·h). SUMO: per vehicle timeLoss plus
departDelay (the time it could not yet enter the network), from tripinfo.xml; lane L's area
is the timeLoss that SUMO's lane data counts on the four approaches' lane L (in_X_2). Means
over seeds first, then the comparison. SUMO runs are cached under OUT/sumo, per state under
the hash of SUMO's side of its scenario, so rerunning after a change of the plant settings
re-simulates sifrc alone.

Usage: python3 scripts/validate-sumo.py [--sifrc target/release/sifrc] [--config FILE]
         [--seeds 5] [--greens 8:104:8] [--states light,balanced,...] [--jobs N]
         [--out results/validation]
         [--plant key=value ...]   (extra [plant] settings for sifrc's side, as TOML values,
                                    e.g. critical_gap_s=4 'lane_choice="shared"')
Needs `sumo` and `netconvert` on the PATH (pip install eclipse-sumo==1.28.0).
"""

import argparse
import concurrent.futures as futures
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import hashlib
import re
import tomllib
import xml.etree.ElementTree as ET

import sumo_runs
from sumo_runs import SUMO_ARGS, outcome
from sumo_scenario import approach_tables, dumps, read_config, toml_value, with_state

with open(sumo_runs.__file__) as f:
    RUNS_SOURCE = f.read()
PERIOD_S = 900
DEMAND_PERIODS = 2  # half an hour of constant demand
CLEAR_PERIODS = 2  # then half an hour with no arrivals: both count every vehicle's delay to the end
CYCLE = 120
SATURATION_VEH_H = 1800

# name: (vehicles per 15 min per approach N, E, S, W; left share per approach; right share)
STATES = {
    "light": ([120, 80, 120, 80], [0.10] * 4, 0.15),
    "balanced": ([220, 220, 220, 220], [0.10] * 4, 0.15),
    "major-minor": ([320, 140, 320, 140], [0.10] * 4, 0.15),
    "asymmetric": ([300, 180, 200, 120], [0.12, 0.10, 0.15, 0.08], 0.15),
    "heavy-lefts": ([260, 120, 260, 120], [0.25, 0.10, 0.25, 0.10], 0.10),
    "one-phase": ([380, 80, 380, 80], [0.08] * 4, 0.15),
    "near-capacity": ([340, 250, 340, 250], [0.08] * 4, 0.15),
    "oversaturated": ([420, 320, 420, 320], [0.10] * 4, 0.15),
}


def scenario_toml(name, config, plant):
    """The state's scenario: the config's signal, plant, detector, controller, arrival and
    crosswalk settings (with `plant` over its [plant]), the state's demand, at CYCLE."""
    flows, lefts, right = STATES[name]
    top = {"name": f"validation-{name}", "start": "06:00", "period_s": PERIOD_S, "segments": ["06:00"]}
    doc = with_state(config, top, {"cycle_s": CYCLE}, plant)
    counts = lambda flow: [flow] * DEMAND_PERIODS + [0] * CLEAR_PERIODS
    return dumps(doc) + approach_tables((n, left, right, counts(flow)) for n, flow, left in zip("NESW", flows, lefts))


def overrides(items):
    """`--plant KEY=VALUE ...` as a dict of TOML values."""
    plant = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            sys.exit(f"validate-sumo: --plant {item}: expected KEY=VALUE")
        try:
            plant[key] = toml_value(value)
        except tomllib.TOMLDecodeError as e:
            sys.exit(f"validate-sumo: --plant {item}: {value} is not a TOML value ({e})")
    return plant


def intergreens(config):
    """Each phase's yellow plus all-red, from the config's [signal]."""
    per_phase = lambda v: v if isinstance(v, list) else [v, v]
    signal = config.get("signal", {})
    return [y + r for y, r in zip(per_phase(signal.get("yellow_s", 0)), per_phase(signal.get("all_red_s", 0)))]


def feasible_greens(sifrc, toml):
    """Phase A's greens the state's scenario allows at CYCLE (minimum and pedestrian greens),
    as sifrc states them when refusing a plan outside them."""
    probe = toml + ".probe"
    p = subprocess.run([sifrc, "simulate", "-c", toml, "--plan", "0", "--backend", "cpu", "--out", probe],
                       capture_output=True, text=True)
    shutil.rmtree(probe, ignore_errors=True)
    m = re.search(r"feasible range (\d+)\.\.=(\d+) s", p.stderr)
    if p.returncode != 2 or m is None:
        sys.exit(f"validate-sumo: cannot tell the feasible greens of {toml}: {p.stderr.strip()}")
    return int(m.group(1)), int(m.group(2))


def run(cmd, cwd=None):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"validate-sumo: {' '.join(cmd)} failed: {(p.stderr or p.stdout).strip()}")
    return p


def sumo_run(sifrc, toml, folder, seed, green):
    """SUMO's measures for one state, seed and green, from the cache or by running it."""
    done = os.path.join(folder, "measures.json")
    if os.path.exists(done):
        with open(done) as f:
            return json.load(f)
    ex = folder + ".export"
    shutil.rmtree(ex, ignore_errors=True)
    run([sifrc, "export-sumo", "-c", toml, "--plan", str(green), "--seed", str(seed),
         "--backend", "cpu", "--tail-s", "0", "--out", ex])
    run(["sumo", "-c", "sifrc.sumocfg", *SUMO_ARGS], cwd=ex)
    movement = {}
    for v in ET.parse(os.path.join(ex, "sifrc.rou.xml")).getroot().iter("vehicle"):
        movement[v.get("id")] = v.get("route").split("_")[1]
    trips = ET.parse(os.path.join(ex, "tripinfo.xml")).getroot()
    delay = sum(float(t.get("timeLoss")) + float(t.get("departDelay")) for t in trips.iter("tripinfo"))
    arrived = sum(1 for t in trips.iter("tripinfo") if float(t.get("arrival")) >= 0)
    lane_l = 0.0
    for lane in ET.parse(os.path.join(ex, "lanes.xml")).getroot().iter("lane"):
        if lane.get("id").startswith("in_") and lane.get("id").endswith("_2"):
            lane_l += float(lane.get("timeLoss", 0))
    seen, through_in_l, throughs = set(), 0, 0
    for e in ET.parse(os.path.join(ex, "stopline.xml")).getroot().iter("instantOut"):
        vid = e.get("vehID")
        if e.get("state") != "enter" or vid in seen:
            continue
        seen.add(vid)
        if movement[vid] == "through":
            throughs += 1
            through_in_l += e.get("id").endswith("_2")
    m = {
        "vehicles": len(movement),
        "arrived": arrived,
        "delay_veh_h": delay / 3600,
        "lane_l_veh_h": lane_l / 3600,
        "through_share_l": through_in_l / max(throughs, 1),
        "lefts": sum(1 for v in movement.values() if v == "left"),
        "rights": sum(1 for v in movement.values() if v == "right"),
        "outcome": outcome(os.path.join(ex, "summary.xml")),
    }
    os.makedirs(folder, exist_ok=True)
    with open(done, "w") as f:
        json.dump(m, f)
    shutil.rmtree(ex)
    return m


def sifrc_run(sifrc, toml, folder, seed, green):
    out = folder + ".sifrc"
    run([sifrc, "simulate", "-c", toml, "--plan", str(green), "--seed", str(seed),
         "--backend", "cpu", "--out", out])
    with open(os.path.join(out, "periods.csv")) as f:
        rows = list(csv.DictReader(f))
    shutil.rmtree(out)
    total = sum(int(r["delay_veh_s"]) for r in rows)
    lane_l = sum(int(r[f"delay_veh_s_{i}L"]) for r in rows for i in range(1, 5))
    departed_l = sum(int(r[f"departed_{i}L"]) for r in rows for i in range(1, 5))
    departed = sum(int(r[f"departed_{i}"]) for r in rows for i in range(1, 5))
    return {
        "delay_veh_h": total / 3600,
        "lane_l_veh_h": lane_l / 3600,
        "departed_l": departed_l,
        "departed": departed,
    }


def ranks(xs):
    order = sorted(range(len(xs)), key=lambda k: xs[k])
    r = [0.0] * len(xs)
    k = 0
    while k < len(order):
        j = k
        while j + 1 < len(order) and xs[order[j + 1]] == xs[order[k]]:
            j += 1
        for m in range(k, j + 1):
            r[order[m]] = (k + j) / 2
        k = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    ma, mb = sum(ra) / len(ra), sum(rb) / len(rb)
    cov = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    return cov / math.sqrt(sum((x - ma) ** 2 for x in ra) * sum((y - mb) ** 2 for y in rb))


def optimum(greens, curve):
    """The least-delay green, refined by a parabola through the grid minimum and its neighbours
    where they are one grid step either side (a green left out for a SUMO lock-up leaves a gap,
    across which a parabola says nothing)."""
    k = min(range(len(curve)), key=lambda j: curve[j])
    if 0 < k < len(curve) - 1 and greens[k + 1] - greens[k] == greens[k] - greens[k - 1] == min(
            b - a for a, b in zip(greens, greens[1:])):
        y0, y1, y2 = curve[k - 1], curve[k], curve[k + 1]
        den = y0 - 2 * y1 + y2
        if den > 0:
            step = greens[k + 1] - greens[k]
            return greens[k] + step * 0.5 * (y0 - y2) / den
    return float(greens[k])


def interpolate(greens, curve, g):
    for k in range(len(greens) - 1):
        if greens[k] <= g <= greens[k + 1]:
            w = (g - greens[k]) / (greens[k + 1] - greens[k])
            return curve[k] * (1 - w) + curve[k + 1] * w
    return curve[0] if g < greens[0] else curve[-1]


def critical_vc(name, green_a, intergreen):
    """Degree of saturation of the critical phase at this split: the busiest approach's flow
    per lane (three lanes, left-turn impedance ignored) over the lane capacity in its green."""
    flows = [f * 3600 / PERIOD_S for f in STATES[name][0]]
    greens = [green_a, CYCLE - sum(intergreen) - green_a]
    return max(max(flows[p], flows[p + 2]) / 3 / (SATURATION_VEH_H * greens[p] / CYCLE) for p in (0, 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sifrc", default="target/release/sifrc")
    ap.add_argument("--config", default="configs/abshar-realistic.toml",
                    help="scenario whose signal, plant, detector, arrival and crosswalk settings the states use")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--greens", default="8:104:8", help="START:END:STEP of phase A's green, s")
    ap.add_argument("--states", default=",".join(STATES))
    ap.add_argument("--jobs", type=int, default=os.cpu_count())
    ap.add_argument("--out", default="results/validation")
    ap.add_argument("--plant", nargs="*", default=[], metavar="KEY=VALUE")
    a = ap.parse_args()
    if shutil.which("sumo") is None:
        sys.exit("validate-sumo: `sumo` is not on the PATH (pip install eclipse-sumo==1.28.0)")
    lo, hi, step = (int(x) for x in a.greens.split(":"))
    greens = list(range(lo, hi + 1, step))
    states = a.states.split(",")
    for s in states:
        if s not in STATES:
            sys.exit(f"validate-sumo: unknown state '{s}' (known: {', '.join(STATES)})")
    sifrc = os.path.abspath(a.sifrc)
    if not os.path.exists(a.config):
        sys.exit(f"validate-sumo: --config {a.config}: no such file")
    config, plant = read_config(a.config), overrides(a.plant)
    os.makedirs(a.out, exist_ok=True)
    tasks, greens_of = [], {}
    for s in states:
        # SUMO's side gets the config's settings (its vehicles, signal program and approach
        # length come from them), sifrc's side also the plant settings under test. SUMO's runs
        # are cached under the hash of SUMO's scenario and of how runs are made and read
        # (sumo_runs.py), so they follow any change of either.
        sumo_text = scenario_toml(s, config, {})
        digest = hashlib.sha256((sumo_text + RUNS_SOURCE).encode()).hexdigest()[:12]
        base = os.path.join(a.out, "sumo", f"{s}-{digest}")
        os.makedirs(base, exist_ok=True)
        sumo_toml = os.path.join(base, "state.toml")
        with open(sumo_toml, "w") as f:
            f.write(sumo_text)
        sifrc_toml = os.path.join(a.out, f"{s}.toml")
        with open(sifrc_toml, "w") as f:
            f.write(scenario_toml(s, config, plant))
        low, high = feasible_greens(sifrc, sifrc_toml)
        greens_of[s] = [g for g in greens if low <= g <= high]
        if len(greens_of[s]) < 3:
            sys.exit(f"validate-sumo: {s}: fewer than 3 of the greens lie in its feasible {low}..={high} s")
        if len(greens_of[s]) < len(greens):
            print(f"  {s}: greens outside its feasible {low}..={high} s left out", file=sys.stderr)
        for seed in range(1, a.seeds + 1):
            for g in greens_of[s]:
                tasks.append((s, seed, g, sumo_toml, sifrc_toml, os.path.join(base, f"seed{seed}", f"g{g}")))

    def one(t):
        s, seed, g, sumo_toml, sifrc_toml, folder = t
        m = sumo_run(sifrc, sumo_toml, folder, seed, g)
        return t, m, sifrc_run(sifrc, sifrc_toml, folder, seed, g)

    results = {}
    with futures.ThreadPoolExecutor(a.jobs) as pool:
        for n, (t, m, r) in enumerate(pool.map(one, tasks), 1):
            results[t[:3]] = (m, r)
            if n % 20 == 0 or n == len(tasks):
                print(f"  {n}/{len(tasks)} runs", file=sys.stderr, flush=True)

    rows = []
    for s in states:
        # A SUMO run locked up is reported, not averaged in: its green leaves both curves.
        ended = lambda g, how: [seed for seed in range(1, a.seeds + 1) if results[(s, seed, g)][0]["outcome"] == how]
        locked = [g for g in greens_of[s] if ended(g, "deadlock")]
        spilled = [g for g in greens_of[s] if ended(g, "spill-back")]
        greens = [g for g in greens_of[s] if g not in locked]
        if len(greens) < 3:
            rows.append({"state": s, "locked": locked, "spilled": spilled})
            continue
        mean = lambda side, key: [
            sum(results[(s, seed, g)][side][key] for seed in range(1, a.seeds + 1)) / a.seeds for g in greens
        ]
        sumo, ours = mean(0, "delay_veh_h"), mean(1, "delay_veh_h")
        g_sumo, g_ours = optimum(greens, sumo), optimum(greens, ours)
        # Regret on SUMO's curve as measured: its grid minimum against its (linearly
        # interpolated) value at sifrc's optimum.
        best = min(sumo)
        at_ours = interpolate(greens, sumo, g_ours)
        k = min(range(len(greens)), key=lambda j: abs(greens[j] - g_sumo))
        lost = [results[(s, seed, greens[k])][0] for seed in range(1, a.seeds + 1)]
        vehicles = sum(x["vehicles"] for x in lost)
        arrived = sum(x["arrived"] for x in lost)
        # Through vehicles in lane L: lane L's departures less the lefts (all of them use L, and
        # every queue clears), over all through vehicles.
        at_k = [results[(s, seed, greens[k])] for seed in range(1, a.seeds + 1)]
        ours_l = sum(r["departed_l"] - m["lefts"] for m, r in at_k)
        ours_throughs = sum(r["departed"] - m["lefts"] - m["rights"] for m, r in at_k)
        rows.append({
            "state": s,
            "vc": critical_vc(s, g_sumo, intergreens(config)),
            "opt_sumo": g_sumo,
            "opt_sifrc": g_ours,
            "rho": spearman(sumo, ours),
            "regret_pct": 100 * (at_ours / best - 1),
            "level": interpolate(greens, ours, g_sumo) / best,
            "lane_l_sumo": mean(0, "lane_l_veh_h")[k],
            "lane_l_sifrc": mean(1, "lane_l_veh_h")[k],
            "share_l_sumo": mean(0, "through_share_l")[k],
            "share_l_sifrc": ours_l / max(ours_throughs, 1),
            "arrived_pct": 100 * arrived / vehicles,
            "greens": greens,
            "locked": locked,
            "spilled": spilled,
            "curve_sumo": sumo,
            "curve_sifrc": ours,
        })
    with open(os.path.join(a.out, "validation.json"), "w") as f:
        json.dump({"config": a.config, "seeds": a.seeds, "plant": plant, "states": rows}, f, indent=1)
    head = ("| state | crit. v/c | optimum SUMO | optimum sifrc | rho | regret | level sifrc/SUMO "
            "| lane L area SUMO / sifrc (veh·h) | throughs in L, SUMO / sifrc | SUMO locked up / spilled back at |")
    lines = [head, "|" + "---|" * 10]
    greens_list = lambda gs: ", ".join(f"{g} s" for g in gs) or "none"
    for r in rows:
        jams = f"| {greens_list(r['locked'])} / {greens_list(r['spilled'])} |"
        if "rho" not in r:
            lines.append(f"| {r['state']} | | | | | | | | | " + jams[2:])
            continue
        lines.append(
            f"| {r['state']} | {r['vc']:.2f} | {r['opt_sumo']:.1f} | {r['opt_sifrc']:.1f} | {r['rho']:.3f} "
            f"| {r['regret_pct']:.2f} % | {r['level']:.2f} | {r['lane_l_sumo']:.1f} / {r['lane_l_sifrc']:.1f} "
            f"| {100 * r['share_l_sumo']:.0f} % / {100 * r['share_l_sifrc']:.0f} % " + jams
        )
    table = "\n".join(lines)
    with open(os.path.join(a.out, "validation.md"), "w") as f:
        f.write(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
