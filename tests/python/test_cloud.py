"""Clouds as numpy arrays: shapes, views without copies, round trips through files."""

import numpy as np
import pytest

import peduncle
from conftest import SAMPLE


def test_read_gives_numpy_views_of_the_loaded_cloud():
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_01_red.ply"))
    n = len(cloud)
    assert n > 1000
    assert cloud.xyz.shape == (n, 3) and cloud.xyz.dtype == np.float32
    assert cloud.rgb.shape == (n, 3) and cloud.rgb.dtype == np.uint8
    assert cloud.labels.shape == (n,) and cloud.labels.dtype == np.uint32
    assert cloud.scores is None
    # No copy: every access is a view of the same memory, owned by the cloud.
    assert np.shares_memory(cloud.xyz, cloud.xyz)
    assert cloud.xyz.base is not None and not cloud.xyz.flags.owndata
    # The sample's classes are all there: pepper, peduncle, other plant.
    assert {1, 2, 3} <= set(np.unique(cloud.labels).tolist())
    assert cloud.info["format"] == "PLY" and cloud.info["dropped"] == 0
    assert "label" in cloud.info["fields"]


def test_views_outlive_the_cloud():
    xyz = peduncle.read_cloud(str(SAMPLE / "sample_02_red.ply")).xyz
    first = xyz[:10].copy()
    junk = [np.ones(100000) for _ in range(20)]  # reuse freed memory if the view dangled
    del junk
    assert np.array_equal(xyz[:10], first)
    assert np.isfinite(xyz).all()


def test_in_place_edits_reach_the_written_file(tmp_path):
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_01_red.ply"))
    cloud.labels[:100] = 3
    cloud.xyz[0] = (1.0, 2.0, 3.0)
    out = tmp_path / "edited.ply"
    peduncle.write_cloud(str(out), cloud)
    back = peduncle.read_cloud(str(out))
    assert np.array_equal(back.labels, cloud.labels)
    assert back.labels[:100].tolist() == [3] * 100
    assert back.xyz[0].tolist() == [1.0, 2.0, 3.0]


@pytest.mark.parametrize("ext", ["ply", "pcd", "xyz"])
def test_round_trip_from_numpy(tmp_path, ext):
    rng = np.random.default_rng(7)
    n = 2500
    xyz = rng.uniform(-0.2, 0.2, size=(n, 3)).astype(np.float32)
    rgb = rng.integers(0, 256, size=(n, 3), dtype=np.uint8)
    labels = rng.integers(0, 4, size=n).astype(np.uint32)
    scores = rng.normal(size=n).astype(np.float32)
    cloud = peduncle.Cloud(xyz, rgb, labels, scores)
    path = tmp_path / f"random.{ext}"
    peduncle.write_cloud(str(path), cloud)
    back = peduncle.read_cloud(str(path))
    assert len(back) == n
    if ext == "xyz":  # text: positions as printed
        np.testing.assert_allclose(back.xyz, xyz, atol=1e-6)
    else:
        assert np.array_equal(back.xyz, xyz)
    assert np.array_equal(back.rgb, rgb)
    assert np.array_equal(back.labels, labels)
    if ext != "xyz":
        assert np.array_equal(back.scores, scores)


def test_assigning_arrays_checks_the_length():
    cloud = peduncle.Cloud(np.zeros((10, 3)))
    assert cloud.rgb.shape == (10, 3) and not cloud.rgb.any()
    assert not cloud.labels.any()
    cloud.labels = np.full(10, 2)
    assert cloud.labels.dtype == np.uint32 and cloud.labels.tolist() == [2] * 10
    with pytest.raises(ValueError, match=r"expected shape \(10,\)"):
        cloud.labels = np.zeros(11)
    with pytest.raises(ValueError, match=r"\(10, 3\)"):
        cloud.xyz = np.zeros((10, 2))
    cloud.scores = np.arange(10)
    assert cloud.scores.dtype == np.float32
    cloud.scores = None
    assert cloud.scores is None
