# A linkage read from Python: what the file says (parameters, ranges,
# outputs, units, span), its text written back, and its errors with where.
import pytest

import mechsynth
from conftest import EXAMPLES


def test_the_paper_fourbar_reads_as_its_file_says(fourbar):
    assert fourbar.parameter_names == ["xA", "yA", "xB", "yB", "xO2", "yO2"]
    by_name = {p["name"]: p for p in fourbar.parameters}
    assert (by_name["xO2"]["lower"], by_name["xO2"]["upper"]) == (200.0, 340.0)
    assert list(fourbar.nominal) == [p["nominal"] for p in fourbar.parameters]
    assert fourbar.outputs == ["E"]
    assert fourbar.output_index("E") == 0
    assert fourbar.length_unit == "mm"
    assert fourbar.analysis == "kinematic" and fourbar.dof == 0
    assert fourbar.span == (0.0, 1.0, 500)


def test_a_model_written_out_reads_back_the_same(fourbar):
    p = fourbar.nominal + 1.0
    again = mechsynth.Model.from_text(fourbar.to_text(p), "again")
    assert list(again.nominal) == pytest.approx(list(p), rel=1e-15)
    assert again.outputs == fourbar.outputs


def test_a_bad_linkage_raises_with_file_line_and_column():
    text = "units length mm\nparam a = 1 in [0, 2]\npoint A = (a, 0\n"
    with pytest.raises(mechsynth.LinkageError) as e:
        mechsynth.Model.from_text(text, "bad.linkage")
    assert (e.value.file, e.value.line) == ("bad.linkage", 3)
    assert e.value.col > 0
    assert str(e.value).startswith(f"bad.linkage:3:{e.value.col}: ")
    assert isinstance(e.value, ValueError)


def test_a_missing_file_is_file_not_found():
    with pytest.raises(FileNotFoundError, match="no linkage file"):
        mechsynth.Model.load(str(EXAMPLES / "no_such.linkage"))


def test_an_unknown_output_suggests_the_nearest(fourbar):
    with pytest.raises(KeyError, match="did you mean 'E'"):
        fourbar.output_index("e")


def test_every_example_loads():
    for path in sorted(EXAMPLES.glob("*.linkage")):
        model = mechsynth.Model.load(str(path))
        assert len(model.outputs) >= 1, path.name
