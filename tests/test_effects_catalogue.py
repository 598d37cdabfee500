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


def test_a_wrong_ride_kind_is_named_with_what_is_valid(tmp_path):
    text = CATALOGUE.read_text(encoding="utf-8").replace(
        "rides: [buffer run, emergency stop, brake test]", "rides: [buffer run, lift test]")
    bad = tmp_path / "effects.yaml"
    bad.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError, match=r"effects\.brake_torque\.rides: \['lift test'\] "
                                         r"\(valid: normal ride, buffer run"):
        load_catalogue(bad)
    assert load_catalogue()["brake_torque"]["rides"] == ["buffer run", "emergency stop",
                                                        "brake test"]


def test_a_channel_an_effect_cannot_name_is_refused_with_what_is_valid(tmp_path):
    text = CATALOGUE.read_text(encoding="utf-8").replace(
        "    channels: [acc_z]   # the floor under the sensor", "    channels: [acc_w]")
    bad = tmp_path / "effects.yaml"
    bad.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError, match=r"effects\.floor_mode\.channels: \['acc_w'\] \(valid: "
                                         r"a list of the channels it can show in, of acc_x"):
        load_catalogue(bad)
