#!/usr/bin/env python3
"""The real sample hour and its simulated twin, measured alike: the atspm package's sample log
(tests/data/atspm/sample_slice.parquet, its controller's own detector configuration) against the
same hour simulated under the `field` baseline (the logged greens replayed, the logged counts
as demand) and logged by `sifrc export-atspm`, both scored by the atspm package with the same
settings (scripts/atspm_runs.py).

    /tmp/atspm-venv/bin/python scripts/atspm-twin.py --bin target/release/sifrc

Prints, per phase, each log's advance actuations, arrivals on green, split-failure cycles and
failures, mean green, and terminations; docs/validation.md explains the differences.
"""
import argparse
import pathlib
import subprocess
import tempfile

from atspm_runs import package_measures

HERE = pathlib.Path(__file__).resolve().parent.parent
DATA = HERE / "tests" / "data" / "atspm"
NAMES = ["arrival_on_green", "split_failures", "terminations"]


def simulate(sifrc, tmp):
    """The sample hour imported (by its own configuration) and replayed under `field`."""
    run = lambda *args: subprocess.run([sifrc, *args], check=True, capture_output=True, cwd=tmp)
    run("import", "atspm", str(DATA / "sample_slice.parquet"), "--map", str(DATA / "sample_config.csv"),
        "-c", str(DATA / "intersection.toml"), "--out", "imp")
    run("export-atspm", "--method", "field", "-c", "imp/scenario.toml", "--date", "2024-04-15", "--device", "1136",
        "--out", "sim")
    return pathlib.Path(tmp, "sim")


def per_phase(tables):
    """Per phase: advance actuations, % on green, cycles, split failures, mean green, terminations."""
    out = {}
    aog = tables["arrival_on_green"]
    for phase, g in aog.groupby("Phase"):
        total = g["Total_Actuations"].sum()
        out.setdefault(phase, {})["actuations"] = int(total)
        out[phase]["aog_pct"] = 100 * (g["Total_Actuations"] * g["Percent_AOG"]).sum() / total
    sf = tables["split_failures"]
    for phase, g in sf.groupby("Phase"):
        out.setdefault(phase, {})["split_failures"] = int(g["Split_Failure"].sum())
        out[phase]["green_s"] = g["Green_Time"].mean()
    for (phase, measure), g in tables["terminations"].groupby(["Phase", "PerformanceMeasure"]):
        out.setdefault(phase, {})[measure] = int(g["Total"].sum())
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(HERE / "target" / "release" / "sifrc"), help="the sifrc binary")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sim = simulate(args.bin, tmp)
        real = per_phase(package_measures(DATA / "sample_slice.parquet", DATA / "sample_config.csv", NAMES))
        twin = per_phase(package_measures(sim / "events.parquet", sim / "detector_config.csv", NAMES))
    print("| phase | advance actuations (real / sim) | arrivals on green % | split failures | mean green s "
          "| gap / max / force-off (real) |")
    print("|---|---|---|---|---|---|")
    fmt = lambda d, k, f="{:.0f}": f.format(d[k]) if k in d else "-"
    for phase in sorted(set(real) | set(twin)):
        r, s = real.get(phase, {}), twin.get(phase, {})
        ends = " / ".join(str(r.get(m, 0)) for m in ["GapOut", "MaxOut", "ForceOff"])
        print(f"| {phase} | {fmt(r, 'actuations')} / {fmt(s, 'actuations')} "
              f"| {fmt(r, 'aog_pct', '{:.1f}')} / {fmt(s, 'aog_pct', '{:.1f}')} "
              f"| {fmt(r, 'split_failures')} / {fmt(s, 'split_failures')} "
              f"| {fmt(r, 'green_s', '{:.1f}')} / {fmt(s, 'green_s', '{:.1f}')} | {ends} |")


if __name__ == "__main__":
    main()
