"""Manikin families: ANSUR II statistics, sampling, boundary manikins, models built from them."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2

import vitruvian as vt
from vitruvian.errors import InputError
from vitruvian.study.family import (
    ANSUR_STATISTICS,
    DIMENSIONS,
    Family,
    Manikin,
    boundary_manikins,
    boundary_points,
    measured_manikin,
    model_dimensions,
    percentile_manikins,
    sample_population,
)

DATA = Path(__file__).resolve().parents[1] / "data" / "family" / "ansur_ii_four_dimensions.csv"


def _ansur(sex: str) -> np.ndarray:
    """The four dimensions of the public ANSUR II files, in SI (m, m, m, kg)."""
    rows = []
    with DATA.open() as f:
        for r in csv.DictReader(f):
            if r["sex"] == sex[0]:
                rows.append([float(r["stature_mm"]) / 1000, float(r["sittingheight_mm"]) / 1000,
                             (float(r["acromionradialelength_mm"])
                              + float(r["radialestylionlength_mm"])) / 1000,
                             float(r["weight_hg"]) / 10])
    return np.array(rows)


@pytest.mark.parametrize("sex", ["male", "female"])
def test_tabulated_statistics_are_those_of_the_public_ansur_data(sex):
    X = _ansur(sex)
    stats = ANSUR_STATISTICS[sex]
    assert len(X) == stats.n
    np.testing.assert_allclose(stats.mean, X.mean(axis=0), rtol=1e-6)
    np.testing.assert_allclose(stats.sd, X.std(axis=0, ddof=1), rtol=2e-5)
    np.testing.assert_allclose(stats.correlation, np.corrcoef(X.T), atol=6e-5)
    # and the project's percentile table came from the same files
    table = vt.anthropometry.tables.ANSUR_PERCENTILES[sex]
    assert np.percentile(X[:, 0], 50) == pytest.approx(table["stature"][1], abs=1e-9)


@pytest.mark.parametrize("sex", ["male", "female"])
def test_sampled_population_reproduces_means_sds_and_correlations(sex):
    n = 4000
    family = sample_population(n, sex=sex, seed=11)
    X = np.array([m.values() for m in family])
    stats = ANSUR_STATISTICS[sex]
    # within 4 standard errors: SE(mean) = σ/√n, SE(sd) ≈ σ/√(2n), SE(r) ≈ (1 − r²)/√n
    assert np.all(np.abs(X.mean(axis=0) - stats.mean) < 4 * stats.sd / math.sqrt(n))
    assert np.all(np.abs(X.std(axis=0, ddof=1) - stats.sd) < 4 * stats.sd / math.sqrt(2 * n))
    R = np.corrcoef(X.T)
    se = (1 - stats.correlation ** 2) / math.sqrt(n)
    off = ~np.eye(4, dtype=bool)
    assert np.all(np.abs(R - stats.correlation)[off] < 4 * se[off])


def test_sampling_is_deterministic_with_a_seed_and_mixes_the_sexes():
    a = sample_population(10, seed=3, female_share=0.3)
    b = sample_population(10, seed=3, female_share=0.3)
    c = sample_population(10, seed=4, female_share=0.3)
    assert a == b and a != c
    assert [m.sex for m in a].count("female") == 3
    assert len({m.name for m in a}) == 10


@pytest.mark.parametrize("accommodation", [0.90, 0.95])
@pytest.mark.parametrize("sex", ["male", "female"])
def test_boundary_manikins_lie_on_the_accommodation_ellipsoid(sex, accommodation):
    stats = ANSUR_STATISTICS[sex]
    manikins = boundary_manikins([sex], accommodation=accommodation, combinations=True,
                                 centre=False)
    assert len(manikins) == 2 * 4 + 2 ** 4
    cov = stats.correlation * np.outer(stats.sd, stats.sd)          # built here, not read
    inverse = np.linalg.inv(cov)
    r2 = chi2.ppf(accommodation, df=4)
    for m in manikins:
        d = m.values() - stats.mean
        assert float(d @ inverse @ d) == pytest.approx(r2, rel=1e-9)
    # the axis points are ± along the eigenvectors of the correlation matrix
    points = dict(boundary_points(stats, accommodation=accommodation))
    w, V = np.linalg.eigh(stats.correlation)
    z = (points["pc1+"] - stats.mean) / stats.sd
    v1 = V[:, np.argmax(w)]
    assert abs(abs(z @ v1) / np.linalg.norm(z) - 1) < 1e-12
    assert np.linalg.norm(z) == pytest.approx(math.sqrt(r2 * w.max()), rel=1e-12)
    assert np.allclose(points["c"], stats.mean)
    # the first component of stature, sitting height, arm and mass is "overall size"
    assert np.all(points["pc1+"] > stats.mean) and np.all(points["pc1-"] < stats.mean)


def test_manikin_models_honour_sitting_height_and_arm_length_exactly():
    stats = ANSUR_STATISTICS["female"]
    ratio = stats.mean / stats.mean[0]
    tall_trunk = Manikin(name="a", sex="female", stature=1.62, body_mass=60.0,
                         sitting_height=1.62 * ratio[1] + 0.04, arm_length=1.62 * ratio[2] - 0.03,
                         kind="sampled")
    proportional = vt.Model.from_anthropometry(sex="female", stature=1.62, body_mass=60.0)
    d0, d1 = model_dimensions(proportional), model_dimensions(tall_trunk.model())
    assert d1["stature"] == pytest.approx(1.62)
    assert d1["body_mass"] == pytest.approx(60.0, rel=1e-9)
    assert d1["seated_height"] - d0["seated_height"] == pytest.approx(0.04, abs=1e-9)
    assert d1["arm_length"] - d0["arm_length"] == pytest.approx(-0.03, abs=1e-9)
    # the head_top landmark stays at the stature when standing
    kin = vt.kinematics.Kinematics(tall_trunk.model(), tall_trunk.model().neutral)
    assert kin.position("head_top")[2] == pytest.approx(
        vt.kinematics.Kinematics(proportional, proportional.neutral).position("head_top")[2],
        abs=1e-9)


def test_percentile_manikins_are_the_percentile_models():
    family = Family(percentile_manikins(["female", "male"], [5, 95]))
    assert family.names == ("female_p05", "female_p95", "male_p05", "male_p95")
    model = family[0].model()
    reference = vt.Model.from_anthropometry(sex="female", percentile=5)
    assert model.anthropometry == reference.anthropometry
    np.testing.assert_array_equal(model.neutral, reference.neutral)


def test_every_boundary_manikin_builds_a_model():
    for m in boundary_manikins(accommodation=0.95, combinations=True):
        body = m.body()
        assert body.stature == pytest.approx(m.stature)


def test_measured_person_from_a_model_file(tmp_path):
    model = vt.Model.from_anthropometry(sex="female", stature=1.58, body_mass=55.0)
    path = vt.io.save_model(model, tmp_path / "alice.json")
    m = measured_manikin(path)
    assert (m.name, m.sex, m.kind) == ("alice", "female", "measured")
    assert m.stature == pytest.approx(1.58)
    np.testing.assert_allclose(m.model().neutral, model.neutral)


def test_bad_family_input_is_refused_in_one_line():
    with pytest.raises(InputError, match="outside 1–99"):
        percentile_manikins(["male"], [120])
    with pytest.raises(InputError, match="not a known sex"):
        percentile_manikins(["alien"], [50])
    with pytest.raises(InputError, match="family is empty"):
        Family(())
    with pytest.raises(InputError, match="appears twice"):
        Family(tuple(percentile_manikins(["male"], [50])) * 2)
    with pytest.raises(InputError, match="strictly between 0 and 1"):
        boundary_manikins(["male"], accommodation=1.2)
    assert DIMENSIONS == ("stature", "sitting_height", "arm_length", "body_mass")
