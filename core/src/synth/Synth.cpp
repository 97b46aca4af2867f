#include "peduncle/core/synth/Synth.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "peduncle/core/base/Random.h"
#include "synth/SynthGeometry.h"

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
// One pepper

namespace {

using namespace synth;

struct Scene {
  std::vector<Sample> samples;
  SynthTruth truth;
  BodyShape body;
};

Scene buildScene(const SynthParams& params, Random& rng) {
  Scene scene;
  auto& out = scene.samples;
  const double spacing = 0.0011;  // dense enough for the visibility test at 0.3-0.6 m
  // The fruit: 6-10 cm tall, 6-9 cm wide, 0.3-0.55 m ahead, tilted up to ~30 degrees.
  BodyShape& body = scene.body;
  body = drawBodyShape(rng);
  const Vec centre(rng.uniform(-0.03, 0.03), rng.uniform(-0.02, 0.03), rng.uniform(0.32, 0.52));
  const double tiltAngle = rng.uniform(0.0, 0.52);
  const double tiltAxis = rng.uniform(0, 2 * kPi);
  placeBody(body, centre, tiltAngle, tiltAxis);

  // Calyx: a sepal-edged cap 1.5-3 cm across in the dimple.
  const double calyxRadius = 0.5 * rng.uniform(0.015, 0.03);
  const Vec top = body.world(0.0, 0.0);
  const Vec up = body.frame.up;
  addCalyx(out, body, 0, calyxRadius, spacing);
  addBody(out, body, kBody, 0, spacing, calyxRadius);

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
      out, kStem, -1, stemAxis, [&](double) { return stemRadius; }, 0.26, spacing);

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
  Stalk stalk;
  stalk.ctrl[0] = start;
  if (flat) {
    const Vec along = (towardsStem - towardsStem.dot(up) * up).normalized();
    stalk.ctrl[1] = start + 0.35 * stalkLength * along + 0.002 * up;
    stalk.ctrl[2] = start + 0.7 * stalkLength * along + 0.004 * up;
  } else {
    stalk.ctrl[1] = start + 0.45 * stalkLength * up;
    stalk.ctrl[2] = attach - 0.4 * stalkLength * towardsStem + 0.2 * stalkLength * up;
  }
  stalk.ctrl[3] = attach;
  stalk.length = curveLength(stalk);
  addStalk(out, stalk, 0, stalkRadius, spacing);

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
    addLeaf(out, base, a, b, R, bendS, bendT, spacing);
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
    addBody(out, n, kNeighbour, -1, spacing, 0.0);
  }

  auto& truth = scene.truth;
  truth.fruitCentre = centre.cast<float>();
  truth.up = up.cast<float>();
  truth.calyxCentre = top.cast<float>();
  truth.calyxRadius = static_cast<float>(calyxRadius);
  for (int i = 0; i <= 50; ++i)
    truth.stalk.push_back(stalk.at(i / 50.0).cast<float>());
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
  const PatchField field = drawPatchField(rng);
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
  const Lighting lighting = drawLighting(rng, params.trip == 2);
  for (auto& s : scene.samples) {
    Hsv c = base[s.part];
    if (s.part == kBody && params.colour == PepperColour::Mixed && field(s.p) < threshold)
      c = green;
    s.rgb = shade(s, c, lighting, rng);
  }
}

}  // namespace

CloudTruth cutTruthOf(const SynthTruth& t, const std::string& colour, float peduncleVisible,
                      float fruitVisible) {
  CloudTruth truth;
  PepperTruth p;
  p.id = 1;
  p.colour = colour;
  p.fruitCentre = t.fruitCentre;
  p.fruitUp = t.up;
  p.fruitRadius = 0.5f * t.fruitWidth;
  p.centreline = t.stalk;
  p.stalkRadius = t.stalkRadius;
  p.peduncleVisible = peduncleVisible;
  p.fruitVisible = fruitVisible;
  truth.peppers.push_back(std::move(p));
  placeTruthCuts(truth, kDefaultCutDistance);
  return truth;
}

LabeledCloud generatePepperCloud(const SynthParams& params, SynthTruth* truth,
                                 CloudTruth* cutTruth) {
  Random rng(params.seed * 0x9e3779b97f4a7c15ull + 0x5eed);
  Scene scene = buildScene(params, rng);
  colourScene(scene, params, rng);
  const auto views = scanViews(scene.body.frame.origin, rng);
  const auto seen = visibility(scene.samples, views);
  Fused fused = fuse(scene.samples, seen, rng);
  if (truth)
    *truth = scene.truth;
  if (cutTruth)
    *cutTruth = cutTruthOf(scene.truth, colourName(params.colour),
                           stalkVisibleShare(fused, 0, scene.truth.stalk),
                           bodySeenShare(scene.samples, seen, 0));
  return std::move(fused.cloud);
}

}  // namespace peduncle::core
