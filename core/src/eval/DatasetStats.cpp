#include "peduncle/core/eval/DatasetStats.h"

#include <algorithm>

#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/ColourFeatures.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

double histogramIntersection(const HueHistogram& a, const HueHistogram& b) {
  double s = 0;
  for (int i = 0; i < kHueBins; ++i)
    s += std::min(a[i], b[i]);
  return s;
}

Result<DatasetStats> datasetStatistics(const Dataset& dataset, Progress* progress) {
  DatasetStats st;
  std::map<std::string, HueHistogram> counts;
  std::size_t total = 0, peduncle = 0;
  st.minPoints = 1e18;
  for (std::size_t k = 0; k < dataset.clouds.size(); ++k) {
    const auto& c = dataset.clouds[k];
    auto loaded = readCloud(c.resolvedPath);
    if (!loaded.ok())
      return loaded.error();
    const auto& cloud = loaded.value().cloud;
    const double n = double(cloud.size());
    st.minPoints = std::min(st.minPoints, n);
    st.maxPoints = std::max(st.maxPoints, n);
    total += cloud.size();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const uint32_t l = cloud.labels()[i];
      if (l == kPeduncle)
        ++peduncle;
      if (l == kUnlabelled || !LabelSchema::instance().contains(l))
        continue;
      const float h = rgbToHsv(cloud.colours()[i])[0];
      const int bin = std::min(kHueBins - 1, static_cast<int>(h / (360.0f / kHueBins)));
      counts[LabelSchema::instance().nameOf(l) + "/" + c.colour][static_cast<std::size_t>(bin)] +=
          1;
    }
    reportProgress(progress, double(k + 1) / double(dataset.clouds.size()), "Statistics " + c.id);
  }
  st.clouds = dataset.clouds.size();
  if (st.clouds == 0)
    return Error{dataset.manifestPath, "the dataset has no clouds", ErrorKind::Invalid};
  st.meanPoints = double(total) / double(st.clouds);
  st.peduncleFraction = total ? double(peduncle) / double(total) : 0;
  for (auto& [key, h] : counts) {
    double sum = 0;
    for (double v : h)
      sum += v;
    for (double& v : h)
      v = sum > 0 ? v / sum : 0;
    st.hue[key] = h;
  }
  for (const char* colour : {"red", "green", "mixed"}) {
    const std::string c(colour);
    if (st.hue.count("peduncle/" + c) && st.hue.count("pepper/" + c))
      st.peduncleBodyHueOverlap[c] =
          histogramIntersection(st.hue["peduncle/" + c], st.hue["pepper/" + c]);
  }
  return st;
}

}  // namespace peduncle::core
