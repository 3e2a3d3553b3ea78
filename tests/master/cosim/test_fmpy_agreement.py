"""This master runs an FMU alone as FMPy does (tests/fmpy_agreement.py, which also compares FMUs from
elsewhere, e.g. the Reference FMUs): the hand-written FMI 2.0 and FMI 3.0 test FMUs agree to the
bit, every output of every row over their default experiments."""

import pytest

from tests import fmpy_agreement


@pytest.mark.parametrize("fixture", ["stair_fmu", "ramp3_fmu"])
def test_an_fmu_alone_gives_fmpys_outputs_to_the_bit(request, fixture):
    agreement = fmpy_agreement.compare(request.getfixturevalue(fixture))
    assert agreement.rows == 101 and agreement.outputs >= 5
    assert agreement.difference == 0.0, agreement


def test_the_command_exits_1_where_an_fmu_differs(stair_fmu, monkeypatch, capsys):
    assert fmpy_agreement.main([str(stair_fmu.parent)]) == 0
    monkeypatch.setattr(fmpy_agreement, "TOLERANCE", -1.0)  # any difference, even none, too large
    assert fmpy_agreement.main([str(stair_fmu)]) == 1
    assert "stair.fmu: 101 rows" in capsys.readouterr().out
