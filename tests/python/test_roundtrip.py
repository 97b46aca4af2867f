"""Labels written back into a CloudCompare export, read with Open3D before and after: every
attribute (double coordinates, colours, normals, intensity) stays, the classification is the
painted one, and the other element stays in the file."""

import numpy as np
import pytest

import peduncle

N = 400
VERTEX = np.dtype([("x", "<f8"), ("y", "<f8"), ("z", "<f8"), ("red", "u1"), ("green", "u1"),
                   ("blue", "u1"), ("alpha", "u1"), ("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4"),
                   ("scalar_Classification", "<f4"), ("scalar_Intensity", "<f4")])
TAG = np.dtype([("first", "<i4"), ("weight", "<f4")])


def cloudcompare_ply(path, classification):
    """A binary little-endian PLY laid out as CloudCompare exports a classified scan."""
    rng = np.random.default_rng(5)
    v = np.zeros(N, VERTEX)
    v["x"] = 352104.123456789 + rng.uniform(0, 0.5, N)
    v["y"] = 6257320.987654321 + rng.uniform(0, 0.5, N)
    v["z"] = 12.3456789012345 + rng.uniform(0, 0.3, N)
    for c in ("red", "green", "blue", "alpha"):
        v[c] = rng.integers(0, 256, N)
    n = rng.normal(size=(N, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    v["nx"], v["ny"], v["nz"] = n.T.astype(np.float32)
    v["scalar_Classification"] = classification
    v["scalar_Intensity"] = rng.uniform(0, 1000, N).astype(np.float32)
    tags = np.zeros(N // 4, TAG)
    tags["first"] = np.arange(N // 4) * 4
    tags["weight"] = 0.25
    header = ["ply", "format binary_little_endian 1.0", "comment Created by CloudCompare",
              f"element vertex {N}"]
    header += [f"property {'double' if t == '<f8' else 'uchar' if t == '|u1' else 'float'} {name}"
               for name, (t, _) in ((k, (VERTEX[k].str, 0)) for k in VERTEX.names)]
    header += [f"element tag {N // 4}", "property int first", "property float weight",
               "end_header"]
    path.write_bytes(("\n".join(header) + "\n").encode() + v.tobytes() + tags.tobytes())
    return v, tags


def test_open3d_reads_every_attribute_back_and_the_painted_classes(tmp_path):
    o3d = pytest.importorskip("open3d")
    path = tmp_path / "scan.ply"
    classes = np.where(np.arange(N) % 3 == 0, 1.0, 3.0).astype(np.float32)
    vertices, tags = cloudcompare_ply(path, classes)
    original = path.read_bytes()
    before = o3d.t.io.read_point_cloud(str(path))

    cloud = peduncle.read_cloud(str(path))
    assert cloud.info["label_field"] == "scalar_Classification"
    labels = cloud.labels
    labels[::5] = 2  # paint every fifth point peduncle
    peduncle.write_labels_in_place(str(path), cloud)

    after = o3d.t.io.read_point_cloud(str(path))
    expected = classes.copy()
    expected[::5] = 2
    pos = after.point["positions"].numpy()
    assert pos.dtype == np.float64
    assert np.array_equal(pos, before.point["positions"].numpy())
    assert np.array_equal(pos, np.stack([vertices["x"], vertices["y"], vertices["z"]], axis=1))
    for key in ("colors", "normals", "scalar_Intensity"):
        assert np.array_equal(after.point[key].numpy(), before.point[key].numpy()), key
    got = after.point["scalar_Classification"].numpy().ravel()
    assert got.dtype == np.float32
    assert np.array_equal(got, expected)
    # Nothing but the classification's bytes changed: the alpha channel and the tag element
    # (which Open3D does not read) are still there.
    now = path.read_bytes()
    body = len(original) - vertices.nbytes - tags.nbytes
    assert now[:body] == original[:body]
    again = np.frombuffer(now[body:body + vertices.nbytes], VERTEX)
    for name in VERTEX.names:
        if name != "scalar_Classification":
            assert np.array_equal(again[name], vertices[name]), name
    assert np.array_equal(again["scalar_Classification"], expected)
    assert now[body + vertices.nbytes:] == tags.tobytes()
    # And our reader agrees.
    reread = peduncle.read_cloud(str(path))
    assert np.array_equal(reread.labels, expected.astype(np.uint32))


def test_a_file_that_changed_since_it_was_read_is_left_as_it_is(tmp_path):
    path = tmp_path / "scan.ply"
    vertices, tags = cloudcompare_ply(path, np.ones(N, np.float32))
    cloud = peduncle.read_cloud(str(path))
    cloud.labels[0] = 2
    # Another program moves a point meanwhile.
    moved = vertices.copy()
    moved["x"][3] += 0.25
    original = path.read_bytes()
    body = len(original) - vertices.nbytes - tags.nbytes
    path.write_bytes(original[:body] + moved.tobytes() + tags.tobytes())
    changed = path.read_bytes()
    with pytest.raises(peduncle.Error) as refused:
        peduncle.write_labels_in_place(str(path), cloud)
    assert "changed since it was read" in refused.value.reason
    assert path.read_bytes() == changed
