#!/usr/bin/env python3
"""Writes the bad-input corpus of tests/bad_inputs.rs: python3 tests/data/bad/make.py

Every case is one defect in an otherwise good input, with the text its one-line error must
contain. config/*.toml, rules/*.csv, maps/*.toml and counts/*.csv carry it in their first line
("# expect: ..."); the
checkpoints and the command lines list it in expect.tsv and args.tsv.
"""
import os, shutil

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..", "..")
DEFAULT = open(os.path.join(ROOT, "configs", "abshar.toml")).read()
RULES = open(os.path.join(ROOT, "configs", "rulebase-abshar.csv")).read()


def fresh(sub):
    d = os.path.join(HERE, sub)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def write_cases(sub, ext, cases):
    """Each (name, text, expect) as sub/name.ext, its expected error in the first line."""
    d = fresh(sub)
    for name, text, expect in cases:
        with open(os.path.join(d, f"{name}.{ext}"), "w") as f:
            f.write(f"# expect: {expect}\n{text}")


def once(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


# ---------------------------------------------------------------- scenarios (config/)
C = []  # (name, text, expect)


def case(name, old, new, expect):
    C.append((name, once(DEFAULT, old, new), expect))


for field, old in [("cycle_s", "cycle_s = 120"), ("yellow_s", "yellow_s = 4 "), ("min_green_s", "min_green_s = 5 "),
                   ("period_s", "period_s = 900 "),
                   ("left_gap_s", "left_gap_s = 1 "), ("critical_gap_s", "critical_gap_s = 3 "),
                   ("follow_up_s", "follow_up_s = 2 "), ("sneakers", "sneakers = 2 "),
                   ("vehicle_spacing_m", "vehicle_spacing_m = 7 "), ("detector_distance_m", "detector_distance_m = 150 ")]:
    key = old.split(" = ")[0]
    for label, value, expect in [("negative", "-1", "bad.toml:"), ("float", "1.5", "bad.toml:"),
                                 ("string", '"x"', "bad.toml:"), ("huge", "4294967296", "bad.toml:"),
                                 ("u32max", "4294967295", "is outside")]:
        case(f"{key}-{label}", old, f"{key} = {value} ", expect)
case("cycle-zero", "cycle_s = 120", "cycle_s = 0", "signal.cycle_s")
case("cycle-hour-and-a-second", "cycle_s = 120", "cycle_s = 3601", "signal.cycle_s")
case("min-green-zero", "min_green_s = 5 ", "min_green_s = 0 ", "signal.min_green_s")
case("greens-do-not-fit", "min_green_s = 5 ", "min_green_s = 57 ", "do not fit")
case("yellow-wraps", "yellow_s = 4 ", "yellow_s = 2147483648 ", "signal.yellow_s")
case("yellow-61", "yellow_s = 4 ", "yellow_s = 61 ", "signal.yellow_s")


def signal_key(name, line, expect):
    case(name, "min_green_s = 5 ", f"min_green_s = 5\n{line}\n", expect)


signal_key("all-red-negative", "all_red_s = -1", "bad.toml:")
signal_key("all-red-61", "all_red_s = 61", "signal.all_red_s")
signal_key("start-up-lost-negative", "start_up_lost_s = -2", "bad.toml:")
signal_key("start-up-lost-31", "start_up_lost_s = [2, 31]", "signal.start_up_lost_s[1]")
signal_key("extension-past-yellow", "extension_s = 5", "longer than the phase's 4 s yellow")
case("yellow-three-phases", "yellow_s = 4 ", "yellow_s = [4, 4, 4] ", "bad.toml:21")
case("all-red-does-not-fit", "min_green_s = 5 ", "min_green_s = 55\nall_red_s = 2\n", "plus the change intervals (6 s and 6 s) do not fit")


def plant_key(name, line, expect):
    case(name, "detector_distance_m = 150 ", f"detector_distance_m = 150\n{line}\n", expect)


plant_key("storage-zero-length", "approach_length_m = 0", "plant.approach_length_m: 0 m is outside")
plant_key("storage-zero", "approach_length_m = 6", "holds no vehicle at the 7 m jam spacing (zero storage)")
plant_key("storage-too-long", "approach_length_m = 10001", "plant.approach_length_m")
plant_key("storage-negative", "approach_length_m = -300", "bad.toml:")
case("shared-lane-unbounded", 'lane_choice = "shortest"', 'lane_choice = "shared"',
     'plant.lane_choice: "shared" keeps at most 64 vehicles a lane in order')
case("shared-lane-too-long", 'lane_choice = "shortest"', 'lane_choice = "shared"\napproach_length_m = 455',
     "at most 454 m at the 7 m jam spacing")
case("changing-lane-unbounded", 'lane_choice = "shortest"', 'lane_choice = "changing"',
     'plant.lane_choice: "changing" keeps at most 64 vehicles a lane in order')
plant_key("lefts-in-junction-2", 'lefts_in_junction = 2', "plant.lefts_in_junction: 2 vehicles is outside 0..=1")
plant_key("lefts-in-junction-unordered", 'lefts_in_junction = 1',
          'plant.lefts_in_junction: a left-turner waiting in the junction lets throughs behind it go only where')
case("scale-negative", 'cv = 0.5 ', 'cv = 0.5\nscale = -1\n', "arrivals.scale: -1 is not a factor")
case("scale-overflows-a-count", 'cv = 0.5 ', 'cv = 0.5\nscale = 9.9\n', "arrivals.scale: approach")
case("cowan-free-share-zero", 'cv = 0.5 ', 'cv = 0.5\nfree_share = 0\n', "arrivals.free_share")
case("cowan-min-headway-nan", 'cv = 0.5 ', 'cv = 0.5\nmin_headway_s = nan\n', "arrivals.min_headway_s")
case("cowan-min-headway-11", 'cv = 0.5 ', 'cv = 0.5\nmin_headway_s = 11\n', "arrivals.min_headway_s")


def crosswalk(name, table, expect):
    C.append((name, DEFAULT + "\n[[crosswalk]]\n" + table + "\n", expect))


crosswalk("crosswalk-no-approach", "approach = 5\nlength_m = 20", "crosswalk[1].approach: 5 names no approach")
crosswalk("crosswalk-approach-zero", "approach = 0\nlength_m = 20", "crosswalk[1].approach")
crosswalk("crosswalk-zero-length", "approach = 1\nlength_m = 0", "crosswalk[1].length_m")
crosswalk("crosswalk-nan-length", "approach = 1\nlength_m = nan", "crosswalk[1].length_m")
crosswalk("crosswalk-no-length", "approach = 1", "bad.toml:")
crosswalk("crosswalk-walk-zero", "approach = 1\nlength_m = 20\nwalk_s = 0", "crosswalk[1].walk_s")
crosswalk("crosswalk-negative-pedestrians", "approach = 1\nlength_m = 20\npedestrians_per_h = -3",
          "crosswalk[1].pedestrians_per_h")
crosswalk("crosswalk-walk-does-not-fit", "approach = 2\nlength_m = 100\nwalk_s = 30",
          "the pedestrians' walk and clearance")
crosswalk("crosswalk-unknown-key", "approach = 1\nlength_m = 20\nwidth_m = 3", "unknown field `width_m`")
# Phasing and geometry: defects of the protected-left scenario, and of the paper's.
PROTECTED = open(os.path.join(ROOT, "configs", "abshar-protected.toml")).read()


def pcase(name, old, new, expect):
    C.append((name, once(PROTECTED, old, new), expect))


def without_west(extra=""):
    """The paper's day with the west leg gone (no lanes, no arrivals) and phase 8 with it."""
    west = DEFAULT.index('[[approach]]\nname = "W"')
    table = '[[approach]]\nname = "W"\nleft = 0\nthrough = 1\nright = 0\nlanes = {}\narrivals = [' + \
        ", ".join(["0"] * 64) + "]\n" + extra
    return DEFAULT[:west] + '[phasing]\nring_1 = [[2], [4]]\nring_2 = [[6], []]\n\n' + table


pcase("phasing-ring-without-barrier", "ring_1 = [[1, 2], [4]]", "ring_1 = [[1, 2, 4]]",
      "phasing.ring_1: 1 barrier side, expected 2")
pcase("phasing-phase-in-both-rings", "ring_2 = [[5, 6], [8]]", "ring_2 = [[5, 6], [8, 4]]",
      "phasing.ring_2: phase 4 is in ring 1 too")
pcase("phasing-conflicting-phases", "ring_2 = [[5, 6], [8]]", "ring_2 = [[5, 8], [6]]",
      "phasing: phases 1 and 8 run together and serve S left and W left, which cross")
pcase("actuated-recall-phase-not-in-phasing", "[controllers.actuated]", "[controllers.actuated]\nrecall = [2, 3]",
      "controllers.actuated.recall: 3 is not a phase of the phasing (1, 2, 4, 5, 6, 8)")
pcase("actuated-phase-max-not-in-phasing", "[controllers.actuated]",
      "[controllers.actuated]\nphase_max_green_s = { 1 = 20, 7 = 20 }",
      "controllers.actuated.phase_max_green_s: 7 is not a phase of the phasing (1, 2, 4, 5, 6, 8)")
pcase("actuated-phase-max-below-its-min", "[controllers.actuated]",
      "[controllers.actuated]\nphase_min_green_s = { 1 = 8 }\nphase_max_green_s = { 1 = 6 }",
      "controllers.actuated.phase_max_green_s.1: 6 s is outside 8..=")
pcase("actuated-phase-min-zero", "[controllers.actuated]", "[controllers.actuated]\nphase_min_green_s = { 5 = 0 }",
      "controllers.actuated.phase_min_green_s.5: 0 s is outside")
pcase("phasing-phase-9", "ring_2 = [[5, 6], [8]]", "ring_2 = [[5, 6], [9]]", "phasing.ring_2: 9 is not a NEMA phase")
pcase("phasing-phase-serves-nothing", "ring_1 = [[1, 2], [4]]", "ring_1 = [[1, 2], [4, 3]]",
      "phasing: phase 3 serves no movement")
pcase("phasing-no-side-two", "ring_1 = [[1, 2], [4]]\nring_2 = [[5, 6], [8]]", "ring_1 = [[1, 2], []]\nring_2 = [[5, 6], []]",
      "no phase on barrier side 2")
pcase("phasing-gap-out-unknown", 'gap_out = "per-ring"', 'gap_out = "sometimes"', "unknown variant `sometimes`")
pcase("left-turn-unknown", 'left_turn = "protected-permitted"', 'left_turn = "protected-permissive"',
      "unknown variant `protected-permissive`")
pcase("bay-longer-than-approach", "left_bay_m = 75", "left_bay_m = 400",
      "approach[1].left_bay_m: (N) 400 m is longer than the 300-m approach")
pcase("bay-holds-no-vehicle", "left_bay_m = 75", "left_bay_m = 3", "approach[1].left_bay_m: (N) 3 m holds no vehicle")
pcase("protected-left-without-left-lane", "lanes = { left = 1, through = 2, through_right = 1 }\nleft_bay_m = 75\n",
      "lanes = { left_through = 1, through = 1, through_right = 1 }\n",
      "approach[1].left_turn: (N) a protected left needs an exclusive left lane")
pcase("protected-left-without-phase", "left_phase = 5\n", "", "approach[1].left_phase: (N) a protected left needs its phase")
pcase("left-phase-in-no-ring", "left_phase = 5", "left_phase = 3", "approach[1].left_phase: (N) phase 3 is in no ring")
pcase("left-phase-is-the-through-phase", "left_phase = 5", "left_phase = 2", "phase 2 is its through phase too")
pcase("through-lanes-5", "lanes = { left = 1, through = 2,", "lanes = { left = 1, through = 5,",
      "approach[1].lanes.through: (N) 5 lanes, at most 4")
pcase("lanes-unknown-kind", "lanes = { left = 1, through = 2,", "lanes = { left = 1, bus = 1, through = 2,",
      "unknown field `bus`")
pcase("two-left-lane-groups", "lanes = { left = 1, through = 2,", "lanes = { left = 1, left_through = 1, through = 2,",
      "approach[1].lanes: (N) the plant runs one left lane group: exclusive left lanes or a shared one, not both")
case("shortest-with-one-shared-lane", 'name = "E"   # street 2 (minor)\n',
     'name = "E"\nlanes = { left_through = 1, right = 1 }\n',
     "approach[2].lanes: (E) under plant.lane_choice = \"shortest\" throughs never queue behind a left-turner")
case("bay-without-its-lane", 'name = "N"   # street 1 (major)\n', 'name = "N"\nleft_bay_m = 50\n',
     "approach[1].left_bay_m: (N) a bay needs an exclusive left lane")
case("permitted-left-with-phase", 'name = "N"   # street 1 (major)\n', 'name = "N"\nleft_phase = 5\n',
     "approach[1].left_phase: (N) a permitted left has no phase of its own")
case("left-traffic-without-lane", 'name = "E"   # street 2 (minor)\n',
     'name = "E"\nlanes = { through = 2, through_right = 1 }\n',
     "approach[2].left: (E) has left traffic but no lane for it in period 0")
C.append(("traffic-into-absent-leg", without_west(), "approach[1].right: (N) has right traffic into the absent W leg"))
C.append(("crosswalk-across-absent-leg", without_west("\n[[crosswalk]]\napproach = 4\nlength_m = 14\n"),
          "crosswalk[1].approach: crosses the absent W leg"))
C.append(("absent-leg-with-a-phase", without_west().replace("lanes = {}", "lanes = {}\nthrough_phase = 8"),
          "approach[4].through_phase: (W) a leg with no lanes has no phase"))
case("period-zero", "period_s = 900 ", "period_s = 0 ", "period_s")
case("period-over-a-day", "period_s = 900 ", "period_s = 270000000 ", "period_s")
case("headway-zero", "saturation_headway_s = 2 ", "saturation_headway_s = 0 ", "plant.saturation_headway_s")
for label, value, expect in [("negative", "-1", "plant.saturation_headway_s: -1 s"),
                             ("thousandths", "2.005", "in whole hundredths of a second"),
                             ("nan", "nan", "plant.saturation_headway_s: NaN s"),
                             ("huge", "4294967296", "plant.saturation_headway_s"),
                             ("lane-r-61", "[2, 2, 61]", "plant.saturation_headway_s[2]: 61 s"),
                             ("two-lanes", "[2, 2]", "[lane L, lane M, lane R]"),
                             ("string", '"x"', "expected seconds")]:
    case(f"headway-{label}", "saturation_headway_s = 2 ", f"saturation_headway_s = {value} ", expect)
case("spacing-zero", "vehicle_spacing_m = 7 ", "vehicle_spacing_m = 0 ", "plant.vehicle_spacing_m")
case("sneakers-11", "sneakers = 2 ", "sneakers = 11 ", "plant.sneakers")
case("critical-gap-61", "critical_gap_s = 3 ", "critical_gap_s = 61 ", "plant.critical_gap_s")
case("follow-up-zero", "follow_up_s = 2 ", "follow_up_s = 0 ", "plant.follow_up_s")
case("lane-choice-unknown", 'lane_choice = "shortest"', 'lane_choice = "random"', "bad.toml:")
case("cv-negative", "cv = 0.5", "cv = -0.5", "arrivals.cv")


def controllers(name, table, expect):
    case(name, "[arrivals]", f"{table}\n\n[arrivals]", expect)


controllers("actuated-passage-zero", "[controllers.actuated]\npassage_s = 0", "controllers.actuated.passage_s")
controllers("actuated-max-below-min", "[controllers.actuated]\nmax_green_a_s = 5",
            "controllers.actuated.max_green_a_s")
controllers("actuated-unknown-field", "[controllers.actuated]\nextension_s = 3", "bad.toml:")
controllers("actuated-min-negative", "[controllers.actuated]\nmin_green_s = -10", "bad.toml:")
controllers("max-pressure-slot-zero", "[controllers.max_pressure]\nslot_s = 0", "controllers.max_pressure.slot_s")
controllers("max-pressure-too-many-cycles", "[controllers.max_pressure]\nslot_s = 1\nmin_green_s = 1",
            "more than 64 max-pressure cycles")
controllers("actuated-max-green-rule-unknown", '[controllers.actuated]\nmax_green = "peak"', "bad.toml:")


def detectors(name, table, expect):
    case(name, "[arrivals]", f"[detectors]\n{table}\n\n[arrivals]", expect)


detectors("detectors-zone-zero", "stop_bar_zone_m = 0", "detectors.stop_bar_zone_m: 0 m is outside")
detectors("detectors-zone-101", "stop_bar_zone_m = 101", "detectors.stop_bar_zone_m")
detectors("detectors-no-zone", "advance_loop_m = 40", "bad.toml:")
detectors("detectors-loop-zero", "stop_bar_zone_m = 12\nadvance_loop_m = 0", "detectors.advance_loop_m")
detectors("detectors-loop-negative", "stop_bar_zone_m = 12\nadvance_loop_m = -40", "bad.toml:")
detectors("detectors-loop-length-zero", "stop_bar_zone_m = 12\nadvance_loop_m = 40\nadvance_loop_length_m = 0",
          "detectors.advance_loop_length_m")
detectors("detectors-unknown-key", "stop_bar_zone_m = 12\nloops = 2", "unknown field `loops`")
C.append(("detectors-loop-past-the-lane",
          once(once(DEFAULT, "detector_distance_m = 150 ", "detector_distance_m = 150\napproach_length_m = 300\n"),
               "[arrivals]", "[detectors]\nstop_bar_zone_m = 12\nadvance_loop_m = 299\n\n[arrivals]"),
          "detectors.advance_loop_m: the detector ends 301 m from the stop line, past the 300-m lanes"))
controllers("controllers-unknown-table", "[controllers.fuzzy]\nwindow_s = 5", "bad.toml:")


def field(name, greens, expect):
    """A [field] timing on the paper's phasing (2 + 6 | 4 + 8), one green per entry."""
    rows = ",\n".join("  { " + g + " }" for g in greens)
    case(name, "[arrivals]", f"[field]\ngreens = [\n{rows},\n]\n\n[arrivals]", expect)


G2 = "phase = 2, green = 0, yellow = 30, red = 34, end = 36"
field("field-phase-absent", [G2, "phase = 5, green = 36, yellow = 50, red = 54, end = 56"],
      "field.greens[1].phase: 5 is not a phase of the phasing (2, 4, 6, 8)")
field("field-times-decrease", ["phase = 2, green = 30, yellow = 20, red = 34, end = 36"],
      "field.greens[0]: green 30 s, yellow 20 s, red clearance 34 s, end 36 s: the times must not decrease")
field("field-past-the-end", ["phase = 2, green = 0, yellow = 30, red = 34, end = 90000"],
      "field.greens[0]: ends at 90000 s, after the scenario's")
field("field-overlapping-greens", [G2, "phase = 2, green = 35, yellow = 60, red = 64, end = 66"],
      "field.greens[1]: phase 2's green at 35 s begins before its previous change interval ends (36 s)")
field("field-across-the-barrier", [G2, "phase = 4, green = 20, yellow = 50, red = 54, end = 56"],
      "field.greens[1]: phases 2 and 4 are green together at 20 s")
field("field-third-phase", [G2, "phase = 6, green = 0, yellow = 30, red = 34, end = 36",
                            "phase = 8, green = 10, yellow = 40, red = 44, end = 46"],
      "field.greens[2]: phases 2 and 8 are green together at 10 s")
field("field-ended-by-unknown", [G2 + ', ended_by = "timeout"'], "bad.toml:")
field("field-unknown-key", [G2 + ", walk = 3"], "unknown field `walk`")
case("cv-nan", "cv = 0.5", "cv = nan", "arrivals.cv")
case("cv-inf", "cv = 0.5", "cv = inf", "arrivals.cv")
case("cv-huge", "cv = 0.5", "cv = 50", "arrivals.cv")
case("headways-unknown", 'headways = "normal"', 'headways = "gamma"', "bad.toml:")
case("start-signs", 'start = "06:00"', 'start = "+6:+0"', "start")
case("start-hour-24", 'start = "06:00"', 'start = "24:00"', "start")
case("start-minute-60", 'start = "06:00"', 'start = "06:60"', "start")
case("start-no-colon", 'start = "06:00"', 'start = "0600"', "start")
case("start-spaces", 'start = "06:00"', 'start = " 6:00"', "start")
case("start-number", 'start = "06:00"', "start = 6", "bad.toml:")
case("name-newline", 'name = "abshar-imitation"', 'name = "a\\nb"', "name")
case("name-empty", 'name = "abshar-imitation"', 'name = ""', "name")
case("name-long", 'name = "abshar-imitation"', f'name = "{"x" * 201}"', "name")
case("unknown-top-key", 'name = "abshar-imitation"', 'name = "abshar-imitation"\ncolour = 3', "unknown field `colour`")
case("unknown-signal-key", "cycle_s = 120", "cycle_s = 120\noffset_s = 3", "unknown field `offset_s`")
case("syntax-double-equals", "cycle_s = 120", "cycle_s = = 120", "bad.toml:")
case("syntax-unclosed-array", "segments = [", "segments = [[", "bad.toml:")
case("periods-zero", 'name = "abshar-imitation"', 'name = "abshar-imitation"\nperiods = 0', "periods")
case("periods-wrap", 'name = "abshar-imitation"', 'name = "abshar-imitation"\nperiods = 18446744073709551615', "bad.toml:")
case("periods-too-many", 'name = "abshar-imitation"', 'name = "abshar-imitation"\nperiods = 1000000', "periods")
case("periods-63", 'name = "abshar-imitation"', 'name = "abshar-imitation"\nperiods = 63', "64 periods, expected 63")
case("segments-decreasing", 'segments = ["06:00", "07:00"', 'segments = ["07:00", "06:00"', "segments[1]")
case("segments-bad-clock", 'segments = ["06:00"', 'segments = ["6h"', "segments[0]")
case("segments-empty", 'segments = ["06:00", "07:00", "09:30", "12:00", "14:30", "16:30", "19:30"]', "segments = []", "segments")
case("left-share-negative", "left = 0.08", "left = -0.08", "approach[1].left")
case("left-share-string", "left = 0.08", 'left = "x"', "expected a share")
case("left-share-nan", "left = 0.08", "left = nan", "approach[1].left")
case("shares-sum", "left = 0.08", "left = 0.18", "approach[1].left/through/right")
case("share-array-short", "left = 0.08", "left = [0.08, 0.08]", "approach[1].left")
case("arrivals-negative", "   180,", "   -180,", "approach[1].arrivals[0]")
case("arrivals-huge", "   180,", "   1e20,", "approach[1].arrivals[0]")
case("arrivals-inf", "   180,", "   inf,", "approach[1].arrivals[0]")
case("arrivals-nan", "   180,", "   nan,", "approach[1].arrivals[0]")
case("arrivals-string", "   180,", '   "180",', "bad.toml:")
case("arrivals-above-3-per-s", "   180,", "   2701,", "approach[1].arrivals[0]")
for name, table, expect in [("faults-rate", "drop = 2", "faults"), ("faults-unknown", "flicker = 0.1", "bad.toml:"),
                            ("faults-sum", "drop = 0.6\nover = 0.6", "faults"),
                            ("faults-factor", "over = 0.1\nover_factor = 0.5", "faults"),
                            ("faults-stuck-periods", "stuck = 0.1\nstuck_periods = 0", "faults"),
                            ("faults-string", 'drop = "often"', "bad.toml:")]:
    C.append((name, DEFAULT + "\n[faults]\n" + table + "\n", expect))
first_approach = DEFAULT.index("[[approach]]")
second_approach = DEFAULT.index("[[approach]]", first_approach + 1)
C.append(("three-approaches", DEFAULT[:first_approach] + DEFAULT[second_approach:], "approach"))
C.append(("five-approaches", DEFAULT + DEFAULT[first_approach:second_approach], "approach"))
C.append(("no-signal-table", DEFAULT.replace("[signal]", "[signals]", 1), "bad.toml:"))
C.append(("empty-file", "", "bad.toml:"))
C.append(("not-toml", "\x00\x01binary", "bad.toml"))
lines = DEFAULT.split("\n")
C.append(("truncated", "\n".join(lines[: len(lines) // 2]), "bad.toml:"))
C.append(("delay-overflow",
          once(once(DEFAULT, "period_s = 900 ", "period_s = 40000 "), "   180,", "   120000,"),
          "32-bit"))

write_cases("config", "toml", C)

# ---------------------------------------------------------------- rule bases (rules/)
R = []
head, body = RULES[: RULES.index("road1,")], RULES[RULES.index("road1,"):]
rows = body.strip("\n").split("\n")
hdr, data = rows[0], rows[1:]


def rules_case(name, new_rows, expect, header=hdr):
    R.append((name, head + "\n".join([header] + new_rows) + "\n", expect))


def with_row(k, row):
    return data[:k] + [row] + data[k + 1:]


cols = data[0].split(",")
rules_case("missing-row", data[1:], "states are missing")
rules_case("duplicate-row", data + [data[0]], "appears twice")
rules_case("level-0", with_row(0, ",".join(["0"] + cols[1:])), "level 0")
rules_case("level-10", with_row(0, ",".join(["10"] + cols[1:])), "level 10 is not within 1..9")
rules_case("level-6-in-a-five-level-base", with_row(0, ",".join(["6"] + cols[1:])), "of the 1296 states are missing")
rules_case("green-above", with_row(0, ",".join(cols[:4] + ["9999"] + cols[5:])), "outside the feasible range")
rules_case("green-below", with_row(0, ",".join(cols[:4] + ["1"] + cols[5:])), "outside the feasible range")
rules_case("green-nan", with_row(0, ",".join(cols[:4] + ["NaN"] + cols[5:])), "outside the feasible range")
rules_case("green-inf", with_row(0, ",".join(cols[:4] + ["inf"] + cols[5:])), "outside the feasible range")
rules_case("green-text", with_row(0, ",".join(cols[:4] + ["fifty"] + cols[5:])), "green_a")
rules_case("green-empty", with_row(0, ",".join(cols[:4] + [""] + cols[5:])), "green_a")
rules_case("level-text", with_row(0, ",".join(["one"] + cols[1:])), "road1")
rules_case("level-negative", with_row(0, ",".join(["-1"] + cols[1:])), "road1")
rules_case("level-huge", with_row(0, ",".join(["300"] + cols[1:])), "road1")
rules_case("too-few-columns", with_row(3, ",".join(cols[:3])), "line")
rules_case("too-many-columns", with_row(3, data[3] + ",1,2"), "line")
rules_case("no-header", data, "road1", header=data[0])
rules_case("header-only", [], "states are missing")
rules_case("wrong-header", data, "missing field", header=hdr.replace("green_a", "green"))
rules_case("reps-negative", with_row(0, ",".join(cols[:7] + ["-3"])), "reps")
rules_case("reps-float", with_row(0, ",".join(cols[:7] + ["2.5"])), "reps")
rules_case("std-text", with_row(0, ",".join(cols[:5] + ["wide"] + cols[6:])), "green_std")
rules_case("quote-unclosed", with_row(0, '"' + data[0]), "line")
R.append(("empty-file", "", "states are missing"))
R.append(("binary", "\x00\x01\x02", "rules.csv"))

write_cases("rules", "csv", R)

# ---------------------------------------------------------------- detector maps (maps/)
# Run as `sifrc import atspm` on the shipped slice of the atspm sample.
MAP = open(os.path.join(ROOT, "tests", "data", "atspm", "detector_map.toml")).read()
M = []


def map_case(name, old, new, expect):
    M.append((name, once(MAP, old, new), expect))


first = '2 = { approach = 1, movement = "through-right", role = "advance" }'
map_case("approach-0", first, first.replace("approach = 1", "approach = 0"), "detectors.2.approach")
map_case("approach-5", first, first.replace("approach = 1", "approach = 5"), "detectors.2.approach")
map_case("movement-unknown", first, first.replace('"through-right"', '"straight"'), "straight")
map_case("role-unknown", first, first.replace('"advance"', '"loop"'), "loop")
map_case("role-missing", first, first.replace(', role = "advance"', ""), "role")
map_case("detector-0", first, first.replace("2 =", "0 =", 1), "detectors.0")
map_case("detector-256", first, first.replace("2 =", "256 =", 1), "detectors.256")
map_case("detector-text", first, first.replace("2 =", "two =", 1), "detectors.two")
map_case("mapped-and-ignored", "ignore = [4,", "ignore = [2, 4,", "both mapped and ignored")
map_case("unknown-field", "controller = 1136", "controller = 1136\ncolour = 1", "colour")
map_case("controller-text", "controller = 1136", 'controller = "main street"', "main street")
map_case("duplicate-detector", first, first + "\n" + first, "duplicate")
map_case("table-unclosed", "[detectors]", "[detectors", "map.toml:")
M.append(("no-detectors", MAP[: MAP.index("[detectors]")] + "[detectors]\n", "maps no detector"))
M.append(("none-fires", MAP[: MAP.index("[detectors]")] + '[detectors]\n200 = { approach = 1, movement = "all", role = "advance" }\n', "no mapped detector fired"))
M.append(("empty-file", "", "detectors"))
# Detectors given by NEMA phase and function, on the built-in (paper) intersection.
by_phase = '2 = { phase = 2, function = "Advance" }'
map_case("phase-absent", first, by_phase.replace("phase = 2", "phase = 5"), "detectors.2.phase: phase 5 is not a phase of the intersection")
map_case("phase-9", first, by_phase.replace("phase = 2", "phase = 9"), "detectors.2.phase: phase 9 is not a phase")
map_case("phase-text", first, by_phase.replace("phase = 2", 'phase = "two"'), "expected u32")
map_case("function-unknown", first, by_phase.replace('"Advance"', '"Loop"'), "function 'Loop' is not one sifrc knows")
map_case("function-missing", first, by_phase.replace(', function = "Advance"', ""), "detectors.2.function: missing")
map_case("phase-and-approach", first, by_phase.replace("phase = 2", "phase = 2, approach = 1"), "either its approach and movement or its phase")
map_case("phase-and-movement", first, by_phase.replace("phase = 2", 'phase = 2, movement = "left"'), "detectors.2.movement")
map_case("phase-role-and-function", first, by_phase.replace("phase = 2", 'phase = 2, role = "advance"'), "its role or its function")
map_case("approach-without-movement", first, '2 = { approach = 1, role = "advance" }', "detectors.2.movement: missing")
write_cases("maps", "toml", M)

# ---------------------------------------------------------------- count CSVs (counts/)
# Run as `sifrc import counts`.
TMC = "start,N_L,N_T,N_R,E_L,E_T,E_R,S_L,S_T,S_R,W_L,W_T,W_R\n07:00,10,80,10,5,40,5,12,95,14,6,38,7\n07:15,20,60,20,6,48,6,15,102,11,4,41,9\n07:30,12,70,15,5,44,6,13,99,12,5,40,8\n"
T = []


def counts_case(name, old, new, expect):
    T.append((name, once(TMC, old, new), expect))


counts_case("uneven-spacing", "07:30,", "07:45,", "evenly spaced")
counts_case("not-in-order", "07:30,", "06:45,", "evenly spaced")
counts_case("repeated-start", "07:15,", "07:00,", "tmc.csv:4: start '07:00' is not after the row before")
counts_case("negative-count", "07:15,20,", "07:15,-20,", "not a count")
counts_case("text-count", "07:15,20,", "07:15,many,", "'many' is not a count")
counts_case("empty-cell", "07:15,20,", "07:15,,", "not a count")
counts_case("infinite-count", "07:15,20,", "07:15,inf,", "not a count")
counts_case("bad-start", "07:15,", "7:15 am,", "'7:15 am'")
counts_case("start-25h", "07:15,", "25:15,", "'25:15'")
counts_case("unknown-column", "W_R", "W_sideways", "W_sideways")
counts_case("unknown-approach", "W_R", "X_R", "X_R")
counts_case("no-start-column", "start,", "begin,", "begin")
counts_case("too-few-fields", "07:30,12,70,15,5,44,6,13,99,12,5,40,8", "07:30,12,70", "fields")
T.append(("backwards", "\n".join(TMC.split("\n")[:1] + TMC.split("\n")[2:0:-1]) + "\n", "not after the row before"))
T.append(("header-only", TMC.split("\n")[0] + "\n", "no rows"))
T.append(("one-row", "\n".join(TMC.split("\n")[:2]) + "\n", "one row"))
T.append(("only-start", "start\n07:00\n07:15\n", "no movement column"))
T.append(("empty-file", "", "no interval start column"))
write_cases("counts", "csv", T)

# ---------------------------------------------------------------- checkpoints (checkpoints/)
# The first line of each is replaced by the real fingerprint before the test resumes from it.
import json

d = fresh("checkpoints")
small = once(DEFAULT, 'name = "abshar-imitation"', 'name = "small"\nperiods = 3')
for k in range(4):  # keep three periods of every array
    pass
import re


def first_three(m):
    nums = [x for x in re.findall(r"-?[\d.]+", m.group(1))][:3]
    return "arrivals = [" + ", ".join(nums) + "]"


small = re.sub(r"arrivals = \[(.*?)\]", first_three, small, flags=re.S)
small = small.replace('segments = ["06:00", "07:00", "09:30", "12:00", "14:30", "16:30", "19:30"]', 'segments = ["06:00"]')
with open(os.path.join(d, "small.toml"), "w") as f:
    f.write(small)

FP = '"FINGERPRINT"'
E = []


def ckpt(name, lines, expect):
    with open(os.path.join(d, name + ".jsonl"), "w") as f:
        f.write("\n".join(lines) + "\n")
    E.append((name, expect))


# sweep: 2 days x (fixed, pretimed, realtime), 3 periods, internal reps 1.
def plan(cycle, a, b):
    """A plan of the paper's phasing: phase A's green a on NEMA 2 and 6, B's b on 4 and 8."""
    return {"cycle": cycle, "green": [0, a, 0, b, 0, a, 0, b]}


FIXED = plan(120, 56, 56)


def decision(plan=None, evaluations=0, jobs=0, compute_s=0.0):
    return {"plan": plan or FIXED, "evaluations": evaluations, "jobs": jobs, "compute_s": compute_s,
            "distrusted": [None, None, None, None]}


def record(level, period, decisions):
    return json.dumps({"level": level, "period": period, "decisions": decisions})


def day(realtime=None, pretimed=None):
    return [decision(), decision(pretimed or PRETIMED), realtime or decision(FIXED, 103, 103)]


# The pretimed plan of small.toml is computed by the tool; the test fills it in for "PRETIMED".
PRETIMED = {"cycle": 120, "green": "PRETIMED"}
good = day() + day()
ckpt("sweep-level-out-of-range", [FP, record(0, 0, good), record(1, 0, good)], "record 2 is for level 1 period 0")
ckpt("sweep-period-swapped", [FP, record(0, 1, good)], "record 1 is for level 0 period 1")
ckpt("sweep-period-repeated", [FP, record(0, 0, good), record(0, 0, good)], "expected level 0 period 1")
ckpt("sweep-too-few-decisions", [FP, record(0, 0, good[:5])], "5 decisions, expected 6")
ckpt("sweep-too-many-decisions", [FP, record(0, 0, good + good[:1])], "7 decisions, expected 6")
ckpt("sweep-green-119", [FP, record(0, 0, day(decision(plan(120, 119, 1), 103, 103)) + day())], "not feasible")
ckpt("sweep-cycle-0", [FP, record(0, 0, day(decision(plan(0, 50, 50), 103, 103)) + day())], "not feasible")
ckpt("sweep-cycle-huge", [FP, record(0, 0, day(decision(plan(100000, 50, 50), 103, 103)) + day())], "not feasible")
ckpt("sweep-fixed-not-schedule", [FP, record(0, 0, [decision(plan(120, 50, 62))] + good[1:])], "not its schedule")
ckpt("sweep-evaluations-too-many", [FP, record(0, 0, day(decision(FIXED, 500, 500)) + day())], "not one of its searches")
ckpt("sweep-jobs-mismatch", [FP, record(0, 0, day(decision(FIXED, 103, 7)) + day())], "not one of its searches")
ckpt("sweep-fixed-searched", [FP, record(0, 0, [decision(FIXED, 3, 3)] + good[1:])], "not one of its searches")
ckpt("sweep-compute-negative", [FP, record(0, 0, day(decision(FIXED, 103, 103, -1.0)) + day())], "is not a time")
ckpt("sweep-nan", [FP, record(0, 0, good).replace('"compute_s": 0.0', '"compute_s": NaN', 1)], "partial.jsonl:2")
ckpt("sweep-truncated", [FP, record(0, 0, good)[:-20]], "partial.jsonl:2")
ckpt("sweep-not-json", [FP, "hello"], "partial.jsonl:2")
ckpt("sweep-missing-field", [FP, record(0, 0, good).replace('"level": 0, ', "")], "missing field `level`")
ckpt("sweep-wrong-type", [FP, record(0, 0, good).replace('"period": 0', '"period": "zero"')], "partial.jsonl:2")
ckpt("sweep-unknown-fault", [FP, record(0, 0, good).replace("null", '"gremlins"', 1)], "partial.jsonl:2")
ckpt("sweep-other-fingerprint", ['"sifrc sweep: something else"', record(0, 0, good)], "other settings")
ckpt("sweep-no-fingerprint", [record(0, 0, good)], "other settings")
ckpt("sweep-negative-green", [FP, record(0, 0, day(decision(plan(120, -5, 117), 103, 103)) + day())], "partial.jsonl:2")

# rule base: reps 1, seed 1, the built-in scenario.
def rule(k, green=56.0, std=0.0, within=1.0, reps=1):
    levels = [(k // 125) % 5 + 1, (k // 25) % 5 + 1, (k // 5) % 5 + 1, k % 5 + 1]
    return json.dumps({"road1": levels[0], "road2": levels[1], "road3": levels[2], "road4": levels[3],
                       "green_a": green, "green_std": std, "within_2s": within, "reps": reps})


good_rules = [rule(k) for k in range(3)]
ckpt("rules-700-rows", [FP] + [rule(k % 625) for k in range(700)], "row 626")
ckpt("rules-duplicate-state", [FP, rule(0), rule(0)], "row 2 is state [1, 1, 1, 1], expected [1, 1, 1, 2]")
ckpt("rules-out-of-order", [FP, rule(1)], "row 1 is state [1, 1, 1, 2]")
ckpt("rules-level-9", [FP, rule(0).replace('"road4": 1', '"road4": 9')], "row 1 is state [1, 1, 1, 9]")
ckpt("rules-green-9999", [FP, rule(0, green=9999)], "green_a 9999")
ckpt("rules-green-negative", [FP, rule(0, green=-3)], "green_a -3")
ckpt("rules-green-nan", [FP, rule(0).replace('"green_a": 56.0', '"green_a": NaN')], "partial.jsonl:2")
ckpt("rules-green-null", [FP, rule(0).replace('"green_a": 56.0', '"green_a": null')], "partial.jsonl:2")
ckpt("rules-reps-mismatch", [FP, rule(0, reps=100)], "reps 1 expected")
ckpt("rules-within-above-1", [FP, rule(0, within=1.5)], "within_2s")
ckpt("rules-std-negative", [FP, rule(0, std=-1)], "green_std")
ckpt("rules-truncated", [FP] + good_rules[:2] + [good_rules[2][:30]], "partial.jsonl:4")
ckpt("rules-other-fingerprint", ['"another header"'] + good_rules, "other settings")
ckpt("rules-level-text", [FP, rule(0).replace('"road1": 1', '"road1": "one"')], "partial.jsonl:2")

with open(os.path.join(d, "expect.tsv"), "w") as f:
    for name, expect in E:
        f.write(f"{name}.jsonl\t{expect}\n")

# ---------------------------------------------------------------- command lines (args.tsv)
A = [
    ("--window 4294967241 s is longer", "compare --methods fuzzy-real --window 4294967241"),
    ("--window", "compare --window=-1"),
    ("--internal-reps must be within", "compare --internal-reps 0"),
    ("STEP must be at least 1", "compare --methods realtime-cycle --cycles 60:180:0"),
    ("is not FIRST:LAST:STEP", "compare --methods realtime-cycle --cycles 60-180"),
    ("no cycle in it holds", "compare --methods realtime-cycle --cycles 10:17:1"),
    ("no cycle in it holds", "sweep --methods fuzzy-real-cycle --cycles 3610:3700:20"),
    ("more than 1000 cycle lengths", "compare --cycles 60:4000:1"),
    ("--internal-reps must be within", "compare --internal-reps 1000000000"),
    ("--internal-reps", "compare --internal-reps many"),
    ("--methods", "compare --methods fuzzy,magic"),
    ("--prediction", "compare --prediction psychic"),
    ("--backend", "compare --backend tpu"),
    ("--seed", "compare --seed=-1"),
    ("--seed", "compare --seed 18446744073709551616"),
    ("--faults 'drop=2'", "compare --faults drop=2"),
    ("--faults", "compare --faults gremlins=0.1"),
    ("--faults", "compare --faults drop"),
    ("--max-memory", "compare --max-memory lots"),
    ("--max-memory", "compare --max-memory 0"),
    ("would need about", "compare --max-memory 1K"),
    ("--out", "compare --out ''"),
    ("a path must be non-empty, with no control characters", "compare --out $'a\\nb'"),
    ("--config", "compare --config $'a\\nb.toml'"),
    ("missing.toml", "compare --config missing.toml"),
    ("unexpected argument", "compare --colour red"),
    ("unrecognized subcommand", "optimise"),
    ("--days must be at least 1", "sweep --days 0"),
    ("would need about", "sweep --days 1000000000000"),
    ("--days", "sweep --days 1e3"),
    ("more than 1000 levels", "sweep --demand-scale 0.001:1.001:0.001"),
    ("STEP must be positive", "sweep --demand-scale 1:2:0"),
    ("STEP must be positive", "sweep --demand-scale 2:1:0.1"),
    ("not numbers", "sweep --demand-scale a:b:c"),
    ("wrong number of parts", "sweep --demand-scale 1:2"),
    ("scales must be positive", "sweep --demand-scale=-1"),
    ("1.000e300", "sweep --demand-scale 1e300"),
    ("an empty setting", "sweep --faults none;drop=0.1;"),
    ("--reps must be at least 1", "rulebase --reps 0"),
    ("is a folder; give a file name", "rulebase --out ."),
    ("would need about", "rulebase --reps 1000000000000"),
    ("--chunk must be within", "rulebase --chunk 0"),
    ("--chunk must be within", "rulebase --resume --chunk 18446744073709551615"),
    ("not four levels", "rulebase --explain 1,2,3"),
    ("not four levels", "rulebase --explain 0,1,1,1"),
    ("not four levels", "rulebase --explain 6,1,1,1"),
    ("not four levels 1-3", "rulebase --levels 3 --explain 4,1,1,1"),
    ("has no [[crosswalk]] for them to walk on", "export-sumo --pedestrians"),
    ("--levels: a rule base has 2 to 9 density levels (the paper's 5), not 1", "rulebase --levels 1"),
    ("density levels (the paper's 5), not 10", "rulebase --levels 10"),
    ("not four levels", "rulebase --explain 1e308,1,1,1"),
    ("density 1.000e308", "rulebase --explain 1e308,1.0,1,1"),
    ("not four levels", "rulebase --explain=-1.0,1,1,1"),
    ("not four levels", "rulebase --explain NaN,1.0,1,1"),
    ("--cycle 10: the phases' minimum greens and change intervals do not fit", "phasing --cycle 10"),
    ("--cycle 0: not a cycle of 1..=3600 s", "phasing --cycle 0"),
    ("--split-step and --candidates must be at least 1", "phasing --split-step 0"),
    ("--split-step and --candidates must be at least 1", "phasing --candidates 0"),
    ("'sixty' is not PHASE:SECONDS", "phasing --plan sixty"),
    ("phase 4 has no green", "phasing --plan 2:56,6:56,8:56"),
    ("phase 3 is in no ring", "phasing --plan 2:56,3:56,6:56,8:56"),
    ("phase 2 is given twice", "phasing --plan 2:56,2:56,4:56,6:56,8:56"),
    ("phase 4's 4 s is below its minimum green of 5 s", "phasing --plan 2:56,4:4,6:56,8:4"),
    ("ring 1 runs 60 s and ring 2 59 s", "phasing --plan 2:56,4:56,6:55,8:56"),
    ("its phases run a 120 s cycle, not --cycle 100", "phasing --plan 2:56,4:56,6:56,8:56 --cycle 100"),
    ("longer than the longest of 3600 s", "phasing --plan 2:4294967295,4:56,6:4294967295,8:56"),
    ("is neither `fixed`, `webster`", "simulate --plan sixty"),
    ("outside the feasible range", "simulate --plan 108"),
    ("outside the feasible range", "simulate --plan 0"),
    ("is neither `fixed`, `webster`", "simulate --plan=-5"),
    # The paper's two-phase methods and its rule base on another phasing; SUMO's NEMA controller for
    # a method other than the actuated one.
    ("method fuzzy runs on the paper's intersection only", "compare -c configs/abshar-protected.toml --methods fuzzy"),
    ("method fuzzy-real runs on the paper's intersection only", "sweep -c configs/abshar-protected.toml --methods fixed,fuzzy-real"),
    ("a rule base runs on the paper's intersection only", "rulebase -c configs/abshar-protected.toml"),
    ("method fuzzy-real runs on the paper's intersection only", "export-sumo -c configs/abshar-protected.toml"),
    ("--nema writes SUMO's NEMA controller for the actuated method", "export-sumo --method fixed --nema"),
    ("method fuzzy-real runs on the paper's intersection only", "export-atspm -c configs/abshar-protected.toml"),
    # A log holds at most as many days as import atspm reads back into one scenario.
    ("--days 0: must be within 1..=31", "export-atspm --days 0"),
    ("--days 32: must be within 1..=31 (the longest log import atspm reads back)", "export-atspm --days 32"),
    ("--days", "export-atspm --days 18446744073709551616"),
    ("--date 2024-13-01: is not a date (YYYY-MM-DD)", "export-atspm --date 2024-13-01"),
    ("--date yesterday: is not a date", "export-atspm --date yesterday"),
    ("one green is phase A's", "simulate -c configs/abshar-protected.toml --plan 50"),
    ("phase 8 has no green", "simulate -c configs/abshar-protected.toml --plan 1:10,2:40,4:40,5:10,6:40"),
    ("--split-step", "compare --methods realtime --split-step 0"),
    ("--candidates", "compare --methods realtime --candidates 0"),
    ("--horizon within", "bench --horizon 4294967295"),
    ("--tables must be at least 1", "bench --tables 0"),
    ("--runs within", "bench --runs 0"),
    ("would need about", "bench --tables 100000000"),
    ("expected I/N (e.g. 2/8), slurm or slurm/N", "sweep --shard x"),
    ("shards are numbered 0..3", "sweep --shard 4/4"),
    ("N must be within", "rulebase --shard 0/0"),
    ("I 'a' is not a whole number", "rulebase --shard a/2"),
    ("SLURM_ARRAY_TASK_ID is not set", "sweep --shard slurm"),
    ("SLURM_ARRAY_TASK_ID is not set", "rulebase --shard slurm/4"),
    ("700 shards for only 625 states", "rulebase --shard 1/700"),
    ("101 shards for only 100 days x levels", "sweep --shard 0/101"),
    ("cannot be used with", "rulebase --explain 3,1,3,1 --shard 0/2"),
    ("no-such-folder: no such folder", "merge no-such-folder"),
    ("required arguments were not provided", "merge"),
    ("not a shard folder", "merge ."),
]
with open(os.path.join(HERE, "args.tsv"), "w") as f:
    for expect, args in A:
        f.write(f"{expect}\t{args}\n")
print(len(C), "configs,", len(R), "rule bases,", len(M), "detector maps,", len(T), "count CSVs,", len(E),
      "checkpoints,", len(A), "command lines:", len(C) + len(R) + len(M) + len(T) + len(E) + len(A))
