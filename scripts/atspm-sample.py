#!/usr/bin/env python3
"""Make the shipped slice of the atspm package's sample event log and record the package's own
15-minute detector counts for it.

    python3 -m venv /tmp/atspm-venv && /tmp/atspm-venv/bin/pip install 'atspm==2.6.1' 'duckdb<2'
    /tmp/atspm-venv/bin/python scripts/atspm-sample.py

It reads `atspm/data/sample_raw_data.parquet` from the installed package (MIT licence, one real
controller, DeviceId 1136, 2024-04-15 12:00-14:00), keeps the events before --until, and writes
into tests/data/atspm/:

- sample_slice.parquet: the slice, columns and types as in the package's file;
- atspm_actuations.csv: the package's `actuations` aggregation of the slice (15-minute bins,
  no zero filling), sorted by bin and detector: what `sifrc import atspm` must reproduce;
- sample_config.csv: the package's detector configuration, for reference;
- SHA256SUMS: of the package's sample and of the files above.

The pip line pins duckdb below 2: with duckdb 2 the package fails on loading data.
"""
import argparse
import hashlib
import os
import pathlib
import tempfile

import atspm
import pyarrow.compute as pc
import pyarrow.parquet as pq
from atspm import SignalDataProcessor

HERE = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "atspm"


def sha256(path):
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--until", default="2024-04-15 13:00:00", help="events before this time are kept")
    ap.add_argument("--out", default=str(HERE), help="folder to write into")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    data = pathlib.Path(atspm.__file__).parent / "data"
    raw = pq.read_table(data / "sample_raw_data.parquet")
    until = pc.strptime(args.until, format="%Y-%m-%d %H:%M:%S", unit="us")
    sliced = raw.filter(pc.less(raw["TimeStamp"], until))
    slice_path = out / "sample_slice.parquet"
    pq.write_table(sliced, slice_path, compression="snappy")

    with tempfile.TemporaryDirectory() as tmp:
        params = {
            "raw_data": sliced.to_pandas(),
            "detector_config": pq.read_table(data / "sample_config.parquet").to_pandas(),
            "bin_size": 15,
            "output_dir": tmp,
            "output_format": "csv",
            "output_to_separate_folders": False,
            "remove_incomplete": False,
            "verbose": 0,
            "aggregations": [{"name": "actuations", "params": {"fill_in_missing": False}}],
        }
        SignalDataProcessor(**params).run()
        lines = pathlib.Path(tmp, "actuations.csv").read_text().splitlines()
    header, rows = lines[0], lines[1:]
    key = lambda r: (r.split(",")[0], int(r.split(",")[2]))
    (out / "atspm_actuations.csv").write_text("\n".join([header] + sorted(rows, key=key)) + "\n")
    pq.read_table(data / "sample_config.parquet").to_pandas().to_csv(out / "sample_config.csv", index=False)

    sums = [(sha256(data / "sample_raw_data.parquet"), f"atspm-{atspm.__version__}/atspm/data/sample_raw_data.parquet")]
    for name in ["sample_slice.parquet", "atspm_actuations.csv", "sample_config.csv"]:
        sums.append((sha256(out / name), name))
    (out / "SHA256SUMS").write_text("".join(f"{h}  {n}\n" for h, n in sums))
    print(f"{sliced.num_rows} of {raw.num_rows} events, {len(rows)} detector-bin counts, written to {out}")


if __name__ == "__main__":
    main()
