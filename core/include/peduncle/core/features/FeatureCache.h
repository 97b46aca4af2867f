#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/features/Features.h"
#include "peduncle/core/features/Preprocess.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core {

/// Features of one cloud (after preprocessing) with its labels.
struct CloudFeatures {
  FeatureMatrix features;
  std::vector<uint32_t> labels;
};

/// The feature cache folder a run writing into `outDir` uses: `cacheDir` when given (runs in
/// different output folders may share one cache), else outDir/cache.
std::string featureCacheDir(const std::string& outDir, const std::string& cacheDir = {});

/// Creates the cache folder (and its parents) when missing.
Status createFeatureCacheDir(const std::string& cacheDir);

/// The features of the cloud file `path` with its labels, read from `cacheDir` when the file's
/// bytes and the configuration match an earlier computation, else computed (prepareCloud) and
/// written there (atomically) as <content and configuration hash>.features.
/// Safe when several processes (array tasks on a shared folder) want the same cloud at once:
/// the first takes an exclusive lock on .<hash>.lock (removed when done) and computes, the others
/// wait for it and read its file, so each cloud is computed once; the file appears whole by a
/// rename, and a damaged one is recomputed. `computed` (may be null) says whether this call
/// computed. `read` is how a cloud is read when it is computed (its schema's ids).
Result<CloudFeatures> cachedFeatures(const std::string& path, const FeatureConfig& features,
                                     const PreprocessConfig& preprocess,
                                     const std::string& cacheDir, bool* computed = nullptr,
                                     const ReadOptions& read = {});

}  // namespace peduncle::core
