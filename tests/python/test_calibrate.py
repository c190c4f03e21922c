"""liquefy.calibrate: the calibration of `liquefy calibrate` from Python (file or dict in,
CalibrationResult out), resumed from its folder, bad input as InputError."""

import pytest

import liquefy

# A linear elastic drained triaxial to ε_a = 0.1 %: q = E ε_a, so the target q = 60 kPa
# pins E = 60 MPa exactly (the closed form the C++ test Calibrate.Recovers... uses).
CASE = {
    "title": "E from q at 0.1 %",
    "calibration": {"algorithm": "bobyqa", "max_evaluations": 40, "x_tolerance": 1e-7,
                    "objective_tolerance": 1e-12, "threads": 1, "sensitivity": False},
    "parameter": [{"key": "material.young_modulus_mpa", "min": 20, "max": 120, "start": 40}],
    "target": [{
        "name": "q at 0.1 %", "metric": "quantity", "quantity": "stage.0.final.q_kpa",
        "value": 60.0, "rel_tolerance": 0.01,
        "case": {"material": {"model": "linear_elastic", "young_modulus_mpa": 50,
                              "poisson_ratio": 0.25},
                 "initial": {"p0_kpa": 100, "void_ratio": 0.7},
                 "stage": [{"type": "triaxial", "strain_increment": 2e-4,
                            "target_axial_strain": 1e-3}]},
    }],
}


def test_calibrate_a_dict_recovers_the_closed_form_and_resumes(tmp_path):
    result = liquefy.calibrate(CASE, out=tmp_path / "fit")
    assert result.parameters["material.young_modulus_mpa"] == pytest.approx(60.0, rel=1e-4)
    assert result.objective < 1e-6 < result.objective_start
    assert result.within_tolerance and result.evaluations > 1 and result.cached < result.evaluations
    assert "young_modulus_mpa = 6" in result.material_toml
    assert result.preset_file is not None and result.preset_file.is_file()
    assert result.results.result_type == "calibration"
    # The same folder again: every evaluation is answered from evaluations.csv, same optimum.
    again = liquefy.calibrate(CASE, out=tmp_path / "fit")
    assert again.cached == again.evaluations == result.evaluations
    assert again.parameters == result.parameters


def test_calibrate_a_case_file_at_reduced_size(root, tmp_path):
    result = liquefy.calibrate(root / "examples/calibrate/01-ottawa-sf-x-cl.toml", reduced=True,
                               out=tmp_path / "x_cl")
    assert set(result.parameters) == {"material.x", "material.c_l"}
    assert 3 <= result.parameters["material.x"] <= 8
    assert result.objective <= result.objective_start


def test_bad_input_names_the_key(root, tmp_path):
    bad = {**CASE, "parameter": [{"key": "material.young_modulus_mpa", "min": 20, "max": 120,
                                  "start": 400}]}
    with pytest.raises(liquefy.InputError, match="start"):
        liquefy.calibrate(bad, out=tmp_path / "bad")
    with pytest.raises(liquefy.InputError, match="calibration"):
        liquefy.calibrate(root / "examples/lab/08-ottawa-dss-csr0174.toml", out=tmp_path / "lab")
