#pragma once

// Ground truth of the cut: per pepper of a cloud, where its fruit is, where its peduncle runs and
// where it should be cut. One JSON file beside the cloud (`NAME.truth.json`, see
// datasets/README.md), written by the generator for synthetic clouds and by the app's
// "annotate cut" tool for real captures.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"

namespace peduncle::core {

/// The stalk's cut at `cutDistance` along the stalk from the fruit top, 15 mm unless a manifest
/// or the command line says otherwise.
constexpr double kDefaultCutDistance = 0.015;

struct PepperTruth {
  int id = 0;                  ///< 1-based within the cloud
  std::string colour = "red";  ///< red, green or mixed
  Eigen::Vector3f fruitCentre = Eigen::Vector3f::Zero();
  Eigen::Vector3f fruitUp = Eigen::Vector3f(0, -1, 0);  ///< the fruit's axis, towards the stalk
  float fruitRadius = 0;                                ///< half the fruit's width
  /// The peduncle's centreline from the fruit top to the main stem (at least 2 points when the
  /// truth has a stalk; empty when only the cut is known, e.g. annotated by hand).
  std::vector<Eigen::Vector3f> centreline;
  float stalkRadius = 0;
  Eigen::Vector3f cutPoint = Eigen::Vector3f::Zero();
  Eigen::Vector3f cutAxis = Eigen::Vector3f::Zero();  ///< unit, along the stalk away from the fruit
  /// Share of the stalk's length that has points in the cloud (0 = fully hidden), and of the
  /// fruit's surface samples that a view saw; -1 when unknown (hand annotation).
  float peduncleVisible = -1;
  float fruitVisible = -1;
};

struct CloudTruth {
  int version = 1;
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);  ///< against gravity, in the cloud's frame
  double cutDistance = kDefaultCutDistance;
  std::vector<PepperTruth> peppers;
};

/// "DIR/NAME.truth.json" for "DIR/NAME.EXT".
std::string truthPathFor(const std::string& cloudPath);

/// Length of a polyline.
double polylineLength(const std::vector<Eigen::Vector3f>& line);
/// The polyline's point nearest `p`: its distance from `p`, its arc length from the first
/// point, and the unit tangent of its segment (zero for a line of no length).
void nearestOnLine(const std::vector<Eigen::Vector3f>& line, const Eigen::Vector3f& p,
                   double& distance, double& along, Eigen::Vector3f& tangent);
/// The point `distance` along the polyline from its first point (clamped to its ends) and the
/// unit tangent there.
void pointAlong(const std::vector<Eigen::Vector3f>& line, double distance, Eigen::Vector3f& point,
                Eigen::Vector3f& tangent);
/// Recomputes every pepper's cut point and axis from its centreline at `cutDistance`.
void placeTruthCuts(CloudTruth& truth, double cutDistance);

Result<CloudTruth> readTruth(const std::string& path);
/// Writes atomically.
Status writeTruth(const std::string& path, const CloudTruth& truth);

}  // namespace peduncle::core
