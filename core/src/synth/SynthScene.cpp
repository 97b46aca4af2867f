// Crop-row scenes: several peppers on one main stem, for the cut-pose work.

#include <algorithm>
#include <cmath>

#include "peduncle/core/base/Random.h"
#include "peduncle/core/synth/Synth.h"
#include "synth/SynthGeometry.h"

namespace peduncle::core {

namespace {

using namespace synth;

struct ScenePepper {
  BodyShape body;
  double calyxRadius = 0, stalkRadius = 0;
  Stalk stalk;
  PepperColour colour = PepperColour::Red;
  double redFraction = 1.0;
};

struct CropScene {
  std::vector<Sample> samples;
  std::vector<ScenePepper> peppers;
  Vec target;
};

PepperColour drawColour(PepperColour sceneColour, Random& rng, double& redFraction) {
  if (sceneColour != PepperColour::Mixed) {
    redFraction = sceneColour == PepperColour::Green ? 0.0 : 1.0;
    return sceneColour;
  }
  const double u = rng.uniform();
  if (u < 0.5) {
    redFraction = 1.0;
    return PepperColour::Red;
  }
  if (u < 0.85) {
    redFraction = 0.0;
    return PepperColour::Green;
  }
  redFraction = rng.uniform(0.25, 0.8);
  return PepperColour::Mixed;
}

CropScene buildCropScene(const SynthParams& params, Random& rng) {
  CropScene scene;
  auto& out = scene.samples;
  const double spacing = 0.0011;

  // The main stem: 1.2-2.2 cm thick, 0.5-0.6 m ahead, nearly vertical, through the whole view.
  const double stemRadius = 0.5 * rng.uniform(0.012, 0.022);
  const Vec stemCentre(rng.uniform(-0.02, 0.02), rng.uniform(-0.01, 0.01), rng.uniform(0.5, 0.6));
  const double leanX = rng.uniform(-0.1, 0.1), leanZ = rng.uniform(-0.1, 0.1);
  const double wiggle = rng.uniform(0.0, 0.008), wigglePhase = rng.uniform(0, 2 * kPi);
  auto stemAt = [&](double y) {
    const double dy = y - stemCentre.y();
    return Vec(stemCentre.x() + leanX * dy + wiggle * std::sin(12 * dy + wigglePhase), y,
               stemCentre.z() + leanZ * dy);
  };
  const double stemTop = stemCentre.y() - 0.26, stemBottom = stemCentre.y() + 0.26;
  sampleTube(
      out, kStem, -1, [&](double t) { return stemAt(stemTop + t * (stemBottom - stemTop)); },
      [&](double) { return stemRadius; }, stemBottom - stemTop, spacing);

  // Peppers: hanging on their stalks from the stem at different heights, mostly on the camera's
  // side of it (azimuth 0 = towards the camera), some behind; never touching each other.
  const int count = rng.integer(params.minPeppers, params.maxPeppers);
  for (int k = 0; k < count; ++k) {
    for (int attempt = 0; attempt < 40; ++attempt) {
      ScenePepper p;
      p.body = drawBodyShape(rng);
      const double attachY = rng.uniform(stemCentre.y() - 0.15, stemCentre.y() + 0.09);
      const bool behind = rng.uniform() < 0.2;
      const double azimuth =
          behind ? rng.uniform(0.62 * kPi, 1.38 * kPi) : rng.uniform(-0.55 * kPi, 0.55 * kPi);
      const Vec out2(std::sin(azimuth), 0, -std::cos(azimuth));  // from the stem outwards
      // Stalks 3-6 cm long, as on greenhouse sweet pepper.
      const double offset =
          stemRadius + p.body.radius * rng.uniform(0.55, 0.85) + rng.uniform(0.004, 0.018);
      const double drop = rng.uniform(0.006, 0.022);
      const Vec attachAxis = stemAt(attachY);
      // Hanging fruit lean away from the stem a little.
      const double tilt = rng.uniform(0.0, 0.35);
      const double tiltAxis = std::atan2(-out2.x(), out2.z()) + rng.uniform(-0.5, 0.5);
      const double topY = attachY + drop;
      const Vec centreGuess = attachAxis + offset * out2 + Vec(0, topY - attachY, 0);
      placeBody(p.body, centreGuess + Vec(0, 0.5 * p.body.height, 0), tilt, tiltAxis);
      // Shift so that the fruit's top is where the stalk's geometry wants it.
      const Vec top0 = p.body.world(0.0, 0.0);
      p.body.frame.origin += centreGuess - top0;
      const Vec centre = p.body.frame.origin;
      bool clear = true;
      for (const auto& q : scene.peppers) {
        const double gap = (centre - q.body.frame.origin).norm() -
                           (p.body.radius + q.body.radius) * 1.1 -
                           0.25 * (p.body.height + q.body.height) * 0.5;
        if (gap < 0.006)
          clear = false;
      }
      // In the view of a camera at the origin (about +-25 degrees across, +-19 up and down).
      if (std::abs(centre.x() / centre.z()) > 0.45 || std::abs(centre.y() / centre.z()) > 0.33)
        clear = false;
      if (!clear)
        continue;
      p.calyxRadius = 0.5 * rng.uniform(0.015, 0.03);
      p.stalkRadius = 0.5 * rng.uniform(0.007, 0.013);
      p.colour = drawColour(params.colour, rng, p.redFraction);
      const Vec up = p.body.frame.up;
      const Vec start = p.body.world(0.0, 0.0) + (p.body.dimpleDepth * 0.3 + 0.004) * up;
      const Vec attach = attachAxis + stemRadius * 0.6 * out2;
      const double chord = (attach - start).norm();
      p.stalk.ctrl[0] = start;
      p.stalk.ctrl[1] = start + 0.4 * chord * up;
      p.stalk.ctrl[2] = attach + 0.4 * chord * out2 + 0.2 * chord * Vec(0, -1, 0);
      p.stalk.ctrl[3] = attach;
      p.stalk.length = curveLength(p.stalk);
      scene.peppers.push_back(p);
      break;
    }
  }
  for (std::size_t k = 0; k < scene.peppers.size(); ++k) {
    const auto& p = scene.peppers[k];
    const int id = static_cast<int>(k);
    addCalyx(out, p.body, id, p.calyxRadius, spacing);
    addBody(out, p.body, kBody, id, spacing, p.calyxRadius);
    addStalk(out, p.stalk, id, p.stalkRadius, spacing);
  }

  // Leaves on the stem all around, and some hanging in front of a fruit or a stalk.
  const int stemLeaves = params.clutter == Clutter::None  ? 2
                         : params.clutter == Clutter::Low ? rng.integer(4, 7)
                                                          : rng.integer(7, 11);
  const double frontShare = params.clutter == Clutter::None  ? 0.0
                            : params.clutter == Clutter::Low ? 0.2
                                                             : 0.35;
  auto leafAt = [&](const Vec& base, double a, double b) {
    const Eigen::AngleAxisd spin(rng.uniform(0, 2 * kPi), Vec::UnitZ());
    const Eigen::AngleAxisd turn(rng.uniform(-0.9, 0.9), Vec::UnitY());
    const Eigen::Matrix3d R = (turn * spin).toRotationMatrix();
    const double bendS = rng.uniform(-6, 6), bendT = rng.uniform(-10, 10);
    addLeaf(out, base, a, b, R, bendS, bendT, spacing);
  };
  for (int l = 0; l < stemLeaves; ++l) {
    const double a = rng.uniform(0.04, 0.07), b = rng.uniform(0.02, 0.035);
    const double y = rng.uniform(stemTop + 0.03, stemBottom - 0.03);
    const double azimuth = rng.uniform(0, 2 * kPi);
    const Vec dir(std::sin(azimuth), 0, -std::cos(azimuth));
    leafAt(stemAt(y) + dir * (stemRadius + a * rng.uniform(0.7, 1.0)), a, b);
  }
  for (const auto& p : scene.peppers) {
    if (rng.uniform() >= frontShare)
      continue;
    const double a = rng.uniform(0.03, 0.05), b = rng.uniform(0.015, 0.03);
    // In front of the stalk (hiding it in part or whole) or of the fruit's upper half.
    const Vec target = rng.uniform() < 0.6
                           ? p.stalk.at(rng.uniform(0.1, 0.6))
                           : p.body.frame.origin + 0.3 * p.body.height * p.body.frame.up;
    const Vec toCamera = (-target).normalized();
    const Vec side = toCamera.cross(Vec(0, 1, 0)).normalized();
    leafAt(target + toCamera * rng.uniform(0.015, 0.04) + side * rng.uniform(-0.7, 0.7) * a, a, b);
  }
  scene.target = stemAt(stemCentre.y()) + Vec(0, 0, -0.05);
  return scene;
}

void colourCropScene(CropScene& scene, const SynthParams& params, Random& rng) {
  auto draw = [&](double h0, double dh, double s0, double s1, double v0, double v1) {
    return Hsv{h0 + rng.uniform(-dh, dh), rng.uniform(s0, s1), rng.uniform(v0, v1)};
  };
  std::array<Hsv, kPartCount> base;
  base[kCalyx] = draw(78, 14, 0.4, 0.7, 0.3, 0.55);
  base[kStalk] = draw(82, 14, 0.4, 0.7, 0.3, 0.55);
  base[kStem] = draw(90, 10, 0.45, 0.7, 0.3, 0.5);
  base[kLeaf] = draw(108, 10, 0.55, 0.8, 0.18, 0.38);
  base[kNeighbour] = base[kLeaf];
  // Per pepper: its own red and green, and for mixed ones a patch field and threshold.
  struct Body {
    Hsv red, green;
    PatchField field;
    double threshold = -1e9;
  };
  std::vector<Body> bodies(scene.peppers.size());
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    bodies[k].red = draw(356, 6, 0.75, 0.95, 0.55, 0.85);
    bodies[k].green = draw(95, 12, 0.55, 0.85, 0.35, 0.6);
    bodies[k].field = drawPatchField(rng);
    if (scene.peppers[k].colour != PepperColour::Mixed)
      continue;
    std::vector<double> values;
    for (const auto& s : scene.samples)
      if (s.part == kBody && s.instance == static_cast<int>(k))
        values.push_back(bodies[k].field(s.p));
    std::sort(values.begin(), values.end());
    const double q = std::clamp(1.0 - scene.peppers[k].redFraction, 0.0, 1.0);
    if (!values.empty())
      bodies[k].threshold =
          values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))];
  }
  const Lighting lighting = drawLighting(rng, params.trip == 2);
  for (auto& s : scene.samples) {
    Hsv c = base[s.part];
    if (s.part == kBody) {
      const auto& b = bodies[static_cast<std::size_t>(s.instance)];
      const auto colour = scene.peppers[static_cast<std::size_t>(s.instance)].colour;
      c = colour == PepperColour::Green ? b.green : b.red;
      if (colour == PepperColour::Mixed && b.field(s.p) < b.threshold)
        c = b.green;
    }
    s.rgb = shade(s, c, lighting, rng);
  }
}

}  // namespace

LabeledCloud generateSceneCloud(const SynthParams& params, CloudTruth* truth) {
  Random rng(params.seed * 0xbf58476d1ce4e5b9ull + 0x5ce4e);
  CropScene scene = buildCropScene(params, rng);
  colourCropScene(scene, params, rng);
  const auto views = scanViews(scene.target, rng);
  const auto seen = visibility(scene.samples, views);
  Fused fused = fuse(scene.samples, seen, rng);
  if (truth) {
    *truth = CloudTruth{};
    for (std::size_t k = 0; k < scene.peppers.size(); ++k) {
      const auto& sp = scene.peppers[k];
      PepperTruth p;
      p.id = static_cast<int>(k) + 1;
      p.colour = colourName(sp.colour);
      p.fruitCentre = sp.body.frame.origin.cast<float>();
      p.fruitUp = sp.body.frame.up.cast<float>();
      p.fruitRadius = static_cast<float>(sp.body.radius);
      for (int i = 0; i <= 50; ++i)
        p.centreline.push_back(sp.stalk.at(i / 50.0).cast<float>());
      p.stalkRadius = static_cast<float>(sp.stalkRadius * 1.15);
      p.peduncleVisible = stalkVisibleShare(fused, static_cast<int>(k), p.centreline);
      p.fruitVisible = bodySeenShare(scene.samples, seen, static_cast<int>(k));
      truth->peppers.push_back(std::move(p));
    }
    placeTruthCuts(*truth, kDefaultCutDistance);
  }
  return std::move(fused.cloud);
}

LabeledCloud generateCloud(const SynthParams& params, CloudTruth* truth) {
  return params.isScene() ? generateSceneCloud(params, truth)
                          : generatePepperCloud(params, nullptr, truth);
}

}  // namespace peduncle::core
