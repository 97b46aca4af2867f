#include <algorithm>
#include <cstdio>
#include <iostream>

#include "CliProgress.h"
#include "Commands.h"
#include "PipelineOptions.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/features/PreparedCloud.h"

namespace peduncle::cli {

namespace {

struct FeaturesOptions {
  std::string in, out;
  PreprocessFlags pre;
  FeatureFlags feat;
};

int runFeatures(const FeaturesOptions& o) {
  core::PreprocessConfig pre;
  core::FeatureConfig feat;
  for (const std::string& why : {o.pre.apply(pre), o.feat.apply(feat)})
    if (!why.empty()) {
      std::cerr << "peduncle features: " << why << "\n";
      return kExitUsage;
    }
  CliProgress bar;
  auto prepared = core::prepareCloud(o.in, pre, feat, &bar.progress());
  if (!prepared.ok())
    return failInput(prepared.error());
  const auto& p = prepared.value();
  warnAboutUnits(o.in, p.cloud, std::max(feat.normalRadius, feat.featureRadius));
  const auto st = core::writeFileAtomically(o.out, [&](std::ostream& out) -> std::string {
    out << "x,y,z,label";
    for (const auto& c : p.features.columns)
      out << "," << c;
    out << "\n";
    char buf[64];
    for (std::size_t i = 0; i < p.cloud.size(); ++i) {
      const auto& pos = p.cloud.positions()[i];
      int n = std::snprintf(buf, sizeof(buf), "%.9g,%.9g,%.9g,%u", pos.x(), pos.y(), pos.z(),
                            p.cloud.labels()[i]);
      out.write(buf, n);
      for (Eigen::Index k = 0; k < p.features.cols(); ++k) {
        n = std::snprintf(buf, sizeof(buf), ",%.9g",
                          p.features.values(static_cast<Eigen::Index>(i), k));
        out.write(buf, n);
      }
      out.put('\n');
    }
    return {};
  });
  if (!st.ok())
    return failInput(st.error());
  std::cerr << "wrote " << p.cloud.size() << " rows x " << p.features.cols() << " features ("
            << feat.toList() << "; " << core::describe(pre) << "; " << p.features.fallbackNormals
            << " fallback normals, " << p.features.fallbackHistograms << " fallback histograms) to "
            << o.out << "\n";
  return kExitOk;
}

}  // namespace

void addFeaturesCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<FeaturesOptions>();
  auto* sub = app.add_subcommand(
      "features", "Write per-point features (after preprocessing) as CSV: x,y,z,label,features...");
  sub->add_option("--in", opts->in, "input cloud")->required();
  sub->add_option("--out", opts->out, "output CSV")->required();
  opts->pre.add(sub);
  opts->feat.add(sub);
  sub->callback([&run, opts] { run = [opts] { return runFeatures(*opts); }; });
}

}  // namespace peduncle::cli
