# Bad input: Python exceptions of agglofit's error classes, with the path-precise messages.
import json

import numpy as np
import pytest

import agglofit
from conftest import tiny_scenario


def test_an_unknown_scenario_key_is_named_with_its_json_path():
    s = tiny_scenario()
    s["sample"]["particle"] = 300
    with pytest.raises(agglofit.ConfigError, match=r"\$\.sample\.particle: unknown key") as e:
        agglofit.run_scenario(s)
    assert "particles" in str(e.value)  # the known keys are listed
    assert isinstance(e.value, agglofit.Error) and isinstance(e.value, RuntimeError)


def test_a_bad_value_in_a_scenario_file_names_the_file_and_the_path(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"sample": {"particles": -5}}))
    with pytest.raises(agglofit.ConfigError, match=r"bad\.json: \$\.sample\.particles: got -5"):
        agglofit.run_scenario(str(path))


def test_a_bad_override_is_refused():
    with pytest.raises(agglofit.Error, match=r"engine\.bond\.E_b_Pa"):
        agglofit.run_scenario(tiny_scenario(), set=["engine.bond.E_b_Pa=-1"])


def test_a_bad_csv_cell_names_the_file_line_and_column(tmp_path):
    path = tmp_path / "curve.csv"
    path.write_text("dLD,sigma1_MPa\n0.001,0.1\n0.002,abc\n")
    with pytest.raises(agglofit.CurveError, match=r"curve\.csv:3: column 'sigma1_MPa': 'abc' is not a number"):
        agglofit.classify(path)


def test_unsorted_arrays_are_refused_by_the_classifier():
    dld = np.linspace(0.0, 0.05, 40)[::-1]
    with pytest.raises(agglofit.CurveError):
        agglofit.classify({"dLD": dld, "sigma1_MPa": np.ones_like(dld)})


def test_a_damaged_checkpoint_is_a_checkpoint_error(tmp_path):
    path = tmp_path / "4_relaxation.ckpt"
    path.write_bytes(b"not a checkpoint")
    with pytest.raises(agglofit.CheckpointError, match="4_relaxation.ckpt"):
        agglofit.run_scenario(from_checkpoint=path)


def test_an_unknown_fit_parameter_names_itself(source_dir):
    with pytest.raises(ValueError, match="unknown fit parameter 'not_a_parameter'; known: E_b, sigma_c"):
        agglofit.fit(source_dir / "data/twins/fig11/brittle.csv", tiny_scenario(), parameters=["not_a_parameter"])


def test_characterise_needs_both_bond_parameters_and_readable_facts(source_dir, tmp_path):
    curve = source_dir / "data/twins/fig11/brittle.csv"
    facts = source_dir / "data/paper_facts.json"
    with pytest.raises(ValueError, match="must include both"):
        agglofit.characterise(curve, tiny_scenario(), facts=facts, parameters=["E_b"])
    with pytest.raises(agglofit.Error, match="no_facts.json"):
        agglofit.characterise(curve, tiny_scenario(), facts=tmp_path / "no_facts.json")


def test_a_bad_conditions_file_of_the_gap_names_the_file_and_the_path(source_dir, tmp_path):
    curve = source_dir / "data/twins/fig11/brittle.csv"
    conditions = tmp_path / "conditions.json"
    conditions.write_text(json.dumps({"conditions": [{"name": "a", "curves": 3}]}))
    with pytest.raises(ValueError, match=r"conditions\.json: /conditions/0/curves: expected a non-empty array"):
        agglofit.gap([curve], tiny_scenario(), conditions=conditions)
