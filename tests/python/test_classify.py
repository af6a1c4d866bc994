# classify: shipped curves against the paper's labels, and the probabilities' own rules.
import numpy as np
import pytest

import agglofit

MODES = {"brittle": "brittle", "semi_brittle": "semi-brittle", "ductile": "ductile"}


def probabilities(c):
    return np.array([c["probability"][k] for k in ("brittle", "semi_brittle", "ductile")])


@pytest.mark.parametrize("name", sorted(MODES))
def test_fig11_twins_get_the_papers_label(source_dir, name):
    r = agglofit.classify(source_dir / "data/twins/fig11" / f"{name}.csv")
    (c,) = r["curves"]
    assert "combined" not in r
    assert c["mode"] == MODES[name]
    p = probabilities(c)
    assert p.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all((p >= 0) & (p <= 1))
    assert c["mode"] == list(MODES.values())[int(np.argmax(p))]


def test_replicates_combine_as_the_mean_of_their_probabilities(source_dir):
    files = sorted((source_dir / "data/twins/ps_153MPa").glob("replicate_*.csv"))
    r = agglofit.classify(files)
    assert len(r["curves"]) == len(files) == 3
    mean = np.mean([probabilities(c) for c in r["curves"]], axis=0)
    np.testing.assert_allclose(probabilities(r["combined"]), mean, rtol=1e-12)
    assert r["combined"]["curves"] == 3


def test_arrays_classify_like_the_file_they_came_from(source_dir):
    path = source_dir / "data/twins/fig11/brittle.csv"
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    values = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    arrays = {name: values[:, k] for k, name in enumerate(names)}
    from_file = agglofit.classify(path)["curves"][0]
    from_arrays = agglofit.classify(arrays)["curves"][0]
    assert from_arrays["mode"] == from_file["mode"]
    assert from_arrays["probability"] == pytest.approx(from_file["probability"], rel=1e-9)


def test_a_simulated_curve_classifies_with_probabilities_summing_to_one(tiny_run):
    (c,) = agglofit.classify(tiny_run["result"]["curve"])["curves"]
    assert probabilities(c).sum() == pytest.approx(1.0, abs=1e-12)
    assert c["features"]["break_rate_peak"] is not None  # the simulation's columns were read


def test_a_rule_given_as_a_dict_or_a_file_changes_only_what_it_names(source_dir, tmp_path):
    # The brittleness margin does not depend on the logistic gain; P(brittle | failed) is
    # L(gain x margin) (calibration/breakage_mode.h), so doubling the gain is checked by that formula.
    path = source_dir / "data/twins/fig11/semi_brittle.csv"
    (shipped,) = agglofit.classify(path)["curves"]
    (steeper,) = agglofit.classify(path, rule={"gain": 4.0})["curves"]
    assert steeper["brittleness_margin"] == shipped["brittleness_margin"]
    p = steeper["probability"]
    p_brittle_if_failed = p["brittle"] / (p["brittle"] + p["semi_brittle"])
    assert p_brittle_if_failed == pytest.approx(1 / (1 + np.exp(-4.0 * shipped["brittleness_margin"])), rel=1e-12)
    rule_file = tmp_path / "rule.json"
    rule_file.write_text('{"gain": 4.0, "training": {"note": "ignored"}}')
    (from_file,) = agglofit.classify(path, rule=rule_file)["curves"]
    assert from_file["probability"] == steeper["probability"]
    with pytest.raises(ValueError, match=r"rule: \$\.gian: not a field of the breakage rule"):
        agglofit.classify(path, rule={"gian": 4.0})
