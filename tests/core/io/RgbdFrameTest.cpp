// RGB-D frames: a plane at a known depth, seen by a camera with known intrinsics, written as
// 16-bit PNG by VTK, comes back as points on that plane; bad inputs are refused by name.

#include "peduncle/core/io/RgbdFrame.h"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <zlib.h>

#include <cmath>

#include "TestPng.h"
#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;

namespace {

using test::writePng;

constexpr int kW = 64, kH = 48;
const core::PinholeIntrinsics kCamera{60.0, 62.0, 31.5, 23.0, kW, kH};

/// The plane n.p = d (a tilted board about 0.8 m away).
const Eigen::Vector3d kNormal = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
constexpr double kOffset = 0.8;

/// Where pixel (u, v)'s ray meets the plane.
Eigen::Vector3d onPlane(int u, int v) {
  const Eigen::Vector3d ray((u - kCamera.cx) / kCamera.fx, (v - kCamera.cy) / kCamera.fy, 1.0);
  return ray * (kOffset / kNormal.dot(ray));
}

bool holeAt(int u, int v) {
  return u >= 10 && u < 14 && v >= 5 && v < 8;  // 12 pixels without depth
}

struct Pair {
  std::string colour, depth, intrinsics;
};

Pair writePair(const test::TempDir& dir) {
  Pair p{dir.file("colour.png"), dir.file("depth.png"), dir.file("k.json")};
  writePng(p.colour, kW, kH, 3, false, [](int u, int v, int c) {
    return c == 0 ? 4 * u : c == 1 ? 5 * v : 200;  // red grows to the right, green downwards
  });
  writePng(p.depth, kW, kH, 1, true, [](int u, int v, int) {
    return holeAt(u, v) ? 0 : int(std::lround(onPlane(u, v).z() / 0.001));  // millimetres
  });
  test::writeBytes(p.intrinsics,
                   R"({"fx": 60, "fy": 62, "cx": 31.5, "cy": 23, "width": 64, "height": 48})");
  return p;
}

/// A PNG built byte by byte (the writers make only RGB and grey): IHDR of the given depth and
/// colour type, the `chunks` before IDAT, the filtered rows deflated, IEND.
std::string pngBytes(int w, int h, int depth, int colourType, const std::string& rows,
                     const std::vector<std::pair<std::string, std::string>>& chunks) {
  auto u32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  auto chunk = [&](const std::string& type, const std::string& body) {
    const std::string typed = type + body;
    const auto crc = crc32(0, reinterpret_cast<const Bytef*>(typed.data()), uInt(typed.size()));
    return u32(uint32_t(body.size())) + typed + u32(uint32_t(crc));
  };
  std::string ihdr = u32(uint32_t(w)) + u32(uint32_t(h));
  ihdr += {char(depth), char(colourType), 0, 0, 0};
  std::string out = "\x89PNG\r\n\x1a\n" + chunk("IHDR", ihdr);
  for (const auto& [type, body] : chunks)
    out += chunk(type, body);
  uLongf size = compressBound(uLong(rows.size()));
  std::string packed(size, '\0');
  compress(reinterpret_cast<Bytef*>(packed.data()), &size,
           reinterpret_cast<const Bytef*>(rows.data()), uLong(rows.size()));
  packed.resize(size);
  return out + chunk("IDAT", packed) + chunk("IEND", "");
}

}  // namespace

TEST(RgbdFrame, APlaneAtAKnownDepthComesBackWithinAMillimetre) {
  test::TempDir dir;
  const Pair p = writePair(dir);
  auto k = core::readIntrinsics(p.intrinsics);
  ASSERT_TRUE(k.ok()) << k.error().message();
  EXPECT_DOUBLE_EQ(k.value().fy, 62.0);
  auto frame = core::readRgbdFrame(p.colour, p.depth, k.value());
  ASSERT_TRUE(frame.ok()) << frame.error().message();
  const auto& f = frame.value();
  ASSERT_EQ(f.width, kW);
  ASSERT_EQ(f.height, kH);
  EXPECT_EQ(f.missing, 12u);
  double worst = 0;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const auto& q = f.positions[std::size_t(v) * kW + u];
      if (holeAt(u, v)) {
        EXPECT_TRUE(std::isnan(q.x())) << u << "," << v;
        continue;
      }
      worst = std::max(worst, (q.cast<double>() - onPlane(u, v)).norm());
      const auto& c = f.colours[std::size_t(v) * kW + u];
      ASSERT_EQ(c[0], 4 * u);
      ASSERT_EQ(c[1], 5 * v);
    }
  EXPECT_LT(worst, 0.001);  // millimetre depth steps: at most half a millimetre along the ray

  // Written as an organized PCD, read back by our reader and by PCL.
  const std::string out = dir.file("frame.pcd");
  ASSERT_TRUE(core::writeRgbdFramePcd(out, f).ok());
  auto ours = core::readCloud(out);
  ASSERT_TRUE(ours.ok()) << ours.error().message();
  EXPECT_EQ(ours.value().info.width, std::size_t(kW));
  EXPECT_EQ(ours.value().info.height, std::size_t(kH));
  EXPECT_EQ(ours.value().info.dropped, 12u);
  EXPECT_TRUE(ours.value().info.hasSensorPose);
  EXPECT_EQ(ours.value().cloud.size(), std::size_t(kW * kH - 12));
  pcl::PointCloud<pcl::PointXYZRGBL> theirs;
  ASSERT_EQ(pcl::io::loadPCDFile(out, theirs), 0);
  EXPECT_EQ(theirs.width, std::uint32_t(kW));
  EXPECT_EQ(theirs.height, std::uint32_t(kH));
  EXPECT_FALSE(theirs.is_dense);
  const auto& px = theirs.at(40, 30);  // column 40, row 30
  EXPECT_NEAR((px.getVector3fMap().cast<double>() - onPlane(40, 30)).norm(), 0.0, 0.001);
  EXPECT_EQ(px.r, 160);
  EXPECT_EQ(px.g, 150);
  EXPECT_TRUE(std::isnan(theirs.at(11, 6).x));
}

TEST(RgbdFrame, AMaskBecomesLabels) {
  test::TempDir dir;
  const Pair p = writePair(dir);
  const std::string mask = dir.file("mask.png");
  writePng(mask, kW, kH, 1, false, [](int u, int, int) { return u < 32 ? 1 : 2; });
  core::RgbdOptions o;
  o.labelsPath = mask;
  auto frame = core::readRgbdFrame(p.colour, p.depth, kCamera, o);
  ASSERT_TRUE(frame.ok()) << frame.error().message();
  EXPECT_EQ(frame.value().labels[5 * kW + 3], 1u);
  EXPECT_EQ(frame.value().labels[5 * kW + 40], 2u);
  const auto cloud = frame.value().toCloud();
  EXPECT_EQ(cloud.size(), std::size_t(kW * kH - 12));
  EXPECT_TRUE(cloud.sensorPose().present);
  EXPECT_GT(cloud.labelCounts().at(1), 1000u);
}

// A palette colour image gives its palette's colours (VTK's reader expanded them so before
// libpng decoded the frames directly); a 4-bit grey mask and a palette mask give their values
// as class ids, unscaled.
TEST(RgbdFrame, PaletteColourAndFourBitMaskAreExpanded) {
  test::TempDir dir;
  const Pair p = writePair(dir);
  std::string indices, nibbles;
  for (int v = 0; v < kH; ++v) {
    indices += '\0';
    nibbles += '\0';
    for (int u = 0; u < kW; ++u)
      indices += char((u + v) % 2);
    for (int u = 0; u < kW; u += 2)
      nibbles += char(((u < 32 ? 1 : 2) << 4) | (u + 1 < 32 ? 1 : 2));
  }
  const std::string palette = dir.file("palette.png"), mask = dir.file("mask4.png");
  test::writeBytes(palette, pngBytes(kW, kH, 8, 3, indices,
                                     {{"PLTE", std::string("\x0a\x14\x1e\xc8\x64\x32", 6)}}));
  test::writeBytes(mask, pngBytes(kW, kH, 4, 0, nibbles, {}));
  core::RgbdOptions o;
  o.labelsPath = mask;
  auto frame = core::readRgbdFrame(palette, p.depth, kCamera, o);
  ASSERT_TRUE(frame.ok()) << frame.error().message();
  const auto& f = frame.value();
  EXPECT_EQ(f.colours[5 * kW + 3], (core::Rgb{10, 20, 30}));    // index (3 + 5) % 2 = 0
  EXPECT_EQ(f.colours[5 * kW + 4], (core::Rgb{200, 100, 50}));  // index 1
  EXPECT_EQ(f.labels[5 * kW + 3], 1u);
  EXPECT_EQ(f.labels[5 * kW + 40], 2u);
  const std::string paletteMask = dir.file("mask_palette.png");  // as VOC-style masks are
  test::writeBytes(paletteMask,
                   pngBytes(kW, kH, 8, 3, indices, {{"PLTE", std::string("\0\0\0\x80\0\0", 6)}}));
  o.labelsPath = paletteMask;
  auto voc = core::readRgbdFrame(p.colour, p.depth, kCamera, o);
  ASSERT_TRUE(voc.ok()) << voc.error().message();
  EXPECT_EQ(voc.value().labels[5 * kW + 3], 0u);
  EXPECT_EQ(voc.value().labels[5 * kW + 4], 1u);
}

TEST(RgbdFrame, BadInputsAreRefusedWithTheFileAndTheReason) {
  test::TempDir dir;
  const Pair p = writePair(dir);
  auto refused = [&](const std::string& colour, const std::string& depth,
                     const core::PinholeIntrinsics& k, const std::string& file,
                     const std::string& words) {
    auto r = core::readRgbdFrame(colour, depth, k);
    ASSERT_FALSE(r.ok()) << words;
    EXPECT_EQ(r.error().file, file);
    EXPECT_NE(r.error().reason.find(words), std::string::npos) << r.error().reason;
  };
  // 8-bit depth.
  const std::string depth8 = dir.file("depth8.png");
  writePng(depth8, kW, kH, 1, false, [](int, int, int) { return 100; });
  refused(p.colour, depth8, kCamera, depth8, "8-bit");
  // Sizes that differ.
  const std::string small = dir.file("small.png");
  writePng(small, 32, 24, 1, true, [](int, int, int) { return 800; });
  refused(p.colour, small, kCamera, small, "32x24 but the colour image is 64x48");
  core::PinholeIntrinsics other = kCamera;
  other.width = 640;
  refused(p.colour, p.depth, other, p.depth, "intrinsics are for 640x48");
  // Not a PNG; missing.
  const std::string text = dir.file("depth.txt");
  test::writeBytes(text, "not an image");
  refused(p.colour, text, kCamera, text, "not a PNG");
  refused(p.colour, dir.file("missing.png"), kCamera, dir.file("missing.png"), "no such file");
  // A truncated PNG.
  const std::string cut = dir.file("cut.png");
  const std::string bytes = test::readBytes(p.depth);
  test::writeBytes(cut, bytes.substr(0, bytes.size() / 2));
  auto r = core::readRgbdFrame(p.colour, cut, kCamera);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, cut);
}

TEST(RgbdFrame, IntrinsicsNameWhatIsWrong) {
  test::TempDir dir;
  const std::string k = dir.file("k.json");
  auto reason = [&](const std::string& json) {
    test::writeBytes(k, json);
    auto r = core::readIntrinsics(k);
    EXPECT_FALSE(r.ok()) << json;
    if (!r.ok()) {
      EXPECT_EQ(r.error().file, k);
    }
    return r.ok() ? std::string() : r.error().reason;
  };
  EXPECT_NE(reason(R"({"fx": 60, "fy": 62, "cx": 31.5, "width": 64, "height": 48})")
                .find("missing key 'cy'"),
            std::string::npos);
  EXPECT_NE(reason(R"({"fx": 60, "fy": 62, "cx": 1, "cy": 1, "width": 1e9, "height": 48})")
                .find("width and height"),
            std::string::npos);
  EXPECT_NE(reason(R"({"fx": -1, "fy": 62, "cx": 1, "cy": 1, "width": 64, "height": 48})")
                .find("fx and fy"),
            std::string::npos);
  EXPECT_NE(reason("[1, 2]").find("JSON object"), std::string::npos);
  EXPECT_NE(reason("{").find("not valid JSON"), std::string::npos);
  // Open3D's layout.
  test::writeBytes(k, R"({"width": 640, "height": 480,
                          "intrinsic_matrix": [525, 0, 0, 0, 526, 0, 319.5, 239.5, 1]})");
  auto o3d = core::readIntrinsics(k);
  ASSERT_TRUE(o3d.ok()) << o3d.error().message();
  EXPECT_DOUBLE_EQ(o3d.value().fx, 525);
  EXPECT_DOUBLE_EQ(o3d.value().fy, 526);
  EXPECT_DOUBLE_EQ(o3d.value().cx, 319.5);
  EXPECT_DOUBLE_EQ(o3d.value().cy, 239.5);
}
