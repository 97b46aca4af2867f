#include "peduncle/core/synth/Synth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "peduncle/core/base/Random.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

const char* colourName(PepperColour c) {
  switch (c) {
    case PepperColour::Red:
      return "red";
    case PepperColour::Green:
      return "green";
    case PepperColour::Mixed:
      return "mixed";
  }
  return "red";
}

const char* clutterName(Clutter c) {
  switch (c) {
    case Clutter::None:
      return "none";
    case Clutter::Low:
      return "low";
    case Clutter::High:
      return "high";
  }
  return "low";
}

// ---------------------------------------------------------------------------------------------
// Scene construction

namespace {

using Vec = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

enum Part : uint8_t { kBody, kCalyx, kStalk, kStem, kLeaf, kNeighbour, kPartCount };

struct Sample {
  Vec p, n;
  Part part;
  Vec rgb;  ///< shaded colour, 0..1
};

struct Hsv {
  double h, s, v;
};

Vec hsvToRgb(Hsv c) {
  double h = std::fmod(c.h, 360.0);
  if (h < 0)
    h += 360.0;
  const double s = std::clamp(c.s, 0.0, 1.0), v = std::clamp(c.v, 0.0, 1.0);
  const double C = v * s, X = C * (1 - std::abs(std::fmod(h / 60.0, 2.0) - 1)), m = v - C;
  Vec rgb;
  if (h < 60)
    rgb = {C, X, 0};
  else if (h < 120)
    rgb = {X, C, 0};
  else if (h < 180)
    rgb = {0, C, X};
  else if (h < 240)
    rgb = {0, X, C};
  else if (h < 300)
    rgb = {X, 0, C};
  else
    rgb = {C, 0, X};
  return rgb + Vec::Constant(m);
}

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
  Vec local(double t, double f) const {
    const double st = std::sin(t), ct = std::cos(t);
    double r = radius * std::pow(std::max(st, 0.0), 0.75);
    const double lobe = 1.0 + lobeDepth * std::cos(lobes * (f - lobePhase)) * (0.4 + 0.6 * st);
    const double bottom = t > 0.55 * kPi ? (t - 0.55 * kPi) / (0.45 * kPi) : 0.0;
    r *= lobe * (1.0 - taper * bottom * bottom);
    double y = 0.5 * height * (ct >= 0 ? std::pow(ct, 0.6) : -std::pow(-ct, 0.85));
    if (t < dimpleAngle) {
      const double q = 1.0 - (t / dimpleAngle) * (t / dimpleAngle);
      y -= dimpleDepth * q * q;
    }
    // A few bumps at the bottom where the lobes end.
    if (bottom > 0)
      y -= 0.06 * height * bottom * std::max(0.0, std::cos(lobes * (f - lobePhase)));
    return {r * std::cos(f), y, r * std::sin(f)};
  }
  Vec world(double t, double f) const {
    const Vec l = local(t, f);
    return frame.toWorld(l.x(), l.y(), l.z());
  }
};

/// Samples a parametric surface on a grid fine enough for `spacing` and thins it to one sample
/// per `spacing` cell, so density is uniform whatever the parametrisation.
template <typename F>
void sampleSurface(std::vector<Sample>& out, Part part, double u0, double u1, double v0, double v1,
                   int nu, int nv, double spacing, F&& surface) {
  std::unordered_map<uint64_t, std::size_t> seen;
  const double du = (u1 - u0) / nu, dv = (v1 - v0) / nv;
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double u = u0 + i * du, v = v0 + j * dv;
      Vec p;
      if (!surface(u, v, p))
        continue;
      Vec pu, pv;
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
        out.push_back({p, n, part, Vec::Zero()});
    }
}

Vec bezier(const std::array<Vec, 4>& c, double t) {
  const double s = 1 - t;
  return s * s * s * c[0] + 3 * s * s * t * c[1] + 3 * s * t * t * c[2] + t * t * t * c[3];
}

/// Samples a tube of radius r(t) around a curve.
template <typename Curve, typename Radius>
void sampleTube(std::vector<Sample>& out, Part part, Curve&& curve, Radius&& radius, double length,
                double spacing) {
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
  sampleSurface(out, part, 0.0, 1.0, 0.0, 2 * kPi, nt, na, spacing,
                [&](double t, double a, Vec& p) {
                  const int i = std::clamp(static_cast<int>(std::lround(t * nt)), 0, nt);
                  const auto& [n1, n2] = frames[static_cast<std::size_t>(i)];
                  p = curve(t) + radius(t) * (std::cos(a) * n1 + std::sin(a) * n2);
                  return true;
                });
}

struct Scene {
  std::vector<Sample> samples;
  SynthTruth truth;
  BodyShape body;
};

void addBody(std::vector<Sample>& out, const BodyShape& body, Part part, double spacing,
             double calyxRadius) {
  sampleSurface(out, part, 0.0, kPi, 0.0, 2 * kPi, 700, 1400, spacing,
                [&](double t, double f, Vec& p) {
                  p = body.world(t, f);
                  if (calyxRadius > 0) {
                    // Under the calyx there is no visible body: the cap covers it.
                    const Vec top = body.world(0.0, 0.0);
                    const Vec d = p - top;
                    const double rho = (d - d.dot(body.frame.up) * body.frame.up).norm();
                    if (rho < calyxRadius * (0.8 + 0.2 * std::cos(5 * f)))
                      return false;
                  }
                  return true;
                });
}

Scene buildScene(const SynthParams& params, Random& rng) {
  Scene scene;
  auto& out = scene.samples;
  const double spacing = 0.0011;  // dense enough for the visibility test at 0.3-0.6 m
  // The fruit: 6-10 cm tall, 6-9 cm wide, 0.3-0.55 m ahead, tilted up to ~30 degrees.
  BodyShape& body = scene.body;
  body.height = rng.uniform(0.06, 0.10);
  body.radius = 0.5 * rng.uniform(0.06, 0.09);
  body.lobes = rng.integer(3, 4);
  body.lobeDepth = rng.uniform(0.04, 0.12);
  body.lobePhase = rng.uniform(0, 2 * kPi);
  body.dimpleDepth = rng.uniform(0.008, 0.016);
  body.dimpleAngle = rng.uniform(0.45, 0.7);
  body.taper = rng.uniform(0.15, 0.4);
  const Vec centre(rng.uniform(-0.03, 0.03), rng.uniform(-0.02, 0.03), rng.uniform(0.32, 0.52));
  const double tiltAngle = rng.uniform(0.0, 0.52);
  const double tiltAxis = rng.uniform(0, 2 * kPi);
  const Vec gravityUp(0, -1, 0);
  const Eigen::AngleAxisd tilt(tiltAngle, Vec(std::cos(tiltAxis), 0, std::sin(tiltAxis)));
  body.frame.origin = centre;
  body.frame.up = tilt * gravityUp;
  body.frame.a = (tilt * Vec::UnitX()).normalized();
  body.frame.b = body.frame.a.cross(body.frame.up).normalized();

  // Calyx: a sepal-edged cap 1.5-3 cm across in the dimple.
  const double calyxRadius = 0.5 * rng.uniform(0.015, 0.03);
  const Vec top = body.world(0.0, 0.0);
  const Vec up = body.frame.up;
  sampleSurface(
      out, kCalyx, 0.0, 1.0, 0.0, 2 * kPi, 120, 360, spacing, [&](double s, double f, Vec& p) {
        const double rEdge = calyxRadius * (0.8 + 0.2 * std::cos(5 * f));
        const double rho = s * rEdge;
        const Vec dir = std::cos(f) * body.frame.a + std::sin(f) * body.frame.b;
        // Follows the dimple's rise, 1.5 mm proud of it, domed in the middle.
        const double rise = body.dimpleDepth *
                            (1.0 - std::pow(1.0 - std::min(1.0, rho / (body.radius * 0.6)), 2.0));
        p = top + rho * dir + (rise + 0.0015 + 0.003 * (1 - s * s)) * up;
        return true;
      });
  addBody(out, body, kBody, spacing, calyxRadius);

  // Main stem: 1-2 cm thick, behind or beside the fruit, roughly vertical.
  const double stemRadius = 0.5 * rng.uniform(0.01, 0.02);
  const double stemAzimuth = rng.uniform(0.15 * kPi, 0.85 * kPi);  // mostly behind (+z side)
  const Vec stemDir(std::cos(stemAzimuth), 0, std::sin(stemAzimuth));
  const double stemDistance = body.radius * 0.7 + rng.uniform(0.025, 0.045);
  const Vec stemBase = centre + stemDistance * stemDir;
  const double stemLean = rng.uniform(-0.15, 0.15);
  auto stemAxis = [&](double t) {  // t = 0 bottom .. 1 top
    const double y = centre.y() + 0.09 - 0.26 * t;
    return Vec(stemBase.x() + stemLean * (y - centre.y()), y,
               stemBase.z() + 0.01 * std::sin(3 * t));
  };
  sampleTube(
      out, kStem, stemAxis, [&](double) { return stemRadius; }, 0.26, spacing);

  // Stalk: 0.7-1.5 cm thick, 2-6 cm long, from the calyx to the stem; sometimes lying flat.
  const double stalkRadius = 0.5 * rng.uniform(0.007, 0.015);
  const bool flat = rng.uniform() < 0.2;
  const double stalkLength = rng.uniform(0.02, 0.06);
  const Vec start = top + (body.dimpleDepth * 0.3 + 0.004) * up;
  // The attachment: the stem at a height that the stalk's length can reach.
  const double reach = std::min(stalkLength * 0.8, 0.045);
  Vec towardsStem = stemBase - centre;
  towardsStem.y() = 0;
  towardsStem.normalize();
  double attachY = start.y() - (flat ? 0.3 : 0.7) * reach;
  Vec attach = stemAxis((centre.y() + 0.09 - attachY) / 0.26) - stemRadius * 0.6 * towardsStem;
  std::array<Vec, 4> ctrl;
  ctrl[0] = start;
  if (flat) {
    const Vec along = (towardsStem - towardsStem.dot(up) * up).normalized();
    ctrl[1] = start + 0.35 * stalkLength * along + 0.002 * up;
    ctrl[2] = start + 0.7 * stalkLength * along + 0.004 * up;
  } else {
    ctrl[1] = start + 0.45 * stalkLength * up;
    ctrl[2] = attach - 0.4 * stalkLength * towardsStem + 0.2 * stalkLength * up;
  }
  ctrl[3] = attach;
  auto stalkCurve = [&](double t) { return bezier(ctrl, t); };
  double curveLength = 0;
  for (int i = 0; i < 100; ++i)
    curveLength += (stalkCurve((i + 1) / 100.0) - stalkCurve(i / 100.0)).norm();
  sampleTube(
      out, kStalk, stalkCurve, [&](double t) { return stalkRadius * (1.15 - 0.3 * t); },
      curveLength, spacing);

  // Leaves: thin, curved, some in front of the fruit or the peduncle.
  const int leafCount = params.clutter == Clutter::None  ? 1
                        : params.clutter == Clutter::Low ? rng.integer(2, 4)
                                                         : rng.integer(4, 6);
  for (int l = 0; l < leafCount; ++l) {
    const double a = rng.uniform(0.03, 0.06), b = rng.uniform(0.015, 0.03);
    // Where the leaf hangs: in front and low (hiding part of the fruit), beside, or behind; in
    // heavy clutter sometimes in front of the peduncle.
    const double kind = rng.uniform();
    const double frontShare = params.clutter == Clutter::High ? 0.35 : 0.2;
    Vec base;
    if (kind < frontShare) {
      base = centre + Vec(rng.uniform(-1.2, 1.2) * body.radius, rng.uniform(0.3, 1.0) * body.height,
                          -body.radius - rng.uniform(0.01, 0.03));
    } else if (kind < frontShare + 0.1 && params.clutter == Clutter::High) {
      base = top + Vec(rng.uniform(0.5, 1.2) * (rng.uniform() < 0.5 ? -1 : 1) * a,
                       rng.uniform(-0.03, 0.0), -body.radius - rng.uniform(0.01, 0.02));
    } else if (kind < 0.7) {
      const double side = rng.uniform() < 0.5 ? -1 : 1;
      base = centre + Vec(side * (body.radius + a * rng.uniform(0.6, 1.1)),
                          rng.uniform(-0.06, 0.05), rng.uniform(-0.01, 0.04));
    } else {
      base = centre + Vec(rng.uniform(-0.06, 0.06), rng.uniform(-0.07, 0.04),
                          body.radius + rng.uniform(0.02, 0.06));
    }
    const Eigen::AngleAxisd spin(rng.uniform(0, 2 * kPi), Vec::UnitZ());
    const Eigen::AngleAxisd turn(rng.uniform(-0.9, 0.9), Vec::UnitY());
    const Eigen::Matrix3d R = (turn * spin).toRotationMatrix();
    const double bendS = rng.uniform(-6, 6), bendT = rng.uniform(-10, 10);
    sampleSurface(
        out, kLeaf, -1.0, 1.0, -1.0, 1.0, 160, 90, spacing, [&](double s, double t, Vec& p) {
          const double w = 1 - s * s;  // leaf outline: wide in the middle, pointed at both ends
          if (t * t > w * (1.0 - 0.2 * s))
            return false;
          const Vec local(a * s, b * t, bendS * (a * s) * (a * s) + bendT * (b * t) * (b * t));
          p = base + R * local;
          return true;
        });
  }
  // A neighbouring green fruit now and then.
  if (params.clutter != Clutter::None &&
      rng.uniform() < (params.clutter == Clutter::High ? 0.6 : 0.2)) {
    BodyShape n = body;
    n.radius *= rng.uniform(0.6, 0.9);
    n.height *= rng.uniform(0.6, 0.9);
    n.lobePhase = rng.uniform(0, 2 * kPi);
    const double side = rng.uniform() < 0.5 ? -1 : 1;
    n.frame.origin = centre + Vec(side * (body.radius + n.radius + rng.uniform(0.005, 0.03)),
                                  rng.uniform(-0.02, 0.04), rng.uniform(0.0, 0.04));
    addBody(out, n, kNeighbour, spacing, 0.0);
  }

  auto& truth = scene.truth;
  truth.fruitCentre = centre.cast<float>();
  truth.up = up.cast<float>();
  truth.calyxCentre = top.cast<float>();
  truth.calyxRadius = static_cast<float>(calyxRadius);
  for (int i = 0; i <= 50; ++i)
    truth.stalk.push_back(stalkCurve(i / 50.0).cast<float>());
  truth.stalkRadius = static_cast<float>(stalkRadius * 1.15);
  truth.fruitHeight = static_cast<float>(body.height);
  truth.fruitWidth = static_cast<float>(2 * body.radius);
  truth.flatStalk = flat;
  return scene;
}

// ---------------------------------------------------------------------------------------------
// Colour and shading

void colourScene(Scene& scene, const SynthParams& params, Random& rng) {
  auto draw = [&](double h0, double dh, double s0, double s1, double v0, double v1) {
    return Hsv{h0 + rng.uniform(-dh, dh), rng.uniform(s0, s1), rng.uniform(v0, v1)};
  };
  const Hsv red = draw(356, 6, 0.75, 0.95, 0.55, 0.85);
  const Hsv green = draw(95, 12, 0.55, 0.85, 0.35, 0.6);
  std::array<Hsv, kPartCount> base;
  base[kBody] = params.colour == PepperColour::Green ? green : red;
  base[kCalyx] = draw(78, 14, 0.4, 0.7, 0.3, 0.55);  // green to brownish green
  base[kStalk] = draw(82, 14, 0.4, 0.7, 0.3, 0.55);
  base[kStem] = draw(90, 10, 0.45, 0.7, 0.3, 0.5);
  base[kLeaf] = draw(108, 10, 0.55, 0.8, 0.18, 0.38);  // darker green
  base[kNeighbour] = draw(98, 10, 0.55, 0.85, 0.3, 0.55);

  // Mixed: spatially coherent red/green patches from a smooth random field, thresholded so that
  // `redFraction` of the body is red.
  std::array<Vec, 4> waves;
  std::array<double, 4> phases;
  for (int k = 0; k < 4; ++k) {
    waves[k] = Vec(rng.normal(), rng.normal(), rng.normal()).normalized() *
               (2 * kPi / rng.uniform(0.04, 0.09));
    phases[k] = rng.uniform(0, 2 * kPi);
  }
  auto field = [&](const Vec& p) {
    double f = 0;
    for (int k = 0; k < 4; ++k)
      f += std::sin(waves[k].dot(p) + phases[k]);
    return f;
  };
  double threshold = -1e9;
  if (params.colour == PepperColour::Mixed) {
    std::vector<double> values;
    for (const auto& s : scene.samples)
      if (s.part == kBody)
        values.push_back(field(s.p));
    std::sort(values.begin(), values.end());
    const double q = std::clamp(1.0 - params.redFraction, 0.0, 1.0);
    threshold =
        values.empty()
            ? 0
            : values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))];
  }

  // Light: the sun from the upper left front; trip 2 is harsher (less ambient, more glare, a
  // left-right brightness gradient across the scene as in the paper's field photo).
  const bool harsh = params.trip == 2;
  const Vec light =
      Vec(rng.uniform(-0.6, -0.2), rng.uniform(-0.9, -0.5), rng.uniform(-0.7, -0.4)).normalized();
  const double ambient = harsh ? rng.uniform(0.25, 0.4) : rng.uniform(0.45, 0.6);
  const double diffuse = 1.0 - ambient;
  const double specular = harsh ? rng.uniform(0.35, 0.6) : rng.uniform(0.1, 0.25);
  const double gradient =
      harsh || rng.uniform() < 0.3 ? rng.uniform(-2.5, 2.5) : 0.0;  // per metre in x
  for (auto& s : scene.samples) {
    Hsv c = base[s.part];
    if (s.part == kBody && params.colour == PepperColour::Mixed && field(s.p) < threshold)
      c = green;
    c.h += rng.normal(0, 3.0);
    c.s += rng.normal(0, 0.04);
    c.v += rng.normal(0, 0.035);
    Vec n = s.n;
    const Vec view = (-s.p).normalized();
    if (n.dot(view) < 0)
      n = -n;  // two-sided surfaces (leaves)
    const double lambert = std::max(0.0, n.dot(light));
    double shade = ambient + diffuse * lambert;
    shade *= std::clamp(1.0 + gradient * s.p.x(), 0.4, 1.5);
    c.v *= shade;
    Vec rgb = hsvToRgb(c);
    // Glossy fruit: Blinn-Phong highlights towards white.
    if (s.part == kBody || s.part == kNeighbour) {
      const Vec h = (light + view).normalized();
      const double spec = specular * std::pow(std::max(0.0, n.dot(h)), 40.0);
      rgb = rgb * (1 - spec) + Vec::Constant(spec);
    }
    s.rgb = rgb.cwiseMax(0.0).cwiseMin(1.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Scan, fusion and sensor effects

struct View {
  Vec position;
  Eigen::Matrix3d toCamera;  // rows: camera x, y, z axes in world coordinates
};

std::vector<View> scanViews(const Vec& target, Random& rng) {
  // A short triangular scan in front of the fruit: the first view at the origin, then the
  // corners of a triangle a few centimetres across, all looking at the fruit.
  const int count = rng.integer(3, 5);
  std::vector<View> views;
  const double radius = rng.uniform(0.04, 0.08);
  const double phase = rng.uniform(0, 2 * kPi);
  for (int i = 0; i < count; ++i) {
    Vec pos = Vec::Zero();
    if (i > 0) {
      const double a = phase + 2 * kPi * (i - 1) / 3.0;
      pos = Vec(radius * std::cos(a), radius * std::sin(a), rng.uniform(-0.02, 0.02));
    }
    const Vec z = (target - pos).normalized();
    const Vec x = Vec(0, 1, 0).cross(z).normalized() * -1.0;  // keeps +x to the right, +y down
    const Vec y = z.cross(x).normalized();
    View v;
    v.position = pos;
    v.toCamera.row(0) = x.transpose();
    v.toCamera.row(1) = y.transpose();
    v.toCamera.row(2) = z.transpose();
    views.push_back(v);
  }
  return views;
}

/// Keeps the samples that some view sees: a z-buffer per view (640 x 480, F200-like optics) with
/// every sample splatted over 3 x 3 pixels, then a depth test with a small tolerance.
std::vector<uint8_t> visibility(const std::vector<Sample>& samples,
                                const std::vector<View>& views) {
  constexpr int W = 640, H = 480;
  constexpr double f = 580.0, cx = 319.5, cy = 239.5, tolerance = 0.0025;
  std::vector<uint8_t> seen(samples.size(), 0);
  std::vector<float> depth(static_cast<std::size_t>(W) * H);
  std::vector<std::array<double, 3>> projected(samples.size());
  for (const auto& v : views) {
    std::fill(depth.begin(), depth.end(), 1e9f);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Vec c = v.toCamera * (samples[i].p - v.position);
      projected[i] = {c.z() > 0.05 ? cx + f * c.x() / c.z() : -1e9, cy + f * c.y() / c.z(), c.z()};
      const int u = static_cast<int>(std::lround(projected[i][0]));
      const int w = static_cast<int>(std::lround(projected[i][1]));
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int px = u + dx, py = w + dy;
          if (px < 0 || py < 0 || px >= W || py >= H)
            continue;
          float& d = depth[static_cast<std::size_t>(py) * W + static_cast<std::size_t>(px)];
          d = std::min(d, static_cast<float>(c.z()));
        }
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const int u = static_cast<int>(std::lround(projected[i][0]));
      const int w = static_cast<int>(std::lround(projected[i][1]));
      if (u < 0 || w < 0 || u >= W || w >= H)
        continue;
      // Grazing surfaces are not reconstructed.
      const Vec ray = (samples[i].p - v.position).normalized();
      if (std::abs(samples[i].n.dot(ray)) < 0.12)
        continue;
      if (projected[i][2] <=
          depth[static_cast<std::size_t>(w) * W + static_cast<std::size_t>(u)] + tolerance)
        seen[i] = 1;
    }
  }
  return seen;
}

uint32_t labelOf(Part p) {
  switch (p) {
    case kBody:
      return kPepper;
    case kCalyx:
    case kStalk:
      return kPeduncle;
    default:
      return kOtherPlant;
  }
}

}  // namespace

LabeledCloud generatePepperCloud(const SynthParams& params, SynthTruth* truth) {
  Random rng(params.seed * 0x9e3779b97f4a7c15ull + 0x5eed);
  Scene scene = buildScene(params, rng);
  colourScene(scene, params, rng);
  const auto views = scanViews(scene.body.frame.origin, rng);
  const auto seen = visibility(scene.samples, views);

  // Fusion: one point per occupied voxel and part (a TSDF surface resampled at 2-3 mm), so each
  // output point keeps the exact label of the surface it came from.
  const double leaf = rng.uniform(0.002, 0.0023);
  struct Acc {
    Vec p = Vec::Zero(), rgb = Vec::Zero();
    int n = 0;
    Part part = kBody;
  };
  std::vector<std::pair<uint64_t, std::size_t>> keys;
  for (std::size_t i = 0; i < scene.samples.size(); ++i) {
    if (!seen[i])
      continue;
    const Vec& p = scene.samples[i].p;
    const auto kx = static_cast<uint64_t>(std::floor(p.x() / leaf) + (1 << 19));
    const auto ky = static_cast<uint64_t>(std::floor(p.y() / leaf) + (1 << 19));
    const auto kz = static_cast<uint64_t>(std::floor(p.z() / leaf) + (1 << 19));
    keys.push_back({(uint64_t(scene.samples[i].part) << 60) | (kz << 40) | (ky << 20) | kx, i});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Acc> voxels;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (k == 0 || keys[k].first != keys[k - 1].first)
      voxels.emplace_back();
    const Sample& s = scene.samples[keys[k].second];
    Acc& a = voxels.back();
    a.p += s.p;
    a.rgb += s.rgb;
    a.part = s.part;
    ++a.n;
  }
  // Depth noise along the line of sight (about 1 mm at 0.3 m to 3 mm at 0.6 m), outliers and
  // small holes.
  std::vector<Vec> holes;
  const int holeCount = rng.integer(1, 4);
  for (int h = 0; h < holeCount; ++h) {
    const Acc& a = voxels[static_cast<std::size_t>(rng.next() % voxels.size())];
    holes.push_back(a.p / a.n);
  }
  std::vector<double> holeRadius;
  for (int h = 0; h < holeCount; ++h)
    holeRadius.push_back(rng.uniform(0.003, 0.007));
  LabeledCloud cloud;
  cloud.reserve(voxels.size());
  for (const Acc& a : voxels) {
    Vec p = a.p / a.n;
    bool inHole = false;
    for (std::size_t h = 0; h < holes.size(); ++h)
      inHole = inHole || (p - holes[h]).norm() < holeRadius[h];
    if (inHole)
      continue;
    const double z = p.norm();
    const double sigma = std::clamp(0.001 + (z - 0.3) / 0.3 * 0.002, 0.0008, 0.0035);
    p += p.normalized() * rng.normal(0.0, sigma);
    if (rng.uniform() < 0.004)
      p += Vec(rng.normal(0, 0.015), rng.normal(0, 0.015), rng.normal(0, 0.015));
    const Vec rgb = (a.rgb / a.n * 255.0).array().round().cwiseMax(0.0).cwiseMin(255.0);
    cloud.addPoint(p.cast<float>(),
                   Rgb{static_cast<uint8_t>(rgb.x()), static_cast<uint8_t>(rgb.y()),
                       static_cast<uint8_t>(rgb.z())},
                   labelOf(a.part));
  }
  if (truth)
    *truth = scene.truth;
  return cloud;
}

}  // namespace peduncle::core
