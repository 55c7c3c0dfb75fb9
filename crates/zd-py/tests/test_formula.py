"""zd.Formula and zd.formulas() against `zd formula analyze/list --json`."""

import pytest

import zd
from conftest import zd_json


@pytest.mark.parametrize("name", ["ZD-I", "ZD-III", "lzlm-2018", "zd-o4-8"])
def test_named_analysis_is_the_commands(name):
    assert zd.Formula.named(name).analyze() == zd_json("formula", "analyze", "--name", name)


def test_analysis_at_a_gain_is_the_commands():
    got = zd.Formula.named("ZD-III").analyze(h=0.1)
    assert got == zd_json("formula", "analyze", "--name", "ZD-III", "--h", "0.1")
    assert got["order"] == 3 and got["zero_stable"] is True
    assert got["noise_gain"] == pytest.approx(1.6235046441670482, rel=1e-12)


def test_parsed_formula_is_the_commands():
    coeffs = "8/18,1/18,-6/18,-5/18,2/18"
    f = zd.Formula.parse(coeffs)
    assert f.coefficients == ["4/9", "1/18", "-1/3", "-5/18", "1/9"]
    assert (f.order, f.instants) == (3, 5)
    assert f.analyze(h=0.05) == zd_json("formula", "analyze", "--coeffs", coeffs, "--h", "0.05")
    # The same coefficients as the catalogue's ZD-III.
    assert f.coefficients == zd.Formula.named("ZD-III").coefficients


def test_catalogue_is_the_commands():
    cat = zd.formulas()
    assert cat == zd_json("formula", "list")
    assert {"ZD-I", "ZD-II", "ZD-III"} <= {e["algorithm"] for e in cat}


def test_bad_formulas_are_value_errors():
    with pytest.raises(ValueError, match="unknown formula \"ZD-IX\"; known: .*lzlm-2018"):
        zd.Formula.named("ZD-IX")
    with pytest.raises(ValueError):
        zd.Formula.parse("1/2, x")
    with pytest.raises(ValueError):
        zd.Formula.parse("")
    # An inconsistent formula (coefficients not summing to zero).
    with pytest.raises(ValueError):
        zd.Formula.parse("1, 1")
    with pytest.raises(ValueError, match="h"):
        zd.Formula.named("ZD-III").analyze(h=-1.0)
    with pytest.raises(TypeError):
        zd.Formula.named("ZD-III").analyze(h="big")
