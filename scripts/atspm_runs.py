"""The atspm package (2.6.1) run on a log as sifrc's checks run it: the settings sifrc's own
measures follow (src/report/atspm/, docs/model.md "ATSPM measures"), the tables read from
the package's database (its CSV output would round the floats)."""
import pandas as pd
import pyarrow.parquet as pq
from atspm import SignalDataProcessor

AGGREGATIONS = [
    {"name": "actuations", "params": {"fill_in_missing": False}},
    {"name": "arrival_on_green", "params": {"latency_offset_seconds": 0}},
    {"name": "split_failures", "params": {
        "red_time": 5, "red_occupancy_threshold": 0.80, "green_occupancy_threshold": 0.80,
        "by_approach": True, "by_cycle": False}},
    {"name": "terminations", "params": {}},
    {"name": "yellow_red", "params": {"latency_offset_seconds": 0}},
    {"name": "has_data", "params": {"no_data_min": 5, "min_data_points": 3}},
    {"name": "timeline", "params": {"maxtime": False, "min_duration": 0, "cushion_time": 0, "max_event_gap_seconds": 300}},
    {"name": "ped_delay", "params": {}},
]


def package_measures(log, config, names):
    """The package's tables `names` of the Parquet log `log` with the detector configuration
    CSV `config`."""
    with SignalDataProcessor(
        raw_data=pq.read_table(log).to_pandas(),
        detector_config=pd.read_csv(config),
        bin_size=15, remove_incomplete=False, verbose=0, aggregations=AGGREGATIONS,
    ) as processor:
        processor.load()
        processor.aggregate()
        return {name: processor.conn.query(f"SELECT * FROM {name}").df() for name in names}
