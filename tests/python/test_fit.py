# synthesise and fit on the tiny scenario with a tiny budget: the shapes and bounds of what comes out.
import numpy as np
import pytest

import agglofit
from conftest import tiny_scenario


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    cache = tmp_path_factory.mktemp("tablets")
    events = []
    twins = agglofit.synthesise(300.0, 15.0, tiny_scenario(), replicates=1, first_seed=5, cache=cache,
                                progress=events.append)
    return {"twins": twins, "cache": cache, "events": events}


def test_synthesise_makes_one_curve_per_replicate_at_the_given_bond(twin):
    (t,) = twin["twins"]
    assert t["replicate"] == 0 and t["packing_seed"] == 5
    bond = t["scenario"]["engine"]["bond"]
    assert bond["E_b_Pa"] == pytest.approx(300e6) and bond["sigma_c_Pa"] == pytest.approx(15e6)
    assert bond["tau_c_Pa"] == pytest.approx(15e6)
    assert len(t["curve"]["dLD"]) == t["curve_rows"] > 10
    assert [e for e in twin["events"] if e["event"] == "twin"] == [{"event": "twin", "replicate": 0, "packing_seed": 5}]


def early(curve, dld=0.025):
    """The twin's curve up to `dld`: each simulation of the fit then runs only that far."""
    keep = curve["dLD"] <= dld
    return curve["dLD"][keep], curve["sigma1_MPa"][keep]


def test_fit_on_arrays_stays_in_its_bounds_and_reports_each_evaluation(twin):
    events = []
    r = agglofit.fit([early(twin["twins"][0]["curve"])], tiny_scenario(), method="nlopt", tablet_seeds=[5],
                     max_evaluations=3, global_evaluations=0, grid_points=30, cache=twin["cache"],
                     progress=events.append)
    grid = r["grid"]
    assert all(len(a) == 30 for a in grid.values())
    assert np.all(np.diff(grid["dLD"]) > 0)
    assert np.all(grid["data_sd_MPa"] == 0)  # a single replicate
    for p in r["parameters"]:
        lo, hi = p["bounds"]
        assert lo <= p["value"] <= hi
        assert r[p["name"] + "_" + p["unit"]] == p["value"]
    # One report per distinct point; one tablet, so one simulation each (no evaluation log to reload).
    evaluations = [e for e in events if e["event"] == "evaluation"]
    assert len(evaluations) == r["evaluations"] == r["simulations"]
    assert {"E_b", "sigma_c"} <= set(evaluations[0]["values"])
    # The budget, then at most the two points of the 1-sigma's Jacobian.
    assert r["evaluations"] <= 3 + 2
    assert np.all(np.isfinite(grid["fit_MPa"]))


class Stop(Exception):
    pass


@pytest.mark.parametrize("method", ["nlopt", "ceres"])
def test_an_interrupted_fit_raises_the_callbacks_exception(twin, method):
    # NLopt turns an exception of its objective into a stop of its stage, Ceres lets it pass: either
    # way it must come out, and no report follow it.
    evaluations = []

    def progress(e):
        if e["event"] == "evaluation":
            evaluations.append(e)
            raise Stop("after the first evaluation")

    curves = [early(twin["twins"][0]["curve"])]
    with pytest.raises(Stop, match="after the first evaluation"):
        agglofit.fit(curves, tiny_scenario(), method=method, tablet_seeds=[5], max_evaluations=4,
                     cache=twin["cache"], progress=progress)
    assert len(evaluations) == 1
