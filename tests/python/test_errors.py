"""Errors reach Python as peduncle.Error carrying the file, the reason and a kind."""

import pytest

import peduncle
from conftest import SAMPLE


def test_missing_file_names_it(tmp_path):
    path = tmp_path / "not_there.ply"
    with pytest.raises(peduncle.Error) as e:
        peduncle.read_cloud(str(path))
    assert e.value.file == str(path)
    assert e.value.kind == "io"
    assert e.value.reason
    assert str(e.value).startswith(str(path) + ": ")


def test_damaged_cloud_names_the_file_and_the_reason(tmp_path):
    good = (SAMPLE / "sample_01_red.ply").read_bytes()
    path = tmp_path / "truncated.ply"
    path.write_bytes(good[: len(good) // 2])
    with pytest.raises(peduncle.Error) as e:
        peduncle.read_cloud(str(path))
    assert e.value.file == str(path)
    assert e.value.kind == "format"
    assert "truncated.ply" in str(e.value)


def test_foreign_label_ids_are_refused_unless_asked(tmp_path):
    import numpy as np

    cloud = peduncle.Cloud(np.zeros((5, 3)), labels=np.array([0, 1, 2, 3, 9]))
    path = tmp_path / "foreign.ply"
    peduncle.write_cloud(str(path), cloud)
    with pytest.raises(peduncle.Error) as e:
        peduncle.read_cloud(str(path))
    assert e.value.file == str(path) and "9" in e.value.reason
    assert peduncle.read_cloud(str(path), validate_labels=False).labels[-1] == 9


def test_bad_model_file_names_it(tmp_path):
    path = tmp_path / "garbage.model"
    path.write_bytes(b"this is not a model\n" * 10)
    with pytest.raises(peduncle.Error) as e:
        peduncle.Model.load(str(path))
    assert e.value.file == str(path)
    assert e.value.kind == "format"


def test_error_is_an_exception_with_a_kind():
    assert issubclass(peduncle.Error, Exception)
    with pytest.raises(peduncle.Error) as e:
        peduncle.FeatureConfig("hsv,nonsense")
    assert e.value.kind == "invalid"
    assert "nonsense" in e.value.reason
