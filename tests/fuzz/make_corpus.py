#!/usr/bin/env python3
"""Writes the fuzzers' seed corpora (corpus/<reader>/) and the hand-made part of the regression
corpus (regression/<reader>/): each hostile file of issue 17, one per class of bug. Files that
a fuzzing campaign finds are added to regression/ as they are (named by what they do).

Usage: make_corpus.py SEED_MODEL   (a small RBF model written by `peduncle train`, whose header
is reused with a recomputed checksum, as an attacker would)."""

import json
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def write(kind, name, data):
    d = os.path.join(HERE, kind)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def seed(reader, name, data):
    write("corpus/" + reader, name, data)


def hostile(reader, name, data):
    write("regression/" + reader, name, data)


# ---- clouds: small valid seeds --------------------------------------------------------------
POINTS = [(0.0, 0.0, 0.4, 255, 0, 0, 1), (0.01, 0.0, 0.4, 0, 255, 0, 2),
          (0.0, 0.01, 0.41, 0, 0, 255, 3), (0.01, 0.01, 0.42, 200, 100, 50, 0)]


def ply_header(fmt, n, extra=""):
    return ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "property uint label\n%send_header\n" % (fmt, n, extra))


seed("ply", "ascii.ply", ply_header("ascii", 4) +
     "".join("%g %g %g %d %d %d %d\n" % p for p in POINTS))
seed("ply", "binary.ply", ply_header("binary_little_endian", 4).encode() +
     b"".join(struct.pack("<fffBBBI", *p) for p in POINTS))
seed("ply", "binary_big_face.ply",
     ply_header("binary_big_endian", 4, "element face 1\nproperty list uchar int vertex_indices\n")
     .encode() + b"".join(struct.pack(">fffBBBI", *p) for p in POINTS) +
     struct.pack(">Biii", 3, 0, 1, 2))


def pcd_header(data, n, fields="x y z rgb label", size="4 4 4 4 4", type_="F F F U U",
               count="1 1 1 1 1", width=None, height=1, points=None):
    return ("# .PCD v0.7\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %s\n"
            "HEIGHT %s\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %s\nDATA %s\n"
            % (fields, size, type_, count, n if width is None else width, height,
               n if points is None else points, data))


def rgb(p):
    return (p[3] << 16) | (p[4] << 8) | p[5]


seed("pcd", "ascii.pcd", pcd_header("ascii", 4) +
     "".join("%g %g %g %d %d\n" % (p[0], p[1], p[2], rgb(p), p[6]) for p in POINTS))
seed("pcd", "binary.pcd", pcd_header("binary", 4).encode() +
     b"".join(struct.pack("<fffII", p[0], p[1], p[2], rgb(p), p[6]) for p in POINTS))
# binary_compressed with an LZF block of literals only (a valid LZF stream: a control byte
# 0..31 = that many + 1 literal bytes follow).
raw = b"".join(struct.pack("<%df" % 4, *[p[k] for p in POINTS]) for k in range(3))
raw += struct.pack("<4I", *[rgb(p) for p in POINTS]) + struct.pack("<4I", *[p[6] for p in POINTS])
lzf = b""
for i in range(0, len(raw), 32):
    chunk = raw[i:i + 32]
    lzf += bytes([len(chunk) - 1]) + chunk
seed("pcd", "binary_compressed.pcd", pcd_header("binary_compressed", 4).encode() +
     struct.pack("<II", len(lzf), len(raw)) + lzf)

seed("text", "xyzrgb.xyz", "".join("%g %g %g %d %d %d %d\n" % p for p in POINTS))
seed("text", "header.xyz", "//X Y Z R G B label\n" +
     "".join("%g %g %g %d %d %d %d\n" % p for p in POINTS))

# ---- clouds: hostile ------------------------------------------------------------------------
# SIZE x COUNT wrapping around 2^64 (8 x 2^61 = 2^64 -> a record of 8 bytes).
hostile("pcd", "size_count_wraps_to_zero.pcd",
        pcd_header("binary", 2, "x y z", "4 4 8", "F F F", "1 1 2305843009213693952").encode() +
        b"\0" * 16)
# ... to a small number: read as a normal cloud before.
hostile("pcd", "count_wraps_small.pcd",
        pcd_header("binary", 2, "x y z", "4 4 8", "F F F", "1 1 2305843009213693953").encode() +
        b"\0" * 32)
# A billion values per point in 74 bytes (allocated 8.8 GB before).
hostile("pcd", "count_a_billion_ascii.pcd",
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1000000000\nPOINTS 1\nDATA ascii\n1 2 3\n")
hostile("pcd", "count_sum_over_cap_ascii.pcd",
        pcd_header("ascii", 1, "x y z n", "4 4 4 4", "F F F F", "1 1 1 4094") + "0 0 0\n")
# HEIGHT 2^63+1 with POINTS 2 and no WIDTH: 2 x (2^63+1) wraps to 2.
hostile("pcd", "height_wraps.pcd",
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        "HEIGHT 9223372036854775809\nPOINTS 2\nDATA ascii\n0 0 0\n1 1 1\n")
hostile("pcd", "width_height_overflow.pcd",
        pcd_header("ascii", 2, width=4294967296, height=4294967297, points=2) + "0 0 0 0 0\n")
# binary_compressed with an empty compressed block for a non-empty body (crashed before).
hostile("pcd", "compressed_empty_block.pcd",
        pcd_header("binary_compressed", 4).encode() + struct.pack("<II", 0, 80))
# ... claiming far more than LZF can expand to (would allocate 1.9 GB).
hostile("pcd", "compressed_claims_gigabytes.pcd",
        pcd_header("binary_compressed", 100000000, "x y z rgb label").encode() +
        struct.pack("<II", 4, 2000000000 % (1 << 32)) + b"\x00\x00\x00\x00")
hostile("pcd", "compressed_corrupt_lzf.pcd",
        pcd_header("binary_compressed", 4).encode() + struct.pack("<II", 8, 80) +
        b"\xe0\xff\xff\xff\xff\xff\xff\xff")
hostile("pcd", "ascii_points_beyond_body.pcd", pcd_header("ascii", 4000000000) + "0 0 0 0 0\n")
hostile("pcd", "binary_points_beyond_body.pcd", pcd_header("binary", 4000000000).encode() +
        b"\0" * 20)
hostile("pcd", "points_over_uint32.pcd", pcd_header("binary", 5000000000).encode() + b"\0" * 20)
hostile("pcd", "five_thousand_fields.pcd",
        pcd_header("ascii", 1, "x y z " + " ".join("f%d" % i for i in range(5000)),
                   " ".join(["4"] * 5003), " ".join(["F"] * 5003), " ".join(["1"] * 5003)) +
        "0 " * 5003 + "\n")

hostile("ply", "list_count_1e30_ascii.ply",
        ply_header("ascii", 1, "element face 1\nproperty list uchar int vertex_indices\n") +
        "0 0 0.4 255 0 0 1\n1e30 0 1 2\n")
hostile("ply", "list_count_over_cap_binary.ply",
        ply_header("binary_little_endian", 1,
                   "element face 1\nproperty list uint int vertex_indices\n").encode() +
        struct.pack("<fffBBBI", *POINTS[0]) + struct.pack("<I", 4000000000) + b"\0" * 16)
hostile("ply", "list_before_vertex_huge.ply",
        "ply\nformat ascii 1.0\nelement face 1\nproperty list uint int idx\nelement vertex 1\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n"
        "4294967295 1 2 3\n0 0 0\n")
# A huge count of rows with no properties before the vertices (looped for ever before).
hostile("ply", "propertyless_rows_before_vertex.ply",
        "ply\nformat ascii 1.0\nelement junk 18446744073709551615\nelement vertex 1\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n")
hostile("ply", "vertex_count_beyond_body_ascii.ply", ply_header("ascii", 10**15) +
        "0 0 0.4 255 0 0 1\n")
hostile("ply", "vertex_count_beyond_body_binary.ply",
        ply_header("binary_little_endian", 10**15).encode() + struct.pack("<fffBBBI", *POINTS[0]))
hostile("ply", "five_thousand_properties.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\n" + "".join("property float p%d\n" % i for i in range(5000)) +
        "end_header\n" + "0 " * 5003 + "\n")

hostile("text", "five_thousand_columns.xyz", " ".join(["1"] * 5000) + "\n")
hostile("text", "only_nan.xyz", "nan nan nan 1 2 3\ninf 0 0 1 2 3\n")
hostile("text", "ragged.xyz", "0 0 0 1 2 3\n0 0\n")

# ---- sidecars, manifests, truth files -------------------------------------------------------
seed("sidecar", "four.labels", "peduncle-labels 1\npoints 4\nchecksum 0123456789abcdef\n"
     "source cloud.ply\nlabels\n1\n2\n3\n0\n")
hostile("sidecar", "points_2_to_the_64_minus_1.labels",
        "peduncle-labels 1\npoints 18446744073709551615\nchecksum 0123456789abcdef\n"
        "source a.ply\nlabels\n1\n2\n")
hostile("sidecar", "label_huge.labels",
        "peduncle-labels 1\npoints 1\nchecksum 0123456789abcdef\nsource a.ply\nlabels\n"
        "99999999999999999999999\n")
hostile("sidecar", "binary_garbage.labels", b"peduncle-labels 1\npoints 1\n\0\xff\xfe\n")

with open(os.path.join(HERE, "../../datasets/sample/manifest.json")) as f:
    seed("manifest", "sample.json", f.read())
seed("manifest", "small.json", json.dumps(
    {"version": 1, "name": "s", "clouds": [{"id": "a", "path": "a.ply", "trip": 1,
                                             "colour": "red"}],
     "splits": {"50-50": {"train": ["a"], "test": ["a"]}}}))
hostile("manifest", "nested_100000_deep.json",
        '{"version": 1, "clouds": [], "x": ' + "[" * 100000 + "]" * 100000 + "}")
hostile("manifest", "nested_objects_deep.json", '{"version": 1, "x": ' + '{"a":' * 20000 +
        "1" + "}" * 20000 + "}")
hostile("manifest", "unbalanced_deep.json", "[" * 100000)
hostile("manifest", "clouds_not_array.json", '{"version": 1, "clouds": 5}')

with open(os.path.join(HERE, "../../datasets/sample/sample_01_red.truth.json")) as f:
    seed("truth", "sample.truth.json", f.read())
hostile("truth", "nested_deep.truth.json", '{"version": 1, "peppers": ' + "[" * 100000 + "]" *
        100000 + "}")
hostile("truth", "peppers_not_objects.truth.json", '{"version": 1, "peppers": [1, 2, 3]}')

# ---- models ---------------------------------------------------------------------------------


def fnv(data):  # the model file's FNV-1a 64 (its start value, as Model.cpp has it)
    h = 1469598103934665603
    for b in data:
        h ^= b
        h = (h * 1099511628211) % (1 << 64)
    return "%016x" % h


def model(header, libsvm, kernel=None):
    h = json.loads(json.dumps(header))
    if kernel:
        h["svm"]["kernel"] = kernel
    h["svm"].pop("support_vectors", None)
    body = libsvm.encode()
    h["libsvm_bytes"] = len(body)
    h["libsvm_fnv1a64"] = fnv(body)
    return b"peduncle-model 1\n" + json.dumps(h, separators=(",", ":")).encode() + b"\n" + body


if len(sys.argv) > 1:
    with open(sys.argv[1], "rb") as f:
        data = f.read()
    first, header_text, libsvm = data.split(b"\n", 2)
    header = json.loads(header_text)
    seed("model", "rbf.model", data)
    seed("model", "poly.model", model(header,
         "svm_type c_svc\nkernel_type polynomial\ndegree 3\ngamma 0.5\ncoef0 0\nnr_class 2\ntotal_sv 2\n"
         "rho 0.1\nlabel 1 -1\nnr_sv 1 1\nSV\n1 1:0.5 2:0.25 \n-1 1:0.25 \n", "poly"))
    seed("model", "linear_probability.model", model(header,
         "svm_type c_svc\nkernel_type linear\nnr_class 2\ntotal_sv 2\nrho 0.1\nlabel 1 -1\n"
         "probA -1.5\nprobB 0.1\nnr_sv 1 1\nSV\n1 1:0.5 2:0.25 \n-1 1:0.25 \n", "linear"))
    two = "1 1:0.5 2:0.25\n-1 1:0.25\n"
    start = "svm_type c_svc\nkernel_type rbf\ngamma 0.01\nnr_class 2\ntotal_sv 2\n"
    hostile("model", "no_rho.model", model(header, start + "label 1 -1\nnr_sv 1 1\nSV\n" + two))
    hostile("model", "poly_no_nr_sv.model", model(header,
            "svm_type c_svc\nkernel_type polynomial\ndegree 3\ngamma 0.5\ncoef0 0\nnr_class 2\n"
            "total_sv 2\nrho 0.1\nlabel 1 -1\nSV\n" + two, "poly"))
    hostile("model", "label_before_nr_class.model", model(header,
            "svm_type c_svc\nkernel_type rbf\ngamma 0.01\nlabel 1 -1\nnr_class 2\ntotal_sv 2\n"
            "rho 0.1\nnr_sv 1 1\nSV\n" + two))
    hostile("model", "nr_sv_disagrees.model", model(header, start +
            "rho 0.1\nlabel 1 -1\nnr_sv 5 5\nSV\n" + two))
    hostile("model", "nr_sv_split_disagrees.model", model(header, start +
            "rho 0.1\nlabel 1 -1\nnr_sv 0 2\nSV\n" + two))
    hostile("model", "total_sv_huge.model", model(header,
            "svm_type c_svc\nkernel_type rbf\ngamma 0.01\nnr_class 2\ntotal_sv 2147483647\n"
            "rho 0.1\nlabel 1 -1\nnr_sv 2147483646 1\nSV\n" + two))
    hostile("model", "fewer_vectors_than_total_sv.model", model(header,
            "svm_type c_svc\nkernel_type rbf\ngamma 0.01\nnr_class 2\ntotal_sv 3\nrho 0.1\n"
            "label 1 -1\nnr_sv 1 2\nSV\n" + two + "\n"))
    hostile("model", "nan_value.model", model(header, start +
            "rho 0.1\nlabel 1 -1\nnr_sv 1 1\nSV\n1 1:nan 2:0.25\n-1 1:0.25\n"))
    hostile("model", "indices_not_increasing.model", model(header, start +
            "rho 0.1\nlabel 1 -1\nnr_sv 1 1\nSV\n1 2:0.5 1:0.25\n-1 1:0.25\n"))
    hostile("model", "index_overflows_int.model", model(header, start +
            "rho 0.1\nlabel 1 -1\nnr_sv 1 1\nSV\n1 4294967297:0.5\n-1 1:0.25\n"))
    hostile("model", "nr_class_huge.model", model(header,
            "svm_type c_svc\nkernel_type rbf\ngamma 0.01\nnr_class 4294967296\n"))
    hostile("model", "gamma_missing.model", model(header,
            "svm_type c_svc\nkernel_type rbf\nnr_class 2\ntotal_sv 2\nrho 0.1\nlabel 1 -1\n"
            "nr_sv 1 1\nSV\n" + two))
    deep = dict(header)
    h = model(header, libsvm.decode())
    first_line, htext, body = h.split(b"\n", 2)
    hostile("model", "header_nested_100000_deep.model", first_line + b"\n" + htext[:-1] +
            b',"x":' + b"[" * 100000 + b"]" * 100000 + b"}\n" + body)
    # Numbers that do not fit the field's type (undefined behaviour in nlohmann's get<T> before;
    # the campaign found the first, in training.seed).
    for name, path, value in [("scaling_1e300", ("scaling",), None),
                              ("degree_2_5", ("svm", "degree"), 2.5),
                              ("sor_mean_k_1e22", ("preprocess", "sor_mean_k"), 1e22)]:
        h2 = json.loads(json.dumps(header))
        if path == ("scaling",):
            h2["scaling"] = {"mean": [0.0] * 36, "scale": [1e300] * 36}
        else:
            h2[path[0]][path[1]] = value
        hostile("model", name + ".model", model(h2, libsvm.decode()))

# ---- RGB-D frames (the colour, depth and label-mask PNGs) and their intrinsics ---------------
import zlib  # noqa: E402


def chunk(kind, body, good=True):
    crc = zlib.crc32(kind + body) & 0xFFFFFFFF
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc if good else crc ^ 1)


def png(width, height, bit_depth, colour_type, rows=None, idat=None, crc_ok=True, iend=True,
        before=(), after=()):
    """A PNG of the given IHDR; `rows` (bytes, filter byte included) deflated unless `idat`;
    `before` and `after` are (type, body) chunks around the IDAT, each with a good CRC."""
    out = b"\x89PNG\r\n\x1a\n"
    out += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0))
    out += b"".join(chunk(k, b) for k, b in before)
    out += chunk(b"IDAT", idat if idat is not None else zlib.compress(rows), crc_ok)
    out += b"".join(chunk(k, b) for k, b in after)
    if iend:
        out += chunk(b"IEND", b"")
    return out


def grey16_rows(w, h):
    return b"".join(b"\0" + b"".join(struct.pack(">H", 400 + 10 * u + v) for u in range(w))
                    for v in range(h))


seed("rgbd", "depth16_4x3.png", png(4, 3, 16, 0, grey16_rows(4, 3)))
seed("rgbd", "depth16_with_holes.png",
     png(3, 2, 16, 0, b"\0" + struct.pack(">3H", 0, 500, 0) + b"\x01" + struct.pack(">3H", 7, 0, 9)))
seed("rgbd", "colour_rgb_2x2.png", png(2, 2, 8, 2, b"\0" + bytes(range(6)) + b"\0" + bytes(range(6))))
seed("rgbd", "grey8_2x2.png", png(2, 2, 8, 0, b"\0\1\2\0\3\4"))
hostile("rgbd", "ihdr_100000_square.png", png(100000, 100000, 16, 0, b"\0\0\0"))
hostile("rgbd", "ihdr_zero_width.png", png(0, 4, 16, 0, b"\0" * 4))
hostile("rgbd", "idat_truncated.png", png(4, 3, 16, 0, idat=zlib.compress(grey16_rows(4, 3))[:-9]))
hostile("rgbd", "idat_bad_crc.png", png(4, 3, 16, 0, grey16_rows(4, 3), crc_ok=False))
hostile("rgbd", "idat_empty.png", png(4, 3, 16, 0, idat=b""))
hostile("rgbd", "no_iend.png", png(4, 3, 16, 0, grey16_rows(4, 3), iend=False))
# An image stream that inflates to 8 MB for a 1x1 image (a decompression bomb).
hostile("rgbd", "inflates_past_ihdr.png", png(1, 1, 16, 0, b"\0" * (8 << 20)))
hostile("rgbd", "bad_filter_byte.png", png(2, 1, 16, 0, b"\x07" + b"\0" * 4))
hostile("rgbd", "depth16_rgb.png", png(2, 2, 16, 2, b"\0" + b"\0" * 12 + b"\0" + b"\0" * 12))
hostile("rgbd", "colour_type_5.png", png(2, 2, 8, 5, b"\0\0\0\0\0\0"))
hostile("rgbd", "chunk_length_2_to_31.png",
        b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 0x7FFFFFFF) + b"IHDR" + b"\0" * 13)
hostile("rgbd", "not_a_png.png", "P6\n2 2\n255\n" + "\0" * 12)
# Chunks whose CRCs are right but that libpng refuses (VTK's reader crashed on each of its
# errors; found by the campaign: a chunk named FF FF FF FF, whose empty body's CRC is FFFFFFFF).
RGB_2X2 = b"\0" + bytes(range(6)) + b"\0" + bytes(range(6))
PAL_2X2 = b"\0\0\1\0\1\0"
hostile("rgbd", "chunk_type_not_letters.png", png(2, 2, 8, 2, RGB_2X2, after=[(b"\xff" * 4, b"")]))
hostile("rgbd", "unknown_critical_chunk.png", png(2, 2, 8, 2, RGB_2X2, before=[(b"QRST", b"x")]))
hostile("rgbd", "palette_without_plte.png", png(2, 2, 8, 3, PAL_2X2))
hostile("rgbd", "plte_length_4.png", png(2, 2, 8, 3, PAL_2X2, before=[(b"PLTE", b"\0\1\2\3")]))
hostile("rgbd", "plte_after_idat.png", png(2, 2, 8, 3, PAL_2X2, after=[(b"PLTE", b"\0" * 6)]))
hostile("rgbd", "plte_twice.png",
        png(2, 2, 8, 3, PAL_2X2, before=[(b"PLTE", b"\0" * 6), (b"PLTE", b"\0" * 6)]))

seed("intrinsics", "pinhole.json", json.dumps(
    {"fx": 615.0, "fy": 615.5, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480}))
seed("intrinsics", "open3d.json", json.dumps(
    {"width": 640, "height": 480,
     "intrinsic_matrix": [615.0, 0, 0, 0, 615.5, 0, 320.0, 240.0, 1]}))
hostile("intrinsics", "nested_100000_deep.json", "[" * 100000 + "]" * 100000)
hostile("intrinsics", "width_1e300.json", json.dumps(
    {"fx": 1, "fy": 1, "cx": 0, "cy": 0, "width": 1e300, "height": 4}))
hostile("intrinsics", "width_16385.json", json.dumps(
    {"fx": 1, "fy": 1, "cx": 0, "cy": 0, "width": 16385, "height": 4}))
hostile("intrinsics", "fx_negative.json", json.dumps(
    {"fx": -1, "fy": 1, "cx": 0, "cy": 0, "width": 4, "height": 4}))
hostile("intrinsics", "fx_is_a_string.json",
        '{"fx": "615", "fy": 1, "cx": 0, "cy": 0, "width": 4, "height": 4}')
hostile("intrinsics", "matrix_of_8.json", json.dumps(
    {"width": 4, "height": 4, "intrinsic_matrix": [1, 0, 0, 0, 1, 0, 2, 2]}))
hostile("intrinsics", "matrix_nan.json",
        '{"width": 4, "height": 4, "intrinsic_matrix": [NaN, 0, 0, 0, 1, 0, 2, 2, 1]}')
hostile("intrinsics", "array_not_object.json", "[615, 615, 320, 240, 640, 480]")

# ---- the in-place label writer (writeLabelsInPlace: LabelPatch.cpp and the formats' patchers)
for name in ("ascii.ply", "binary.ply", "binary_big_face.ply"):
    with open(os.path.join(HERE, "corpus/ply", name), "rb") as f:
        seed("patch", name, f.read())
for name in ("ascii.pcd", "binary.pcd", "binary_compressed.pcd"):
    with open(os.path.join(HERE, "corpus/pcd", name), "rb") as f:
        seed("patch", name, f.read())
seed("patch", "header.xyz", "//X Y Z R G B label\n" +
     "".join("%g %g %g %d %d %d %d\n" % p for p in POINTS))
seed("patch", "float_class.xyz", "".join("%g %g %g %d %d %d %d.000\n" % p for p in POINTS))
seed("patch", "nan_point.pcd", pcd_header("ascii", 3) + "nan nan nan 0 1\n0 0 0 0 2\n1 1 1 0 3\n")
# No class column: the writer refuses (the app then writes a sidecar).
hostile("patch", "no_class_column.xyz", "0 0 0 1 2 3\n1 1 1 4 5 6\n")
hostile("patch", "label_list_property.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\nproperty list uchar int label\nend_header\n0 0 0 2 1 1\n")
hostile("patch", "label_count_2.pcd",
        pcd_header("ascii", 1, "x y z label", "4 4 4 4", "F F F U", "1 1 1 2") + "0 0 0 1 1\n")
hostile("patch", "count_wraps_small.pcd",
        pcd_header("binary", 2, "x y z label", "4 4 8 4", "F F F U", "1 1 2305843009213693953 1")
        .encode() + b"\0" * 40)
hostile("patch", "compressed_empty_block.pcd",
        pcd_header("binary_compressed", 4).encode() + struct.pack("<II", 0, 80))
hostile("patch", "vertex_count_beyond_body.ply", ply_header("ascii", 10**15) +
        "0 0 0.4 255 0 0 1\n")
hostile("patch", "ragged.xyz", "0 0 0 1 2 3 1\n0 0\n")
# An element without properties and 2^64 - 1 rows before the vertices, whose rows the body then
# cannot hold: the reader refuses it; the label writer, handed it by the app anyway, counted
# through the empty rows one at a time (found by the campaign, in binary; the ascii sibling
# looped the same way).
for enc, body in (("binary_little_endian", struct.pack("<fffI", 0, 0, 0.4, 1)),
                  ("ascii", b"0 0 0.4 1\n")):
    hostile("patch", "empty_rows_2e64_before_vertex_%s.ply" % enc.split("_")[0],
            ("ply\nformat %s 1.0\nelement camera 18446744073709551615\nelement vertex 2\n"
             "property float x\nproperty float y\nproperty float z\nproperty uint label\n"
             "end_header\n" % enc).encode() + body)
hostile("patch", "list_count_1e30_ascii.ply",
        ply_header("ascii", 1, "element face 1\nproperty list uchar int vertex_indices\n") +
        "0 0 0.4 255 0 0 1\n1e30 0 1 2\n")
