"""liquefy.lab: dict and file cases through the lab's reader, results equal to the CLI's."""

import math

import numpy as np
import pytest

import liquefy


def test_dict_case_equals_the_cli_to_round_off(dss, dss_file, cli, tmp_path):
    result = liquefy.lab(dss)
    cli("lab", dss_file, "--out", tmp_path / "cli", "--quiet")
    table = liquefy.read_csv(tmp_path / "cli" / "results.csv")
    assert table.columns == result.columns
    assert table.n_rows == result.table.n_rows > 500
    for name in result.columns:
        # results.csv has 10 significant digits: equal to its rounding.
        np.testing.assert_allclose(result[name], table[name], rtol=1e-9, atol=1e-12,
                                   err_msg=name, equal_nan=True)
    metrics = liquefy.load(tmp_path / "cli").metrics
    assert result.metrics == metrics
    assert result.stages[0]["cycles_to_initial_liquefaction"] is not None


def test_dict_and_file_give_identical_arrays(dss, dss_file):
    from_dict = liquefy.lab(dss)
    from_file = liquefy.lab(dss_file)
    np.testing.assert_array_equal(from_dict.data, from_file.data)
    assert from_dict.quantities == from_file.quantities


def test_results_as_structured_array_with_units(dss):
    result = liquefy.lab(dss, set={"stage.0.max_cycles": 1})
    rows = result.to_structured()
    assert rows.dtype.names == tuple(result.columns)
    assert result.table.units["tau_xz_kpa"] == "kPa" and result.table.units["gamma_xz"] == ""
    np.testing.assert_array_equal(rows["tau_xz_kpa"], result["tau_xz_kpa"])
    # Reversal levels land on ±CSR σ'v0 (the driver's landing rule).
    peaks = result["tau_xz_kpa"][result["reversal"] == 1]
    np.testing.assert_allclose(np.abs(peaks), 0.2 * 102, rtol=1e-3)
    # Constant volume in undrained simple shear.
    assert np.max(np.abs(result["eps_v"])) < 1e-14


def test_out_folder_is_the_cli_results_contract(dss, tmp_path):
    result = liquefy.lab(dss, out=tmp_path / "run", set=["stage.0.max_cycles=1"])
    loaded = liquefy.load(tmp_path / "run")
    assert loaded.result_type == "lab" and loaded.status == "ok"
    assert loaded.run["case"]["stage"][0]["max_cycles"] == 1
    np.testing.assert_allclose(loaded["results"]["q_kpa"], result["q_kpa"], rtol=1e-9, atol=1e-9)
    assert (tmp_path / "run" / "case.toml").is_file()


def test_bad_values_raise_with_the_key_value_and_range(dss):
    dss["stage"][0]["csr"] = -0.1
    with pytest.raises(liquefy.InputError) as error:
        liquefy.lab(dss)
    assert error.value.key == "stage.0.csr"
    assert error.value.value == "-0.1"
    assert error.value.allowed == "(0, 1]"
    assert "stage.0.csr" in str(error.value) and "<dict>" not in str(error.value)


def test_unknown_parameter_suggests_the_name(dss):
    dss["material"]["c_ll"] = 200.0
    with pytest.raises(liquefy.InputError) as error:
        liquefy.lab(dss)
    assert error.value.key == "material.c_ll"
    assert "did you mean 'c_l'" in str(error.value)


def test_values_toml_cannot_hold_name_the_key(dss):
    dss["material"]["x"] = None
    with pytest.raises(liquefy.InputError) as error:
        liquefy.lab(dss)
    assert error.value.key == "material.x"


def test_numpy_values_are_case_values(dss):
    dss["material"]["x"] = np.float64(5.0)
    dss["stage"][0]["max_cycles"] = np.int64(1)
    result = liquefy.lab(dss)
    assert result.case["stage"][0]["max_cycles"] == 1
    assert result.case["material"]["x"] == 5.0


def test_case_file_errors_keep_file_and_line(dss_file):
    text = dss_file.read_text().replace("csr = 0.2", "csr = 0")
    dss_file.write_text(text)
    with pytest.raises(liquefy.InputError) as error:
        liquefy.lab(dss_file)
    assert error.value.file == str(dss_file)
    assert error.value.line == text.splitlines().index("csr = 0") + 1


def test_history_stage_replays_a_python_run(dss, tmp_path):
    recorded = liquefy.lab(dss, set={"stage.0.max_cycles": 2})
    history = tmp_path / "gamma.csv"
    np.savetxt(history, np.column_stack([recorded["step"], recorded["gamma_xz"]]),
               delimiter=",", header="time,gamma_xz", comments="", fmt="%.17g")
    replay = dict(dss)
    replay["stage"] = [{"type": "history", "file": str(history),
                        "hold_strain": ["xx", "yy", "zz"]}]
    replayed = liquefy.lab(replay)
    assert replayed.table.n_rows == recorded.table.n_rows
    for name in ("sig_zz_kpa", "tau_xz_kpa", "p_kpa", "l"):
        np.testing.assert_allclose(replayed[name], recorded[name], rtol=0, atol=1e-9, err_msg=name)
    assert replayed.stages[0]["type"] == "history"


def test_progress_callable_sees_the_fraction(dss):
    seen = []
    liquefy.lab(dss, set={"stage.0.max_cycles": 2}, progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(0 <= f <= 1 for f in seen)
    assert seen == sorted(seen)


def test_not_reached_is_none_never_a_number(dss):
    dss["stage"][0]["csr"] = 0.05
    dss["stage"][0]["max_cycles"] = 1
    result = liquefy.lab(dss)
    assert result.stages[0]["cycles_to_initial_liquefaction"] is None
    assert "stage.0.cycles_to_liquefaction" not in result.quantities
    assert math.isfinite(result.quantities["stage.0.max_r_u"])
