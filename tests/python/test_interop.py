"""Open3D interop, cut poses and synthetic data against the command line."""

import filecmp

import numpy as np
import pytest

import peduncle
from conftest import SAMPLE, cli_json, run_cli


def test_open3d_point_cloud_from_xyz_and_back(tmp_path):
    o3d = pytest.importorskip("open3d")
    cloud = peduncle.read_cloud(str(SAMPLE / "sample_01_red.ply"))
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(cloud.xyz.astype(np.float64)))
    pc.colors = o3d.utility.Vector3dVector(cloud.rgb / 255.0)
    assert len(pc.points) == len(cloud)
    # Open3D's own work on it (a 5 mm voxel grid), then back into a peduncle.Cloud.
    down = pc.voxel_down_sample(0.005)
    back = peduncle.Cloud(np.asarray(down.points), (np.asarray(down.colors) * 255).round())
    assert 0 < len(back) < len(cloud)
    assert back.xyz.dtype == np.float32 and back.rgb.dtype == np.uint8
    lo, hi = cloud.xyz.min(axis=0), cloud.xyz.max(axis=0)
    assert (back.xyz >= lo - 1e-6).all() and (back.xyz <= hi + 1e-6).all()
    f = peduncle.features(back, "hsv,fpfh")
    assert f.shape == (len(back), 36) and np.isfinite(f).all()
    # A file written by Open3D reads here, and the positions are the same.
    path = tmp_path / "from_open3d.ply"
    assert o3d.io.write_point_cloud(str(path), pc)
    again = peduncle.read_cloud(str(path))
    np.testing.assert_allclose(again.xyz, cloud.xyz, atol=1e-6)
    assert np.array_equal(again.rgb, cloud.rgb)


def test_cutpose_equals_the_cli(model_path):
    path = SAMPLE / "sample_02_red.ply"
    model = peduncle.Model.load(str(model_path))
    ours = peduncle.cutpose(model, peduncle.read_cloud(str(path)), detections="labels")
    cli = cli_json("cutpose", "--model", model_path, "--detections", "labels", "--json", path)
    theirs = cli["clouds"][0]["peppers"]
    assert len(ours) == len(theirs) == 1
    for a, b in zip(ours, theirs):
        assert a["status"] == b["status"] == "ok", (a["reason"], b["reason"])
        assert a["support"] == b["support"]
        for key in ("cut_point", "axis", "approach", "fruit_centre"):
            np.testing.assert_allclose(a[key], b[key], atol=2e-6)
        assert a["confidence"] == pytest.approx(b["confidence"], abs=1e-3)


def test_generate_writes_what_the_cli_writes(tmp_path):
    ours = peduncle.generate(str(tmp_path / "py"), count=2, seed=11, clutter="none")
    assert [c["id"] for c in ours["clouds"]] and len(ours["clouds"]) == 2
    rc, _, err = run_cli("generate", "--out", tmp_path / "cli", "--count", 2, "--seed", 11,
                         "--clutter", "none")
    assert rc == 0, err
    for c in ours["clouds"]:
        name = c["path"].rsplit("/", 1)[-1]
        assert filecmp.cmp(c["path"], tmp_path / "cli" / name, shallow=False), name
    cloud = peduncle.read_cloud(ours["clouds"][0]["path"])
    assert (cloud.labels == 2).any()
