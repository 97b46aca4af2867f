#pragma once

// The generator's building blocks, shared by the one-pepper clouds (Synth.cpp) and the crop-row
// scenes (SynthScene.cpp): parametric surfaces sampled at a uniform density, the fruit body,
// calyx, stalk and leaf shapes, shading, the scan's visibility and the fusion into a cloud.
// Every random draw happens in the callers, in a fixed order, so clouds stay byte-identical.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "peduncle/core/base/Random.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core::synth {

using Vec = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

enum Part : uint8_t { kBody, kCalyx, kStalk, kStem, kLeaf, kNeighbour, kPartCount };

struct Sample {
  Vec p, n;
  Part part;
  int instance;  ///< the pepper a body, calyx or stalk sample belongs to; -1 for the rest
  Vec rgb;       ///< shaded colour, 0..1
};

struct Hsv {
  double h, s, v;
};

Vec hsvToRgb(Hsv c);

/// An orthonormal frame of the fruit: `up` against gravity, `a` and `b` horizontal-ish.
struct Frame {
  Vec origin, a, up, b;
  Vec toWorld(double x, double y, double z) const { return origin + x * a + y * up + z * b; }
};

/// Bell-pepper body: lobed, shouldered, dimpled at the top, tapered at the bottom.
struct BodyShape {
  double radius, height, lobeDepth, lobePhase, dimpleDepth, dimpleAngle, taper;
  int lobes;
  Frame frame;

  /// Local point for polar angle t (0 = top) and azimuth f.
  Vec local(double t, double f) const;
  Vec world(double t, double f) const {
    const Vec l = local(t, f);
    return frame.toWorld(l.x(), l.y(), l.z());
  }
};

/// Draws a body's shape (not its frame) in the generator's order.
BodyShape drawBodyShape(Random& rng);
/// Sets the body's frame: centre, tilted from gravity's up by `tiltAngle` about a horizontal
/// axis at azimuth `tiltAxis`.
void placeBody(BodyShape& body, const Vec& centre, double tiltAngle, double tiltAxis);

/// Samples a parametric surface on a grid fine enough for `spacing` and thins it to one sample
/// per `spacing` cell, so density is uniform whatever the parametrisation.
template <typename F>
void sampleSurface(std::vector<Sample>& out, Part part, int instance, double u0, double u1,
                   double v0, double v1, int nu, int nv, double spacing, F&& surface) {
  std::unordered_map<uint64_t, std::size_t> seen;
  const double du = (u1 - u0) / nu, dv = (v1 - v0) / nv;
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double u = u0 + i * du, v = v0 + j * dv;
      Vec p;
      if (!surface(u, v, p))
        continue;
      const double eu = std::max(du * 0.5, 1e-6), ev = std::max(dv * 0.5, 1e-6);
      Vec a, b, c, d;
      const bool okU = surface(u + eu, v, a) && surface(u - eu, v, b);
      const bool okV = surface(u, v + ev, c) && surface(u, v - ev, d);
      if (!okU || !okV)
        continue;
      Vec n = (a - b).cross(c - d);
      if (n.norm() < 1e-14)
        continue;
      n.normalize();
      const auto kx = static_cast<int64_t>(std::floor(p.x() / spacing)) + (1 << 20);
      const auto ky = static_cast<int64_t>(std::floor(p.y() / spacing)) + (1 << 20);
      const auto kz = static_cast<int64_t>(std::floor(p.z() / spacing)) + (1 << 20);
      const uint64_t key = (uint64_t(kz) << 42) ^ (uint64_t(ky) << 21) ^ uint64_t(kx);
      if (seen.emplace(key, out.size()).second)
        out.push_back({p, n, part, instance, Vec::Zero()});
    }
}

Vec bezier(const std::array<Vec, 4>& c, double t);

/// Samples a tube of radius r(t) around a curve.
template <typename Curve, typename Radius>
void sampleTube(std::vector<Sample>& out, Part part, int instance, Curve&& curve, Radius&& radius,
                double length, double spacing) {
  const int nt = std::max(8, static_cast<int>(length / (spacing * 0.3)));
  const int na = 90;
  Vec prevRef = Vec::UnitX();
  std::vector<std::pair<Vec, Vec>> frames(static_cast<std::size_t>(nt) + 1);
  for (int i = 0; i <= nt; ++i) {
    const double t = double(i) / nt;
    const Vec tangent =
        (curve(std::min(1.0, t + 1e-3)) - curve(std::max(0.0, t - 1e-3))).normalized();
    Vec n1 = prevRef - prevRef.dot(tangent) * tangent;
    if (n1.norm() < 1e-6)
      n1 = tangent.unitOrthogonal();
    n1.normalize();
    prevRef = n1;
    frames[static_cast<std::size_t>(i)] = {n1, tangent.cross(n1)};
  }
  sampleSurface(out, part, instance, 0.0, 1.0, 0.0, 2 * kPi, nt, na, spacing,
                [&](double t, double a, Vec& p) {
                  const int i = std::clamp(static_cast<int>(std::lround(t * nt)), 0, nt);
                  const auto& [n1, n2] = frames[static_cast<std::size_t>(i)];
                  p = curve(t) + radius(t) * (std::cos(a) * n1 + std::sin(a) * n2);
                  return true;
                });
}

/// The fruit's surface; under the calyx (radius > 0) the cap covers it.
void addBody(std::vector<Sample>& out, const BodyShape& body, Part part, int instance,
             double spacing, double calyxRadius);
/// A sepal-edged cap of `calyxRadius` in the fruit's dimple.
void addCalyx(std::vector<Sample>& out, const BodyShape& body, int instance, double calyxRadius,
              double spacing);

/// A stalk from `start` (just above the calyx) to `attach` on the stem: a cubic Bezier.
struct Stalk {
  std::array<Vec, 4> ctrl;
  double length = 0;
  Vec at(double t) const { return bezier(ctrl, t); }
};
/// Samples the stalk as a tube tapering from 1.15 to 0.85 times `radius`.
void addStalk(std::vector<Sample>& out, const Stalk& stalk, int instance, double radius,
              double spacing);
/// Curve length by 100 chords.
double curveLength(const Stalk& stalk);

/// A thin curved leaf of half-length `a` and half-width `b` at `base`, rotated by `R`.
void addLeaf(std::vector<Sample>& out, const Vec& base, double a, double b,
             const Eigen::Matrix3d& R, double bendS, double bendT, double spacing);

/// The sun and the camera's response for one cloud.
struct Lighting {
  Vec light;
  double ambient, diffuse, specular, gradient;
};
/// Draws the light; trip 2 (`harsh`) has less ambient, more glare and a left-right gradient.
Lighting drawLighting(Random& rng, bool harsh);
/// Jitters `c` per sample and shades it (Lambert, gradient, Blinn-Phong on fruit).
Vec shade(const Sample& s, Hsv c, const Lighting& lighting, Random& rng);

/// A smooth random field for the red/green patches of mixed peppers.
struct PatchField {
  std::array<Vec, 4> waves;
  std::array<double, 4> phases;
  double operator()(const Vec& p) const;
};
PatchField drawPatchField(Random& rng);

struct View {
  Vec position;
  Eigen::Matrix3d toCamera;  // rows: camera x, y, z axes in world coordinates
};

/// A short triangular scan in front of `target`: the first view at the origin.
std::vector<View> scanViews(const Vec& target, Random& rng);
/// Which samples some view sees (a z-buffer per view, F200-like optics).
std::vector<uint8_t> visibility(const std::vector<Sample>& samples, const std::vector<View>& views);

uint32_t labelOf(Part p);

/// A cloud fused from the seen samples, and for each output point its part and pepper.
struct Fused {
  LabeledCloud cloud;
  std::vector<Part> parts;
  std::vector<int> instances;
};
/// Fusion: one point per occupied voxel, part and pepper (a TSDF surface resampled at 2-3 mm),
/// then depth noise along the line of sight, outliers and small holes.
Fused fuse(const std::vector<Sample>& samples, const std::vector<uint8_t>& seen, Random& rng);

/// Share of `centreline`'s segments that have a fused stalk point of `instance` nearest to them.
float stalkVisibleShare(const Fused& fused, int instance, const std::vector<Eigen::Vector3f>& line);
/// Share of the pepper's body samples that some view saw.
float bodySeenShare(const std::vector<Sample>& samples, const std::vector<uint8_t>& seen,
                    int instance);

}  // namespace peduncle::core::synth
