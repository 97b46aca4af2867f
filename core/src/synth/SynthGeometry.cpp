#include "synth/SynthGeometry.h"

#include <algorithm>
#include <tuple>

#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core::synth {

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

Vec BodyShape::local(double t, double f) const {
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

BodyShape drawBodyShape(Random& rng) {
  BodyShape body;
  body.height = rng.uniform(0.06, 0.10);
  body.radius = 0.5 * rng.uniform(0.06, 0.09);
  body.lobes = rng.integer(3, 4);
  body.lobeDepth = rng.uniform(0.04, 0.12);
  body.lobePhase = rng.uniform(0, 2 * kPi);
  body.dimpleDepth = rng.uniform(0.008, 0.016);
  body.dimpleAngle = rng.uniform(0.45, 0.7);
  body.taper = rng.uniform(0.15, 0.4);
  return body;
}

void placeBody(BodyShape& body, const Vec& centre, double tiltAngle, double tiltAxis) {
  const Vec gravityUp(0, -1, 0);
  const Eigen::AngleAxisd tilt(tiltAngle, Vec(std::cos(tiltAxis), 0, std::sin(tiltAxis)));
  body.frame.origin = centre;
  body.frame.up = tilt * gravityUp;
  body.frame.a = (tilt * Vec::UnitX()).normalized();
  body.frame.b = body.frame.a.cross(body.frame.up).normalized();
}

Vec bezier(const std::array<Vec, 4>& c, double t) {
  const double s = 1 - t;
  return s * s * s * c[0] + 3 * s * s * t * c[1] + 3 * s * t * t * c[2] + t * t * t * c[3];
}

void addBody(std::vector<Sample>& out, const BodyShape& body, Part part, int instance,
             double spacing, double calyxRadius) {
  sampleSurface(out, part, instance, 0.0, kPi, 0.0, 2 * kPi, 700, 1400, spacing,
                [&](double t, double f, Vec& p) {
                  p = body.world(t, f);
                  if (calyxRadius > 0) {
                    const Vec top = body.world(0.0, 0.0);
                    const Vec d = p - top;
                    const double rho = (d - d.dot(body.frame.up) * body.frame.up).norm();
                    if (rho < calyxRadius * (0.8 + 0.2 * std::cos(5 * f)))
                      return false;
                  }
                  return true;
                });
}

void addCalyx(std::vector<Sample>& out, const BodyShape& body, int instance, double calyxRadius,
              double spacing) {
  const Vec top = body.world(0.0, 0.0);
  const Vec up = body.frame.up;
  sampleSurface(out, kCalyx, instance, 0.0, 1.0, 0.0, 2 * kPi, 120, 360, spacing,
                [&](double s, double f, Vec& p) {
                  const double rEdge = calyxRadius * (0.8 + 0.2 * std::cos(5 * f));
                  const double rho = s * rEdge;
                  const Vec dir = std::cos(f) * body.frame.a + std::sin(f) * body.frame.b;
                  // Follows the dimple's rise, 1.5 mm proud of it, domed in the middle.
                  const double rise =
                      body.dimpleDepth *
                      (1.0 - std::pow(1.0 - std::min(1.0, rho / (body.radius * 0.6)), 2.0));
                  p = top + rho * dir + (rise + 0.0015 + 0.003 * (1 - s * s)) * up;
                  return true;
                });
}

double curveLength(const Stalk& stalk) {
  double length = 0;
  for (int i = 0; i < 100; ++i)
    length += (stalk.at((i + 1) / 100.0) - stalk.at(i / 100.0)).norm();
  return length;
}

void addStalk(std::vector<Sample>& out, const Stalk& stalk, int instance, double radius,
              double spacing) {
  sampleTube(
      out, kStalk, instance, [&](double t) { return stalk.at(t); },
      [&](double t) { return radius * (1.15 - 0.3 * t); }, stalk.length, spacing);
}

void addLeaf(std::vector<Sample>& out, const Vec& base, double a, double b,
             const Eigen::Matrix3d& R, double bendS, double bendT, double spacing) {
  sampleSurface(
      out, kLeaf, -1, -1.0, 1.0, -1.0, 1.0, 160, 90, spacing, [&](double s, double t, Vec& p) {
        const double w = 1 - s * s;  // leaf outline: wide in the middle, pointed at both ends
        if (t * t > w * (1.0 - 0.2 * s))
          return false;
        const Vec local(a * s, b * t, bendS * (a * s) * (a * s) + bendT * (b * t) * (b * t));
        p = base + R * local;
        return true;
      });
}

Lighting drawLighting(Random& rng, bool harsh) {
  Lighting l;
  l.light =
      Vec(rng.uniform(-0.6, -0.2), rng.uniform(-0.9, -0.5), rng.uniform(-0.7, -0.4)).normalized();
  l.ambient = harsh ? rng.uniform(0.25, 0.4) : rng.uniform(0.45, 0.6);
  l.diffuse = 1.0 - l.ambient;
  l.specular = harsh ? rng.uniform(0.35, 0.6) : rng.uniform(0.1, 0.25);
  l.gradient = harsh || rng.uniform() < 0.3 ? rng.uniform(-2.5, 2.5) : 0.0;  // per metre in x
  return l;
}

Vec shade(const Sample& s, Hsv c, const Lighting& lighting, Random& rng) {
  c.h += rng.normal(0, 3.0);
  c.s += rng.normal(0, 0.04);
  c.v += rng.normal(0, 0.035);
  Vec n = s.n;
  const Vec view = (-s.p).normalized();
  if (n.dot(view) < 0)
    n = -n;  // two-sided surfaces (leaves)
  const double lambert = std::max(0.0, n.dot(lighting.light));
  double shading = lighting.ambient + lighting.diffuse * lambert;
  shading *= std::clamp(1.0 + lighting.gradient * s.p.x(), 0.4, 1.5);
  c.v *= shading;
  Vec rgb = hsvToRgb(c);
  // Glossy fruit: Blinn-Phong highlights towards white.
  if (s.part == kBody || s.part == kNeighbour) {
    const Vec h = (lighting.light + view).normalized();
    const double spec = lighting.specular * std::pow(std::max(0.0, n.dot(h)), 40.0);
    rgb = rgb * (1 - spec) + Vec::Constant(spec);
  }
  return rgb.cwiseMax(0.0).cwiseMin(1.0);
}

double PatchField::operator()(const Vec& p) const {
  double f = 0;
  for (int k = 0; k < 4; ++k)
    f += std::sin(waves[static_cast<std::size_t>(k)].dot(p) + phases[static_cast<std::size_t>(k)]);
  return f;
}

PatchField drawPatchField(Random& rng) {
  PatchField field;
  for (std::size_t k = 0; k < 4; ++k) {
    field.waves[k] = Vec(rng.normal(), rng.normal(), rng.normal()).normalized() *
                     (2 * kPi / rng.uniform(0.04, 0.09));
    field.phases[k] = rng.uniform(0, 2 * kPi);
  }
  return field;
}

std::vector<View> scanViews(const Vec& target, Random& rng) {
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

Fused fuse(const std::vector<Sample>& samples, const std::vector<uint8_t>& seen, Random& rng) {
  const double leaf = rng.uniform(0.002, 0.0023);
  struct Acc {
    Vec p = Vec::Zero(), rgb = Vec::Zero();
    int n = 0;
    Part part = kBody;
    int instance = -1;
  };
  // (part and voxel, pepper, sample): a voxel never mixes parts or peppers.
  std::vector<std::tuple<uint64_t, int, std::size_t>> keys;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!seen[i])
      continue;
    const Vec& p = samples[i].p;
    const auto kx = static_cast<uint64_t>(std::floor(p.x() / leaf) + (1 << 19));
    const auto ky = static_cast<uint64_t>(std::floor(p.y() / leaf) + (1 << 19));
    const auto kz = static_cast<uint64_t>(std::floor(p.z() / leaf) + (1 << 19));
    keys.emplace_back((uint64_t(samples[i].part) << 60) | (kz << 40) | (ky << 20) | kx,
                      samples[i].instance, i);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Acc> voxels;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (k == 0 || std::get<0>(keys[k]) != std::get<0>(keys[k - 1]) ||
        std::get<1>(keys[k]) != std::get<1>(keys[k - 1]))
      voxels.emplace_back();
    const Sample& s = samples[std::get<2>(keys[k])];
    Acc& a = voxels.back();
    a.p += s.p;
    a.rgb += s.rgb;
    a.part = s.part;
    a.instance = s.instance;
    ++a.n;
  }
  Fused fused;
  if (voxels.empty())
    return fused;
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
  LabeledCloud& cloud = fused.cloud;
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
    fused.parts.push_back(a.part);
    fused.instances.push_back(a.instance);
  }
  return fused;
}

float stalkVisibleShare(const Fused& fused, int instance,
                        const std::vector<Eigen::Vector3f>& line) {
  if (line.size() < 2)
    return 0;
  std::vector<uint8_t> hit(line.size() - 1, 0);
  const auto& pos = fused.cloud.positions();
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (fused.parts[i] != kStalk || fused.instances[i] != instance)
      continue;
    std::size_t best = 0;
    float bestD = 1e30f;
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      const float d = (pos[i] - 0.5f * (line[k] + line[k + 1])).squaredNorm();
      if (d < bestD) {
        bestD = d;
        best = k;
      }
    }
    hit[best] = 1;
  }
  std::size_t n = 0;
  for (auto h : hit)
    n += h;
  return static_cast<float>(n) / static_cast<float>(hit.size());
}

float bodySeenShare(const std::vector<Sample>& samples, const std::vector<uint8_t>& seen,
                    int instance) {
  std::size_t all = 0, visible = 0;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (samples[i].part == kBody && samples[i].instance == instance) {
      ++all;
      visible += seen[i];
    }
  return all ? static_cast<float>(visible) / static_cast<float>(all) : 0.0f;
}

}  // namespace peduncle::core::synth
