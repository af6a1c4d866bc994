# run_scenario: the protocol on a tiny scenario, its arrays and what Eq. 1 and the bond counts demand.
import math

import numpy as np

import agglofit
from conftest import tiny_scenario

STAGES = ["filling", "compaction", "unloading", "relaxation", "diametral"]


def test_curve_arrays_have_one_length_and_dld_rises(tiny_run):
    curve = tiny_run["result"]["curve"]
    lengths = {name: len(a) for name, a in curve.items()}
    assert len(set(lengths.values())) == 1, lengths
    n = lengths["dLD"]
    assert n == tiny_run["result"]["curve_rows"] > 10
    assert all(isinstance(a, np.ndarray) and a.shape == (n,) for a in curve.values())
    assert np.all(np.diff(curve["dLD"]) > 0)


def test_sigma1_is_the_mean_platen_force_over_pi_r_t(tiny_run):
    # Eq. 1: sigma_1 = P / (pi R t), P the mean of the two platen forces.
    r = tiny_run["result"]
    curve = r["curve"]
    area = math.pi * r["tablet_radius_m"] * r["tablet_thickness_m"]
    expected = 0.5 * (curve["force_top_N"] + curve["force_bottom_N"]) / area / 1e6
    np.testing.assert_allclose(curve["sigma1_MPa"], expected, rtol=1e-12)


def test_peak_is_the_largest_sigma1(tiny_run):
    r = tiny_run["result"]
    sigma = r["curve"]["sigma1_MPa"]
    assert r["peak_row"] == int(np.argmax(sigma))
    assert r["sigma_f_MPa"] == sigma.max()
    assert r["dLD_at_peak"] == r["curve"]["dLD"][r["peak_row"]]


def test_every_break_is_in_tension_or_in_shear_and_bonds_only_break(tiny_run):
    curve = tiny_run["result"]["curve"]
    np.testing.assert_array_equal(curve["tension_breaks"] + curve["shear_breaks"], curve["bonds_broken"])
    assert np.all(np.diff(curve["bonds_intact"]) <= 0)
    assert np.all(curve["bonds_intact"] + curve["bonds_broken"] == tiny_run["result"]["bonds_initial"])


def test_the_five_stages_report_in_order(tiny_run):
    ends = [e["stage"] for e in tiny_run["events"] if e["event"] == "stage_end"]
    assert ends == STAGES
    assert [s["stage"] for s in tiny_run["result"]["stages"]] == STAGES
    assert tiny_run["result"]["record"]["completed"] == 5
    assert any(e["event"] == "stage" for e in tiny_run["events"])


def test_compaction_arrays_reach_the_pressure(tiny_run):
    c = tiny_run["result"]["compaction"]
    assert len(c["stage"]) == len(c["sigma_z_MPa"]) == len(c["porosity"]) > 0
    assert set(c["stage"]) <= {"compaction", "unloading"}
    # The piston stops at the scenario's 38 MPa: the recorded maximum is at least that, within 1 %.
    assert c["sigma_z_MPa"].max() >= 38.0 * 0.99


def test_resuming_from_the_relaxation_checkpoint_gives_the_same_curve(tiny_run):
    # A checkpoint continues bit for bit (README, Checkpoints): the resumed diametral stage, stopped
    # earlier, repeats the uninterrupted run's rows up to there.
    ckpt = tiny_run["checkpoints"] / "4_relaxation.ckpt"
    assert ckpt.is_file()
    resumed = agglofit.run_scenario(from_checkpoint=ckpt, set=["diametral.max_dLD=0.02"])
    n = len(resumed["curve"]["dLD"])
    assert 10 < n < len(tiny_run["result"]["curve"]["dLD"])
    assert resumed["curve"]["dLD"][-1] < 0.02 + 2e-4  # one output interval past the stop at most
    for name in ("dLD", "sigma1_MPa", "bonds_broken"):
        np.testing.assert_array_equal(resumed["curve"][name], tiny_run["result"]["curve"][name][:n])


def test_last_stage_stops_before_the_diametral_stage(tmp_path):
    s = tiny_scenario()
    r = agglofit.run_scenario(s, checkpoint_dir=tmp_path, last_stage="filling")
    assert [x["stage"] for x in r["stages"]] == ["filling"]
    assert len(r["curve"]["dLD"]) == 0
    assert (tmp_path / "1_filling.ckpt").is_file()


def test_set_overrides_reach_the_resolved_scenario(tmp_path):
    r = agglofit.run_scenario(tiny_scenario(), set=["engine.bond.E_b_Pa=3e8"], last_stage="filling")
    assert r["scenario"]["engine"]["bond"]["E_b_Pa"] == 3e8
    assert r["particles"] == 300
