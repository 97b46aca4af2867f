#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// What the one-click tools take as "the clicked colour": hue, which shading barely changes
/// (a pepper's lit and shadowed sides differ by 100 in RGB but a few degrees in hue).
struct ClickColour {
  float hueTolerance = 10.0f;  ///< degrees from the hue around the click
  /// Below this saturation hue means little: a grey click compares RGB distance instead, and a
  /// grey point is not taken by a saturated click.
  float minSaturation = 0.15f;
  float rgbDistance = 70.0f;  ///< RGB distance (0..441) for a grey click
};

/// One-click fruit: what a click on a pepper labels.
struct FruitPickParams {
  float searchRadius = 0.08f;  ///< metres around the click the fruit is fitted in
  ClickColour colour;
  float reach = 1.3f;         ///< points up to this many fitted radii from the centre
  float topCut = 1.3f;        ///< ...and at most this many radii above it
  float linkRadius = 0.010f;  ///< metres between neighbours of the labelled surface
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);  ///< against gravity (the sensor's -y)
};

struct FruitPick {
  bool found = false;  ///< a sphere explained the clicked surface
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float radius = 0;
  std::vector<uint32_t> points;  ///< sorted
};

/// Fits the fruit body under `seed` (RANSAC sphere, core fitFruitSphere, on the points near
/// the click of the clicked hue) and returns its visible surface: the points of that hue
/// within `reach` radii of the centre, connected to the click through neighbours `linkRadius`
/// apart (a leaf across the fruit narrower than that does not cut it in two). Points labelled
/// peduncle stop the growth unless the click is on one (the user says that label is wrong);
/// unlabelled, pepper and other-plant points may be taken (an accepted proposal puts other
/// plant on fruit). Not found: empty.
FruitPick pickFruit(const LabeledCloud& cloud, uint32_t seed, const FruitPickParams& params = {});

/// One-click peduncle: a click on the stalk grows along it.
struct StalkPickParams {
  float neighbourRadius = 0.005f;  ///< metres between consecutive stalk points
  ClickColour colour;
  float maxLength = 0.08f;  ///< metres from the click at most
  /// The main stem: a cylinder within `stemTilt` radians of `up`, of radius `stemRadius`
  /// (metres), whose surface reaches at least `stemLength` along its axis in the grown points
  /// (longer than any stalk: the generator's are 2-6 cm). Found, its surface stops the growth.
  /// `stemLength` 0: no stem test, the colour alone.
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);
  float stemTilt = 0.35f;
  std::array<float, 2> stemRadius{0.004f, 0.014f};
  float stemLength = 0.05f;
  float junctionStep = 0.005f;  ///< stem points this near the stalk are taken with it
};

/// Grows from `seed` through neighbours of the clicked hue, up to `maxLength` from the click,
/// and stops at the main stem: where the points of twice the hue tolerance around the click
/// hold a near-vertical cylinder longer than a stalk (the line with the most points within a
/// stem's radius, RANSAC, then a least-squares cylinder), the points on or inside its surface
/// are a barrier and the growth is run again from the seed without them; the barrier's points
/// within `junctionStep` of the stalk are then taken with it, not grown from (the stalk's end
/// lies on the stem). A click on the stem's surface frees the surface within 6 mm of it and
/// holds the points within 8 mm of the surface too. Points labelled pepper stop the growth
/// unless the click is on one, so once the fruit is labelled a click on the stalk takes the
/// stalk and the calyx down to the fruit. Returns the points, sorted; the seed alone when no
/// neighbour matches; empty for a seed out of range.
std::vector<uint32_t> pickStalk(const LabeledCloud& cloud, uint32_t seed,
                                const StalkPickParams& params = {});

/// The one-click tools run on a proposal (per point, 0 none; only unlabelled points take one):
/// each proposed fruit, a cluster of proposed pepper (proposalCluster) of at least
/// `minFruitPoints`, becomes what a click on its middle labels (pickFruit), and the proposed
/// peduncle above it what a click on its point nearest the fruit's top labels (pickStalk with
/// that fruit labelled). A click is taken only where the model agrees: at least half of what it
/// labels was proposed (or painted) that class, so a neighbouring fruit the model calls other
/// plant in part does not become pepper. When a fruit is taken, the proposed pepper and
/// peduncle that no click took are proposed other plant, so accepting the proposal gives what
/// the clicks would, but for proposed pepper within a taken fruit's reach (`reach` fitted radii
/// of its centre): the second colour of a fruit of two, which the click's hue leaves out. When
/// no fruit is taken, or the proposal is not of the cloud's size, the proposal stays as it was.
/// Returns the fruits taken.
int refineProposal(const LabeledCloud& cloud, std::vector<uint32_t>& proposal,
                   std::size_t minFruitPoints = 200);

/// Fruits found by their shape, with no label and no model: what the first cloud of a session
/// is proposed before anything is labelled.
struct FruitFindParams {
  float normalRadius = 0.010f;                  ///< metres of the surface normals' fits
  std::array<float, 2> radius{0.025f, 0.060f};  ///< a fruit's radius (fitFruitSphere's)
  float radiusStep = 0.005f;                    ///< between the radii each point votes for
  float voteCell = 0.010f;                      ///< metres of a cell of the centre votes
  int minVotes = 150;  ///< votes a centre needs (a cell and its 26 neighbours)
  /// ...and per point within its radius and a cell of it, at least (a plane at that distance
  /// has several times more points there than votes for the centre).
  float minVoteDensity = 0.5f;
  std::size_t minPoints = 150;  ///< a found fruit's points at least
  float centreShift = 0.025f;   ///< metres the click's fitted centre may lie from the voted one
  /// Of a found fruit's points, the share whose normal points at its centre (within this many
  /// radii: `normalAgreement`) at least. A leaf of the fruit's colour the click ran into has
  /// its own normals.
  float normalAgreement = 0.4f;
  float minConsistent = 0.5f;
  /// Votes for its centre per point of the fruit, at least: a sphere's points all vote for its
  /// centre (about one each), a bent leaf's or a stem's spread theirs.
  float minVoteShare = 0.75f;
  FruitPickParams pick;
};
/// Finds fruits by their shape: every point votes for the centres a sphere through it would
/// have (along its surface normal, both ways, one vote per radius step: a Hough transform),
/// and each centre with enough votes, strongest first, is "clicked": pickFruit at one of its
/// voters. A click is a fruit when its fitted sphere is near the voted centre, of a fruit's
/// radius, with votes for about as many points as it labels and with most of its points'
/// normals pointing at its centre; centres near one tried, or on a found fruit, are not tried
/// again (40 tries at most). Returns the fruits found, each with what the click labels and the
/// sphere fitted again to its points that point at the centre (the click's own fit when that
/// fit fails). A cloud of more than a million points, or parameters that allow no vote (a
/// radius step or cell of no size, an empty radius range, more than 8 radius steps), find
/// nothing.
std::vector<FruitPick> findFruits(const LabeledCloud& cloud, const FruitFindParams& params = {});
/// A proposal with no model (per point, as refineProposal's): the fruits findFruits finds
/// pepper, the stalk above each what a click labels on the unlabelled point outside the fruits
/// nearest the fruit's top, within half a radius of it (pickStalk, the fruits labelled), every
/// other unlabelled point other plant. Returns the fruits found; none: the proposal is all
/// zero.
int proposeByShape(const LabeledCloud& cloud, std::vector<uint32_t>& proposal,
                   const FruitFindParams& params = {});
/// Accept one cluster of a proposal: the points proposed the same class as `seed` that a chain
/// of such points links to it, with steps no longer than `tolerance` metres (0: three times
/// the median spacing of those points, measured on a sample). Sorted; empty when `seed` has no
/// proposal (`proposal[seed]` is 0).
std::vector<uint32_t> proposalCluster(const std::vector<Eigen::Vector3f>& positions,
                                      const std::vector<uint32_t>& proposal, uint32_t seed,
                                      float tolerance = 0.0f);

}  // namespace peduncle::core
