"""`cosim gap` (sim-to-real gap issue, first part): planted differences are found where they
were planted; bad input gets a clear message. The 'measured' rides are recordings made from
the model (another noise seed) with one thing changed."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from elevator_helpers import SPECS

from cosim.cli.main import main
from cosim.errors import GapError, RecordingError
from cosim.gap.report import run_gap
from cosim.master.run import simulate
from cosim.rides.synthetic import write_recording
from cosim.spec.load import load_spec

E1 = SPECS / "elevator1.yaml"


def _measured(tmp_path, name, sets, post=None):
    res = simulate(E1, tmp_path / f"{name}_run.csv", overrides=sets, seed=11, stop_time=25.0)
    rec = write_recording(res.csv, tmp_path / f"{name}.csv", rate=1000.0, seed=5,
                          spec=load_spec(E1, sets))
    if post is not None:
        post(rec)
    return rec


def test_shifted_floor_mode_is_found_in_the_vertical_high_bands(tmp_path):
    rec = _measured(tmp_path, "floor", ["car.floor_frequency=75"])
    r = run_gap(E1, rec, tmp_path / "out", figures=False)
    assert r["gap"] > r["floor"]
    top = r["top"][0]["where"]
    assert top[0] == "acc_z" and (top[2] == "lsd" or top[2] in ("band_79.4Hz", "band_63.1Hz",
                                                                 "band_100Hz"))
    lines = [d for d in r["lines"] if d["axis"] == "acc_z"]
    assert any(abs(d["frequency_hz"] - 87) < 3 and d["in"] == "simulated" for d in lines)


def test_rail_bump_is_found_at_its_height(tmp_path):
    bump = ["car.rail_bump_height=9.0", "car.rail_bump=0.002", "car.rail_bump_channel=1",
            "car.rail_bump_length=0.2"]
    rec = _measured(tmp_path, "bump", bump)
    r = run_gap(E1, rec, tmp_path / "out", figures=True)
    lateral = [d for d in r["along_shaft_top"] if d["axis"] == "acc_y"]
    assert lateral, r["along_shaft_top"]
    # the bump is met by the top and the bottom shoes: car floor at 9 - 2.55 and 9 - 0.05
    assert min(abs(lateral[0]["height_m"] - h) for h in (6.45, 8.95)) <= 1.0
    assert (tmp_path / "out" / "report.html").read_text().startswith("<!doctype html>")


def test_supply_line_is_found_with_its_order(tmp_path):
    def add_line(rec):
        text = rec.read_text().splitlines()
        head = text[1].split(",")
        rows = np.array([[float(x) for x in line.split(",")] for line in text[2:]])
        rows[:, head.index("acc_z")] += 0.03 * np.sin(2 * np.pi * 37.45 * rows[:, 0])
        rec.write_text("\n".join(text[:2] + [",".join(repr(x) for x in r) for r in
                                            rows.tolist()]) + "\n")

    rec = _measured(tmp_path, "line", [], add_line)
    r = run_gap(E1, rec, tmp_path / "out", figures=False)
    line = next(d for d in r["lines"] if d["axis"] == "acc_z" and d["in"] == "measured")
    assert line["frequency_hz"] == pytest.approx(37.45, abs=0.5)
    assert line["order"] == pytest.approx(20.0, abs=0.3)  # 20 pole pairs x rotation
    band = next(f for f in r["features"] if f["channel"] == "acc_z" and
                f["phase"] == "constant_speed" and f["feature"] == "band_39.8Hz")
    assert band["value"] > 0.5  # the measured band holds the line: e^0.5 = 1.6x the RMS


def test_bad_input(tmp_path, capsys):
    rec = _measured(tmp_path, "base", [])
    side = yaml.safe_load(rec.with_suffix(".yaml").read_text())
    side["run"]["to_floor"] = 12
    bad = tmp_path / "far.csv"
    bad.write_text(rec.read_text())
    bad.with_suffix(".yaml").write_text(yaml.safe_dump(side))
    with pytest.raises(GapError, match="floors 1..7"):
        run_gap(E1, bad, tmp_path / "o1", figures=False)
    del side["run"]["to_floor"]
    bad.with_suffix(".yaml").write_text(yaml.safe_dump(side))
    with pytest.raises(GapError, match="from_floor / run.to_floor"):
        run_gap(E1, bad, tmp_path / "o2", figures=False)
    nan = tmp_path / "holes.csv"
    lines = rec.read_text().splitlines()
    lines[500] = ",".join(["0.5"] + [""] * (len(lines[1].split(",")) - 1))
    nan.write_text("\n".join(lines[:2] + [lines[2]] + [lines[3]] + ["0.0,1,2"]) + "\n")
    with pytest.raises(RecordingError):
        run_gap(E1, nan, tmp_path / "o3", figures=False)
    assert main(["gap", "--spec", str(E1), "--measured", str(bad), "--out",
                 str(tmp_path / "o4")]) == 1
    assert "from_floor" in capsys.readouterr().err


def test_events_locked_to_the_shaft_or_to_time(tmp_path):
    """An up and a down ride, each with a rail bump at 9 m (shaft) and a burst 6 s after the
    start (time, say a door operator; 40 mg, some 6x the lateral RMS of its 1 m bin, where
    an event must stand 3 scatters of two seeds' bins, ln 1.2-1.3 here): the bump recurs at
    one car height, the burst at one time."""
    from cosim.gap.report import run_gaps

    bump = ["car.rail_bump_height=9.0", "car.rail_bump=0.002", "car.rail_bump_channel=1",
            "car.rail_bump_length=0.2"]

    def burst(rec):
        text = rec.read_text().splitlines()
        head = text[1].split(",")
        rows = np.array([[float(x) for x in line.split(",")] for line in text[2:]])
        v = rows[:, head.index("velocity")]
        start = rows[np.argmax(np.abs(v) > 0.002), 0]
        t = rows[:, 0] - start - 6.0
        rows[:, head.index("acc_y")] += 0.4 * np.exp(-(t / 0.15) ** 2) * np.sin(40 * t)
        rec.write_text("\n".join(text[:2] + [",".join(repr(x) for x in r) for r in
                                            rows.tolist()]) + "\n")

    up = ["controller.start_floor=1", "controller.target_floor=7", "car.initial_position=0.0",
          "hoisting.initial_position=0.0"]
    rides = [_measured(tmp_path, "down", bump, burst), _measured(tmp_path, "up", bump + up,
                                                                burst)]
    r = run_gaps(E1, rides, tmp_path / "out", figures=False)
    verdicts = [d for d in r["locking"] if d.get("axis") == "acc_y"]
    shaft = [d for d in verdicts if d["verdict"] == "locked to the shaft"]
    timed = [d for d in verdicts if d["verdict"] == "locked to time"]
    assert any(min(abs(d["height_m"] - h) for h in (6.45, 8.95)) <= 1.0 for d in shaft), r
    assert any(abs(d["time_after_start_s"] - 6.0) <= 1.0 for d in timed), r


def test_sidecar_naming_another_elevator_is_reported(tmp_path):
    from cosim.gap.report import reproduction
    from cosim.rides.recording import Ride

    t = np.arange(0, 1, 0.01)
    ride = Ride(t, {a: 0 * t for a in ("acc_x", "acc_y", "acc_z")}, "down", "measured",
                {"elevator": "elevator9", "run": {"from_floor": 7, "to_floor": 1},
                 "load_kg": 120})
    sets, warnings, stop = reproduction(E1, ride, {"constants.load": 90})
    assert any("names elevator 'elevator9'" in w for w in warnings)
    assert any("--set constants.load=90 wins" in w for w in warnings)
    assert sets["constants.load"] == 90 and sets["controller.start_floor"] == 7
    assert stop > 20.0
