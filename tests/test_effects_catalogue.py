"""The effects catalogue (groundwork for the effects issue): every required effect is named;
each effect 'in the FMUs' maps to parameters that exist, with its neutral value the nominal
Elevator 1 spec's value (so the neutral run is the nominal run)."""

from __future__ import annotations

import pytest
from elevator_helpers import SPECS

from cosim import build_plan, load_spec
from cosim.diagnosis.catalogue import CATALOGUE, load_catalogue

REQUIRED = {"rail_misalignment", "rail_joint_step", "sheave_eccentricity",
            "supply_torque_ripple", "slot_torque_ripple", "rope_stiffness", "floor_mode",
            "motor_mount_stiffness", "guide_shoe_friction", "roller_preload", "shoe_clearance",
            "flat_roller", "brake_torque", "load_imbalance", "counterweight_mass",
            "profile_mismatch", "sensor_tilt"}


def test_catalogue_names_and_neutral_values():
    effects = load_catalogue()
    assert REQUIRED <= set(effects)
    spec = load_spec(SPECS / "elevator1.yaml")
    plan = build_plan(spec)
    for name, e in effects.items():
        if e["status"] != "in the FMUs":
            assert not e["parameters"], name
            continue
        assert e["parameters"], name
        for param, d in e["parameters"].items():
            comp, key = param.split(".", 1)
            lo, hi = d["bounds"]
            assert lo <= d["neutral"] <= hi or d["neutral"] < -1e8, (name, param)
            if comp == "constants":
                assert spec.constants[key] == d["neutral"], (name, param)
                continue
            var = plan.infos[comp].variables[key]
            value = spec.components[comp].parameters.get(key, var.start)
            assert float(value) == float(d["neutral"]), (name, param, value)


def _changed(tmp_path, old: str, new: str):
    """The shipped catalogue with one line changed, in tmp_path."""
    text = CATALOGUE.read_text(encoding="utf-8")
    assert old in text
    bad = tmp_path / "effects.yaml"
    bad.write_text(text.replace(old, new), encoding="utf-8")
    return bad


@pytest.mark.parametrize("old, new, message", [
    ("rides: [buffer run, emergency stop, brake test]", "rides: [buffer run, lift test]",
     r"effects\.brake_torque\.rides: \['lift test'\] \(valid: normal ride, buffer run"),
    ("    channels: [acc_z]   # the floor under the sensor", "    channels: [acc_w]",
     r"effects\.floor_mode\.channels: \['acc_w'\] \(valid: a list of the channels it can "
     r"show in, of acc_x"),
])
def test_a_wrong_ride_kind_or_channel_is_named_with_what_is_valid(tmp_path, old, new, message):
    with pytest.raises(ValueError, match=message):
        load_catalogue(_changed(tmp_path, old, new))
    assert load_catalogue()["brake_torque"]["rides"] == ["buffer run", "emergency stop",
                                                        "brake test"]
