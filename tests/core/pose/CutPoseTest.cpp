// Guards the cut-pose estimator against wrong geometry (cut point off the stalk, axis across
// it, the wrong fruit's stalk) and wrong statuses (a guess where nothing was seen, a crash on
// degenerate input), on clouds whose stalk, fruit and occluder are placed exactly.

#include <gtest/gtest.h>

#include <cmath>

#include "peduncle/core/pose/CutEvaluation.h"
#include "peduncle/core/pose/CutPose.h"

namespace peduncle {
namespace {

using Vec3 = Eigen::Vector3f;
constexpr float kPi = 3.14159265f;

/// A hand-made scene: the camera at the origin looking along +z, gravity along +y. Surfaces are
/// sampled every 2.5 mm on the side facing the camera, as a fused scan would see them.
struct Scene {
  std::vector<Vec3> points;
  std::vector<uint8_t> pepper;
  std::vector<float> scores;
  void add(const Vec3& p, bool isPepper, float score) {
    points.push_back(p);
    pepper.push_back(isPepper ? 1 : 0);
    scores.push_back(score);
  }
  /// The front half of a sphere.
  void fruit(const Vec3& centre, float r) {
    for (float t = 0.05f; t < kPi; t += 0.0025f / r)
      for (float f = 0; f < 2 * kPi; f += 0.0025f / (r * std::sin(t))) {
        const Vec3 n(std::sin(t) * std::cos(f), -std::cos(t), std::sin(t) * std::sin(f));
        if (n.dot(-centre.normalized()) > -0.1f)
          add(centre + r * n, true, -1.0f);
      }
  }
  /// A tube of radius r along `line`, its camera-facing side, scored as peduncle.
  void stalk(const std::vector<Vec3>& line, float r, float score = 1.0f) {
    for (std::size_t i = 1; i < line.size(); ++i) {
      const Vec3 d = (line[i] - line[i - 1]).normalized();
      const Vec3 a = d.unitOrthogonal(), b = d.cross(a);
      const float len = (line[i] - line[i - 1]).norm();
      for (float s = 0; s < len; s += 0.0025f)
        for (float f = 0; f < 2 * kPi; f += 0.0025f / r) {
          const Vec3 n = std::cos(f) * a + std::sin(f) * b;
          const Vec3 p = line[i - 1] + s * d + r * n;
          if (n.dot(-p.normalized()) > 0.1f)
            add(p, false, score);
        }
    }
  }
  /// A flat square of other-plant points facing the camera.
  void leaf(const Vec3& centre, float half) {
    for (float x = -half; x <= half; x += 0.0025f)
      for (float y = -half; y <= half; y += 0.0025f)
        add(centre + Vec3(x, y, 0), false, -1.0f);
  }
  core::CutPoseInput input() const {
    core::CutPoseInput in;
    in.positions = &points;
    in.isPepper = pepper;
    in.peduncleScores = scores;
    return in;
  }
};

/// A polyline from `start` along `dir` for `length`, bending by `bend` radians towards +x over
/// its length.
std::vector<Vec3> stalkLine(const Vec3& start, float length, float bend) {
  std::vector<Vec3> line{start};
  Vec3 p = start;
  const int steps = 40;
  for (int i = 1; i <= steps; ++i) {
    const float a = bend * static_cast<float>(i) / steps;
    p += (length / steps) * Vec3(std::sin(a), -std::cos(a), 0);
    line.push_back(p);
  }
  return line;
}

core::CloudTruth truthOf(const Vec3& fruitCentre, float fruitRadius, const std::vector<Vec3>& line,
                         float stalkRadius) {
  core::CloudTruth t;
  core::PepperTruth p;
  p.id = 1;
  p.fruitCentre = fruitCentre;
  p.fruitRadius = fruitRadius;
  p.centreline = line;
  p.stalkRadius = stalkRadius;
  p.peduncleVisible = 1;
  t.peppers.push_back(p);
  core::placeTruthCuts(t, core::kDefaultCutDistance);
  return t;
}

core::CutPoseParams params() {
  core::CutPoseParams p;
  p.threshold = 0;
  return p;
}

TEST(CutPose, StraightStalkIsCutOnItsCentrelineAlongItsAxis) {
  Scene s;
  const Vec3 centre(0.0f, 0.02f, 0.45f);
  const float r = 0.035f;
  s.fruit(centre, r);
  const auto line = stalkLine(centre + Vec3(0, -r - 0.002f, 0), 0.045f, 0.0f);
  s.stalk(line, 0.004f);
  const auto poses = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].status, core::CutStatus::Ok) << poses[0].reason;
  EXPECT_GT(poses[0].axis.dot(Vec3(0, -1, 0)), std::cos(8.0f * kPi / 180));  // along the stalk
  EXPECT_NEAR(poses[0].axis.norm(), 1.0f, 1e-5f);
  EXPECT_NEAR(poses[0].approach.norm(), 1.0f, 1e-5f);
  EXPECT_LT(std::abs(poses[0].approach.dot(poses[0].axis)), 1e-4f);
  EXPECT_GT(poses[0].approach.z(), 0.9f);  // from the sensor's side, towards the plant
  EXPECT_NEAR((poses[0].fruitCentre - centre).norm(), 0.0f, 0.006f);
  const auto results = core::evaluateCuts(poses, truthOf(centre, r, line, 0.004f));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].success) << results[0].distanceMm << " mm, " << results[0].axisErrorDegrees
                                  << " deg";
  // On the centreline, not on the visible surface 4 mm in front of it.
  EXPECT_LT(results[0].distanceMm, 2.0);
  EXPECT_NEAR(results[0].alongMm, 15.0, 6.0);
  EXPECT_GT(poses[0].confidence, 0.5f);
}

TEST(CutPose, BentStalkGetsTheAxisOfItsFirstCentimetres) {
  Scene s;
  const Vec3 centre(0.01f, 0.02f, 0.45f);
  const float r = 0.03f;
  s.fruit(centre, r);
  // Bends by 70 degrees over 5 cm: at 15 mm the tangent is 21 degrees from vertical.
  const auto line = stalkLine(centre + Vec3(0, -r - 0.002f, 0), 0.05f, 70.0f * kPi / 180);
  s.stalk(line, 0.004f);
  const auto poses = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  ASSERT_EQ(poses[0].status, core::CutStatus::Ok) << poses[0].reason;
  const auto results = core::evaluateCuts(poses, truthOf(centre, r, line, 0.004f));
  EXPECT_TRUE(results[0].success);
  EXPECT_LT(results[0].axisErrorDegrees, 10.0);
  // Vertical would be 21 degrees off: the axis follows the bend.
  EXPECT_GT(poses[0].axis.x(), std::sin(8.0f * kPi / 180));
}

TEST(CutPose, TwoPeppersSideBySideEachGetTheirOwnStalk) {
  Scene s;
  const Vec3 left(-0.045f, 0.03f, 0.45f), right(0.045f, 0.0f, 0.47f);
  s.fruit(left, 0.035f);
  s.fruit(right, 0.035f);
  const auto lineL = stalkLine(left + Vec3(0, -0.037f, 0), 0.04f, 0.3f);
  const auto lineR = stalkLine(right + Vec3(0, -0.037f, 0), 0.04f, -0.3f);
  s.stalk(lineL, 0.004f);
  s.stalk(lineR, 0.004f);
  const auto poses = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(poses.size(), 2u);
  // Highest fruit first: the right one sits higher (smaller y).
  EXPECT_NEAR((poses[0].fruitCentre - right).norm(), 0.0f, 0.008f);
  EXPECT_NEAR((poses[1].fruitCentre - left).norm(), 0.0f, 0.008f);
  core::CloudTruth truth = truthOf(right, 0.035f, lineR, 0.004f);
  truth.peppers.push_back(truthOf(left, 0.035f, lineL, 0.004f).peppers[0]);
  truth.peppers[1].id = 2;
  const auto results = core::evaluateCuts(poses, truth);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].poseId, 1);
  EXPECT_EQ(results[1].poseId, 2);
  EXPECT_TRUE(results[0].success);
  EXPECT_TRUE(results[1].success);
  for (const auto& p : poses)
    for (uint32_t i : p.peduncleIndices) {
      const Vec3 own = p.id == 1 ? right : left;
      const Vec3 other = p.id == 1 ? left : right;
      EXPECT_LT((s.points[i] - own).norm(), (s.points[i] - other).norm());
    }
}

TEST(CutPose, FruitSeenInTwoPiecesIsOnePepper) {
  // A horizontal band of the fruit hidden (a leaf across it, 14 mm high): two clusters of fruit
  // points, one pepper with one stalk.
  Scene whole;
  const Vec3 centre(0.0f, 0.02f, 0.45f);
  const float r = 0.035f;
  whole.fruit(centre, r);
  Scene s;
  for (std::size_t i = 0; i < whole.points.size(); ++i)
    if (std::abs(whole.points[i].y() - (centre.y() + 0.006f)) > 0.007f)
      s.add(whole.points[i], true, -1.0f);
  const auto line = stalkLine(centre + Vec3(0, -r - 0.002f, 0), 0.045f, 0.0f);
  s.stalk(line, 0.004f);
  auto separate = params();
  separate.fruitMerge = 0;
  EXPECT_EQ(core::estimateCutPoses(s.input(), separate).size(), 2u);  // two pieces indeed
  const auto poses = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].status, core::CutStatus::Ok) << poses[0].reason;
  EXPECT_NEAR((poses[0].fruitCentre - centre).norm(), 0.0f, 0.008f);
  const auto results = core::evaluateCuts(poses, truthOf(centre, r, line, 0.004f));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].success) << results[0].distanceMm << " mm, "
                                  << results[0].axisErrorDegrees;
}

TEST(CutPose, StalkIsTheGroupNearestTheFruitNotTheBiggestBeyondAGap) {
  // The stalk's first 22 mm detected, then 10 mm missed, then a bigger, thicker piece (where it
  // meets the stem): the cut belongs on the first piece, 15 mm from the fruit.
  Scene s;
  const Vec3 centre(0.0f, 0.02f, 0.45f);
  const float r = 0.035f;
  s.fruit(centre, r);
  const Vec3 top = centre + Vec3(0, -r - 0.002f, 0);
  const auto line = stalkLine(top, 0.07f, 0.0f);
  s.stalk(stalkLine(top, 0.022f, 0.0f), 0.004f);
  s.stalk(stalkLine(top + Vec3(0, -0.032f, 0), 0.038f, 0.0f), 0.007f);
  auto biggest = params();
  biggest.nearestShare = 1.0;  // only the biggest group qualifies
  const auto far = core::estimateCutPoses(s.input(), biggest);
  ASSERT_EQ(far.size(), 1u);
  // Ranked by size alone, the thick far piece comes first and the near one looks like a rival
  // stalk: no cut.
  EXPECT_EQ(far[0].status, core::CutStatus::Ambiguous) << far[0].reason;
  const auto poses = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].status, core::CutStatus::Ok) << poses[0].reason;
  const auto results = core::evaluateCuts(poses, truthOf(centre, r, line, 0.004f));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].success) << results[0].distanceMm << " mm, "
                                  << results[0].axisErrorDegrees;
  EXPECT_NEAR(results[0].alongMm, 15.0, 4.0);
}

TEST(CutPose, TheStemBesideTheFruitIsNotItsStalk) {
  // A vertical main stem passing 4.5 cm to the side of the fruit's centre, detected as peduncle
  // along its whole length (stem and stalk look alike to the detector), and the fruit's own
  // stalk not seen: the nearest detections above the fruit begin beside it, not on its top.
  Scene s;
  const Vec3 centre(0.0f, 0.02f, 0.45f);
  const float r = 0.035f;
  s.fruit(centre, r);
  const Vec3 stemBottom = centre + Vec3(0.045f, 0.03f, 0.0f);
  s.stalk(stalkLine(stemBottom, 0.12f, 0.0f), 0.006f);
  auto unchecked = params();
  unchecked.sideStart = 0;
  const auto guessed = core::estimateCutPoses(s.input(), unchecked);
  ASSERT_EQ(guessed.size(), 1u);
  EXPECT_EQ(guessed[0].status, core::CutStatus::Ok) << "the scene no longer tests the rule";
  const auto poses = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].status, core::CutStatus::NoPeduncle) << poses[0].reason;
  EXPECT_NE(poses[0].reason.find("to the side of the fruit's top"), std::string::npos)
      << poses[0].reason;
  EXPECT_TRUE(poses[0].peduncleIndices.empty());

  // With its stalk in view (from the top, bending towards the stem), the stalk is cut.
  const Vec3 top = centre + Vec3(0, -r - 0.002f, 0);
  const auto line = stalkLine(top, 0.045f, 0.6f);
  s.stalk(line, 0.004f);
  const auto withStalk = core::estimateCutPoses(s.input(), params());
  ASSERT_EQ(withStalk.size(), 1u);
  EXPECT_EQ(withStalk[0].status, core::CutStatus::Ok) << withStalk[0].reason;
  const auto results = core::evaluateCuts(withStalk, truthOf(centre, r, line, 0.004f));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].success) << results[0].distanceMm << " mm, "
                                  << results[0].axisErrorDegrees;
}

TEST(CutPose, NoDetectionsInViewIsNoPeduncleAndHiddenIsOccluded) {
  Scene open;
  const Vec3 centre(0.0f, 0.02f, 0.45f);
  open.fruit(centre, 0.035f);
  auto poses = core::estimateCutPoses(open.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].status, core::CutStatus::NoPeduncle);
  EXPECT_NE(poses[0].reason.find("no peduncle"), std::string::npos);
  EXPECT_EQ(poses[0].support, 0u);

  Scene hidden = open;
  // A leaf 8 cm in front of the space above the fruit.
  hidden.leaf(Vec3(0.0f, -0.035f, 0.37f), 0.03f);
  poses = core::estimateCutPoses(hidden.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].status, core::CutStatus::Occluded) << poses[0].reason;
}

TEST(CutPose, DegenerateInputsGiveNoPeppersWithoutFailing) {
  core::CutPoseInput empty;
  EXPECT_TRUE(core::estimateCutPoses(empty, params()).empty());
  std::vector<Vec3> one{Vec3(0, 0, 0.5f)};
  core::CutPoseInput single;
  single.positions = &one;
  single.isPepper = {1};
  single.peduncleScores = {1.0f};
  EXPECT_TRUE(core::estimateCutPoses(single, params()).empty());
  // Scores only, no fruit: nothing to cut.
  Scene s;
  s.stalk(stalkLine(Vec3(0, 0, 0.45f), 0.04f, 0), 0.004f);
  auto in = s.input();
  EXPECT_TRUE(core::estimateCutPoses(in, params()).empty());
  // NaN scores are not detections.
  Scene n;
  n.fruit(Vec3(0, 0.02f, 0.45f), 0.035f);
  n.stalk(stalkLine(Vec3(0, -0.017f, 0.45f), 0.04f, 0), 0.004f, std::nanf(""));
  const auto poses = core::estimateCutPoses(n.input(), params());
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NE(poses[0].status, core::CutStatus::Ok);
}

TEST(CutPose, SensorUpFollowsTheSensorsOrientation) {
  core::SensorPose pose;
  EXPECT_TRUE(core::sensorUp(pose).isApprox(Vec3(0, -1, 0)));
  // A camera rolled by 90 degrees about its optical axis: its -y is the cloud's +x.
  pose.orientation = Eigen::Quaternionf(Eigen::AngleAxisf(kPi / 2, Vec3::UnitZ()));
  EXPECT_TRUE(core::sensorUp(pose).isApprox(Vec3(1, 0, 0), 1e-5f));
}

TEST(CutEvaluation, SuccessNeedsDistanceAlongAndAxis) {
  const Vec3 centre(0, 0.02f, 0.45f);
  const auto line = stalkLine(centre + Vec3(0, -0.037f, 0), 0.04f, 0.0f);
  const auto truth = truthOf(centre, 0.035f, line, 0.004f);
  core::PepperPose p;
  p.id = 1;
  p.status = core::CutStatus::Ok;
  p.fruitCentre = centre;
  p.cutPoint = truth.peppers[0].cutPoint;
  p.axis = Vec3(0, -1, 0);
  auto r = core::evaluateCuts({p}, truth);
  EXPECT_TRUE(r[0].success);
  EXPECT_NEAR(r[0].distanceMm, 0.0, 1e-3);
  EXPECT_NEAR(r[0].alongMm, 15.0, 1e-3);
  EXPECT_NEAR(r[0].axisErrorDegrees, 0.0, 1e-2);
  // 4 mm radius + 4 mm margin: 7.5 mm off passes, 8.5 mm fails.
  p.cutPoint = truth.peppers[0].cutPoint + Vec3(0.0075f, 0, 0);
  EXPECT_TRUE(core::evaluateCuts({p}, truth)[0].success);
  p.cutPoint = truth.peppers[0].cutPoint + Vec3(0.0085f, 0, 0);
  EXPECT_FALSE(core::evaluateCuts({p}, truth)[0].success);
  // 25 degrees off axis fails; the axis' sign does not matter.
  p.cutPoint = truth.peppers[0].cutPoint;
  p.axis = Vec3(std::sin(25 * kPi / 180), -std::cos(25 * kPi / 180), 0);
  EXPECT_FALSE(core::evaluateCuts({p}, truth)[0].success);
  p.axis = Vec3(0, 1, 0);
  EXPECT_TRUE(core::evaluateCuts({p}, truth)[0].success);
  // Below the fruit top (before the stalk starts) is not between fruit and stem.
  p.cutPoint = line.front() + Vec3(0, 0.003f, 0);
  EXPECT_FALSE(core::evaluateCuts({p}, truth)[0].success);
  // A pose that is not ok is never a success, and an unmatched fruit has no pose.
  p.cutPoint = truth.peppers[0].cutPoint;
  p.status = core::CutStatus::Occluded;
  EXPECT_FALSE(core::evaluateCuts({p}, truth)[0].success);
  p.fruitCentre = centre + Vec3(0.2f, 0, 0);
  EXPECT_EQ(core::evaluateCuts({p}, truth)[0].poseId, 0);
}

TEST(CutEvaluation, SummaryCountsOnlyVisibleEnoughPeduncles) {
  std::vector<core::PepperCutResult> r(4);
  r[0].counted = true;
  r[0].poseId = 1;
  r[0].success = true;
  r[0].distanceMm = 2;
  r[0].axisErrorDegrees = 4;
  r[1].counted = true;
  r[1].poseId = 2;
  r[1].distanceMm = 10;
  r[1].axisErrorDegrees = 30;
  r[2].occlusion = "hidden";
  r[2].poseId = 3;
  r[2].status = core::CutStatus::Ok;
  r[3].occlusion = "hidden";
  r[3].status = core::CutStatus::Occluded;
  const auto s = core::summariseCuts(r);
  EXPECT_EQ(s.peppers, 4u);
  EXPECT_EQ(s.counted, 2u);
  EXPECT_EQ(s.succeeded, 1u);
  EXPECT_DOUBLE_EQ(s.successRate, 0.5);
  EXPECT_DOUBLE_EQ(s.medianDistanceMm, 6.0);
  EXPECT_DOUBLE_EQ(s.medianAxisDegrees, 17.0);
  EXPECT_EQ(s.hidden, 2u);
  EXPECT_EQ(s.hiddenGuessed, 1u);
  EXPECT_EQ(core::occlusionClass(0.0f), "hidden");
  EXPECT_EQ(core::occlusionClass(0.3f), "partly");
  EXPECT_EQ(core::occlusionClass(0.5f), "visible");
}

}  // namespace
}  // namespace peduncle
