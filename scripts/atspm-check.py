#!/usr/bin/env python3
"""Score an `sifrc export-atspm` folder with the atspm package and compare with sifrc's own
measures of the same days (the folder's measures/*.csv).

    python3 -m venv /tmp/atspm-venv && /tmp/atspm-venv/bin/pip install 'atspm==2.6.1' 'duckdb<2'
    /tmp/atspm-venv/bin/python scripts/atspm-check.py results/atspm

The package runs on events.parquet with the folder's detector_config.csv and these settings
(the same as sifrc's, src/report/atspm/): 15-minute bins; no latency offsets; split failures
per phase (by approach) with 5 s of red and occupancy thresholds 0.80 and 0.80; pedestrian
delay from its timeline with no minimum duration and device silences of over 300 s; no removal
of incomplete bins; no zero filling of actuations. Its `actuations` must equal sifrc's exactly, and
its `arrival_on_green`, `split_failures`, `terminations`, `yellow_red` and `ped_delay` must
equal them within 1e-9, row for row. Prints what differs; exits 1 if anything does.
"""
import argparse
import pathlib
import sys

import pandas as pd

from atspm_runs import package_measures

# Per measure: the key columns, and the value columns compared within the tolerance.
COLUMNS = {
    "actuations": (["TimeStamp", "Detector"], ["Total"]),
    "arrival_on_green": (["TimeStamp", "Phase"], ["Total_Actuations", "Percent_AOG"]),
    "split_failures": (["TimeStamp", "Phase"], ["Green_Time", "Green_Occupancy", "Red_Occupancy", "Split_Failure"]),
    "terminations": (["TimeStamp", "Phase", "PerformanceMeasure"], ["Total"]),
    "yellow_red": (["TimeStamp", "Phase", "Signal_State", "Red_Offset"], ["Count"]),
    "ped_delay": (["TimeStamp", "Phase"], ["AvgPedDelay", "Samples"]),
}
TOLERANCE = 1e-9


def keyed(frame, keys, values):
    # A push no walk followed has no bin (the package's row of no time).
    frame = frame.dropna(subset=["TimeStamp"]).copy()
    frame["TimeStamp"] = pd.to_datetime(frame["TimeStamp"])
    return {tuple(row[k] for k in keys): [float(row[v]) for v in values] for _, row in frame.iterrows()}


def compare(name, theirs, ours):
    keys, values = COLUMNS[name]
    a, b = keyed(theirs, keys, values), keyed(ours, keys, values)
    problems = [f"{name}: only the package has {k}" for k in sorted(a.keys() - b.keys())]
    problems += [f"{name}: only sifrc has {k}" for k in sorted(b.keys() - a.keys())]
    exact = name == "actuations"
    for k in sorted(a.keys() & b.keys()):
        for column, x, y in zip(values, a[k], b[k]):
            if (x != y) if exact else abs(x - y) > TOLERANCE:
                problems.append(f"{name} {k} {column}: package {x!r}, sifrc {y!r}")
    return len(a), problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=pathlib.Path, help="an export-atspm output folder")
    folder = ap.parse_args().folder
    theirs = package_measures(folder / "events.parquet", folder / "detector_config.csv", COLUMNS)
    failed = False
    for name in COLUMNS:
        rows, problems = compare(name, theirs[name], pd.read_csv(folder / "measures" / f"{name}.csv"))
        print(f"{name}: {rows} rows from the package, {len(problems)} differences")
        for p in problems[:20]:
            print("  " + p)
        # Pedestrian delay needs crosswalks; every other measure needs rows.
        failed |= bool(problems) or (rows == 0 and name != "ped_delay")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
