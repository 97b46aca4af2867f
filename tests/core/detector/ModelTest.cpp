// Guards against a model file that loads but predicts differently from the model trained, one
// that is inconsistent with itself (scaling, support vectors, classes, kernel) and still loads,
// and Platt probabilities that are lost between training, saving and loading.
#include <gtest/gtest.h>
#include <libsvm/svm.h>
#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "SyntheticModel.h"
#include "TestSupport.h"
#include "peduncle/core/detector/BatchPredictor.h"
#include "peduncle/core/detector/Model.h"
#include "peduncle/core/detector/Sampling.h"
#include "peduncle/core/detector/Training.h"
#include "peduncle/core/eval/Evaluate.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

/// Two overlapping groups of clusters: peduncle rows around some centres, others elsewhere.
core::TrainingSet trainingSet(std::size_t n, uint32_t seed) {
  test::FeatureClusters clusters(12, 99);
  std::mt19937 rng(seed);
  core::TrainingSet set;
  set.dimension = 36;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = rng() % clusters.centres.size();
    const auto row = clusters.sample(c, 6.0, rng);
    set.values.insert(set.values.end(), row.begin(), row.end());
    set.y.push_back(c % 3 == 0 ? 1 : -1);
  }
  return set;
}

core::FeatureMatrix asMatrix(const core::TrainingSet& set) {
  core::FeatureMatrix m;
  m.values =
      Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          set.values.data(), static_cast<Eigen::Index>(set.rows()), set.dimension);
  return m;
}

TEST(Model, TrainSaveLoadPredictGivesIdenticalScores) {
  TempDir dir;
  const auto set = trainingSet(800, 1);
  for (bool standardise : {false, true}) {
    core::TrainOptions options;
    options.standardise = standardise;
    auto trained = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, options);
    ASSERT_TRUE(trained.ok()) << trained.error().message();
    const auto& m = trained.value();
    EXPECT_GT(m.supportVectors(), 10u);
    EXPECT_EQ(m.training.points, 800u);
    EXPECT_EQ(m.scaling.enabled(), standardise);
    const std::string path = dir.file("m.model");
    ASSERT_TRUE(m.save(path).ok());
    auto loaded = core::Model::load(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    const auto& l = loaded.value();
    EXPECT_EQ(l.supportVectors(), m.supportVectors());
    EXPECT_EQ(l.params.kernel, core::Kernel::Rbf);
    EXPECT_DOUBLE_EQ(l.params.gamma, 0.01);
    EXPECT_DOUBLE_EQ(l.params.C, 100.0);
    EXPECT_TRUE(l.features == m.features);
    EXPECT_TRUE(l.preprocess == m.preprocess);
    const auto features = asMatrix(set);
    const auto before = core::BatchPredictor(m).decision(features);
    const auto after = core::BatchPredictor(l).decision(features);
    EXPECT_EQ(before, after);
    for (std::size_t i = 0; i < set.rows(); i += 37)
      EXPECT_EQ(m.decisionLibsvm(&set.values[i * 36]), l.decisionLibsvm(&set.values[i * 36]));
    // It learnt something: peduncle rows score higher.
    std::vector<uint8_t> y(set.rows());
    for (std::size_t i = 0; i < y.size(); ++i)
      y[i] = set.y[i] > 0;
    EXPECT_GT(core::precisionRecall(after, y).value().averagePrecision, 0.8);
  }
}

TEST(Model, BalanceLinearAndPolyKernelsTrain) {
  const auto set = trainingSet(400, 2);
  for (core::Kernel k : {core::Kernel::Linear, core::Kernel::Poly, core::Kernel::Sigmoid}) {
    core::TrainOptions options;
    options.svm.kernel = k;
    options.svm.balance = true;
    options.svm.C = 1;
    options.svm.gamma = k == core::Kernel::Sigmoid ? 1e-5 : 1e-3;
    options.standardise = k != core::Kernel::Linear;
    auto m = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, options);
    ASSERT_TRUE(m.ok()) << m.error().message();
    core::BatchPredictor p(m.value());
    const auto features = asMatrix(set);
    const auto scores = p.decision(features);
    for (std::size_t i = 0; i < set.rows(); i += 13)
      EXPECT_NEAR(scores[i], m.value().decisionLibsvm(&set.values[i * 36]),
                  1e-4 * std::max(1.0, std::abs(double(scores[i]))))
          << core::kernelName(k);
  }
}

TEST(Model, MaxSamplesIsStratifiedAndDeterministic) {
  std::vector<int8_t> y(1000, -1);
  for (int i = 0; i < 100; ++i)
    y[static_cast<std::size_t>(i * 10)] = 1;
  const auto a = core::stratifiedSample(y, 200, 7), b = core::stratifiedSample(y, 200, 7);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 200u);
  std::size_t pos = 0;
  for (auto i : a)
    pos += y[i] > 0;
  EXPECT_EQ(pos, 20u);
  EXPECT_NE(core::stratifiedSample(y, 200, 8), a);
  EXPECT_EQ(core::stratifiedSample(y, 0, 7).size(), 1000u);
}

TEST(Model, RefusesOneClassAndBadParameters) {
  auto set = trainingSet(100, 3);
  for (auto& v : set.y)
    v = -1;
  auto r = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().reason.find("both peduncle and non-peduncle"), std::string::npos);
  set = trainingSet(100, 3);
  core::TrainOptions bad;
  bad.svm.C = -1;
  EXPECT_FALSE(core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, bad).ok());
}

TEST(Model, CancelStopsTrainingAndLibsvmStaysOffStdout) {
  const auto set = trainingSet(3000, 4);
  std::vector<std::string> messages;
  core::Progress* self = nullptr;
  core::Progress progress([&](double, const std::string& m) {
    messages.push_back(m);
    self->cancel();
  });
  self = &progress;
  testing::internal::CaptureStdout();
  auto r = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, {}, &progress);
  const std::string out = testing::internal::GetCapturedStdout();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, "cancelled");
  EXPECT_EQ(r.error().kind, core::ErrorKind::Cancelled);
  EXPECT_TRUE(out.empty()) << out;
  // After a cancel the next training runs normally, with libsvm's chatter in the sink.
  std::vector<std::string> sink;
  core::Progress quiet([&](double, const std::string& m) { sink.push_back(m); });
  testing::internal::CaptureStdout();
  auto ok = core::trainModel(trainingSet(500, 5), core::FeatureConfig{}, core::PreprocessConfig{},
                             {}, &quiet);
  EXPECT_TRUE(testing::internal::GetCapturedStdout().empty());
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  bool sawLibsvm = false;
  for (const auto& m : sink)
    sawLibsvm = sawLibsvm || m.rfind("libsvm", 0) == 0;
  EXPECT_TRUE(sawLibsvm);
}

// A cancelled training must not leave libsvm's working arrays behind: libsvm frees them by hand,
// so throwing out of svm_train leaked some 420 KB per cancelled 5,000-point live retrain (the
// soak's growth). Trainings of up to 5,000 points now run to their end when cancelled.
TEST(Model, ACancelledTrainingLeavesNoMemoryBehind) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "malloc's statistics are ASan's own here";
#else
  const auto set = trainingSet(1500, 4);
  auto inUse = [] {
    const struct mallinfo2 info = mallinfo2();
    return static_cast<long>(info.uordblks + info.hblkhd);
  };
  auto cancelled = [&] {
    core::Progress* self = nullptr;
    core::Progress progress([&](double, const std::string&) { self->cancel(); });
    self = &progress;
    auto r = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, {}, &progress);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, core::ErrorKind::Cancelled);
  };
  cancelled();  // first-use allocations (libsvm's print hook, thread-locals) out of the count
  const long before = inUse();
  for (int k = 0; k < 5; ++k)
    cancelled();
  const long grown = inUse() - before;
  // Leaking the solver's arrays would be about 5 x 125 KB at 1,500 points.
  EXPECT_LT(grown, 100 * 1024) << grown << " bytes still in use after 5 cancelled trainings";
#endif
}

class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m =
        core::trainModel(trainingSet(300, 6), core::FeatureConfig{}, core::PreprocessConfig{}, {});
    ASSERT_TRUE(m.ok());
    path = dir.file("good.model");
    ASSERT_TRUE(m.value().save(path).ok());
    bytes = test::readBytes(path);
  }
  void expectRefused(const std::string& contents, const std::string& reason) {
    const std::string bad = dir.file("bad.model");
    test::writeBytes(bad, contents);
    auto r = core::Model::load(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().file, bad);
    EXPECT_NE(r.error().reason.find(reason), std::string::npos) << r.error().reason;
  }
  TempDir dir;
  std::string path, bytes;
};

TEST_F(ModelFile, TruncatedIsRefused) {
  expectRefused(bytes.substr(0, bytes.size() - 200), "truncated");
  expectRefused(bytes.substr(0, 40), "truncated");
  expectRefused("", "empty");
}

TEST_F(ModelFile, ForeignVersionIsRefused) {
  std::string b = bytes;
  b.replace(0, std::string("peduncle-model 1").size(), "peduncle-model 7");
  expectRefused(b, "version 7 is not supported");
}

TEST_F(ModelFile, HandDamageIsRefused) {
  std::string b = bytes;
  const auto sv = b.find("\nSV\n");
  ASSERT_NE(sv, std::string::npos);
  b[sv + 8] = b[sv + 8] == '3' ? '4' : '3';  // one digit of a support vector
  expectRefused(b, "checksum mismatch");
  b = bytes;
  const auto gamma = b.find("\"gamma\":");
  b.replace(gamma, 8, "\"gamma\"=");
  expectRefused(b, "not valid JSON");
  b = bytes;
  b.replace(b.find("\"kernel\":\"rbf\""), 14, "\"kernel\":\"foo\"");
  expectRefused(b, "unknown kernel 'foo'");
  b = bytes;
  b.replace(b.find("\"C\":"), 4, "\"c\":");
  expectRefused(b, "missing or bad field 'svm'");
}

TEST_F(ModelFile, OtherFilesAreNotModels) {
  expectRefused("ply\nformat ascii 1.0\n", "not a Peduncle Studio model");
  expectRefused(test::readBytes(test::dataFile("LICENSE-PCL.txt")), "not a Peduncle Studio model");
  auto missing = core::Model::load(dir.file("nope.model"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().reason.find("no such file"), std::string::npos);
}

TEST_F(ModelFile, MissingIsIoDamagedIsFormatForeignVersionUnsupported) {
  auto missing = core::Model::load(dir.file("nope.model"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, core::ErrorKind::Io) << missing.error().message();
  const std::string bad = dir.file("bad.model");
  for (const std::string& damaged :
       {bytes.substr(0, bytes.size() - 200), std::string("not a model\n"), std::string()}) {
    test::writeBytes(bad, damaged);
    auto r = core::Model::load(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, core::ErrorKind::Format) << r.error().message();
  }
  std::string foreign = bytes;
  foreign.replace(0, std::string("peduncle-model 1").size(), "peduncle-model 7");
  test::writeBytes(bad, foreign);
  auto r = core::Model::load(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Unsupported) << r.error().message();
}

TEST(Model, BadTrainingValuesAreInvalidAndCancelIsCancelled) {
  core::TrainOptions bad;
  bad.svm.C = -1;
  auto rejected =
      core::trainModel(trainingSet(300, 6), core::FeatureConfig{}, core::PreprocessConfig{}, bad);
  ASSERT_FALSE(rejected.ok());
  EXPECT_EQ(rejected.error().kind, core::ErrorKind::Invalid) << rejected.error().message();
  auto kernel = core::kernelFromName("cubic");
  ASSERT_FALSE(kernel.ok());
  EXPECT_EQ(kernel.error().kind, core::ErrorKind::Invalid);
  EXPECT_EQ(kernel.error().reason.find("--"), std::string::npos) << kernel.error().reason;

  core::Progress cancelled;
  cancelled.cancel();
  auto r = core::trainModel(trainingSet(3000, 4), core::FeatureConfig{}, core::PreprocessConfig{},
                            {}, &cancelled);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.error().isCancelled()) << r.error().message();
}

/// A model file rebuilt from its parts: the header JSON and the libsvm text, with the size and
/// checksum the format records (FNV-1a 64 with the format's start value) recomputed, so only
/// the change made on purpose is wrong.
std::string modelFile(nlohmann::ordered_json header, const std::string& libsvm) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : libsvm) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  header["libsvm_bytes"] = libsvm.size();
  header["libsvm_fnv1a64"] = hex;
  return "peduncle-model 1\n" + header.dump() + "\n" + libsvm;
}

struct ModelParts {
  nlohmann::ordered_json header;
  std::string libsvm;
};

ModelParts split(const std::string& bytes) {
  const auto first = bytes.find('\n');
  const auto second = bytes.find('\n', first + 1);
  return {nlohmann::ordered_json::parse(bytes.substr(first + 1, second - first - 1)),
          bytes.substr(second + 1)};
}

TEST_F(ModelFile, RebuiltUnchangedItLoads) {
  // The helper below must itself produce a file that loads, or the refusals prove nothing.
  const auto parts = split(bytes);
  test::writeBytes(dir.file("same.model"), modelFile(parts.header, parts.libsvm));
  auto r = core::Model::load(dir.file("same.model"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(test::readBytes(dir.file("same.model")), bytes);
}

TEST_F(ModelFile, InconsistentModelsAreRefused) {
  const auto parts = split(bytes);
  const std::size_t svs = parts.header["svm"]["support_vectors"].get<std::size_t>();
  ASSERT_GT(svs, 1u);
  // Support-vector count in the header against the libsvm section.
  auto h = parts.header;
  h["svm"]["support_vectors"] = svs + 1;
  expectRefused(modelFile(h, parts.libsvm), "model header announces " + std::to_string(svs + 1) +
                                                " support vectors, the libsvm model has " +
                                                std::to_string(svs));
  // Kernel in the header against the libsvm section.
  h = parts.header;
  h["svm"]["kernel"] = "linear";
  expectRefused(modelFile(h, parts.libsvm),
                "the libsvm model's kernel does not match the header's 'linear'");
  // Feature indices of the support vectors against the header's dimension (hsv only: 3).
  h = parts.header;
  h["features"]["geometry"] = "none";
  expectRefused(modelFile(h, parts.libsvm), "has feature index 4 outside 1..3");
  // Scaling: one entry short, and a zero scale.
  h = parts.header;
  std::vector<float> ones(36, 1.0f), zeros(36, 0.0f);
  h["scaling"] = {{"mean", std::vector<float>(35, 0.0f)}, {"scale", ones}};
  expectRefused(modelFile(h, parts.libsvm), "model header: scaling has 35 entries for 36 features");
  ones[7] = 0.0f;
  h["scaling"] = {{"mean", zeros}, {"scale", ones}};
  expectRefused(modelFile(h, parts.libsvm), "model header: a scale is not positive");
  // Bytes after the libsvm section, and a libsvm section that is not one.
  std::string extra = modelFile(parts.header, parts.libsvm);
  expectRefused(extra + "x\n", "model has 2 unexpected bytes after its libsvm model");
  expectRefused(modelFile(parts.header, "svm_type c_svc\nnonsense 1\n"),
                "the libsvm model section is malformed");
}

TEST_F(ModelFile, LibsvmSectionsThatAreNotADetectorAreRefused) {
  const auto parts = split(bytes);
  const std::string sv = "1 1:0.5 2:0.25\n";
  const std::string two = "kernel_type rbf\ngamma 0.01\nnr_class 2\ntotal_sv 2\nrho 0.1\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"svm_type c_svc\nkernel_type rbf\ngamma 0.01\nnr_class 3\ntotal_sv 3\nrho 0 0 0\n"
       "label 1 -1 2\nnr_sv 1 1 1\nSV\n1 1 1:0.5\n-1 1 1:0.25\n-1 -1 1:0.75\n",
       "the libsvm model has 3 classes; a detector has 2 (peduncle, other)"},
      {"svm_type c_svc\n" + two + "label 1 2\nnr_sv 1 1\nSV\n" + sv + "-1 1:0.25\n",
       "the libsvm model's class labels are not +1/-1"},
      {"svm_type nu_svc\n" + two + "label 1 -1\nnr_sv 1 1\nSV\n" + sv + "-1 1:0.25\n",
       "the libsvm model is not a C-SVC"},
      {"svm_type c_svc\nkernel_type rbf\ngamma 0.01\nnr_class 2\ntotal_sv 0\nrho 0.1\n"
       "label 1 -1\nnr_sv 0 0\nSV\n",
       "the libsvm model has no support vectors"},
  };
  for (const auto& [libsvm, reason] : cases) {
    auto h = parts.header;
    h["svm"].erase("support_vectors");
    expectRefused(modelFile(h, libsvm), reason);
  }
  // The header's first line and its end.
  expectRefused("peduncle-model one\n{}\n", "model version 'one' is not a number");
  expectRefused("peduncle-model 1", "model is truncated: no header");
  expectRefused("peduncle-model 1\n{\"format\":", "model is truncated inside its header");
}

TEST(Model, PlattProbabilitiesAreTrainedSavedLoadedAndUsed) {
  TempDir dir;
  const auto set = trainingSet(500, 8);
  // Settings that generalise on these clusters (standardised, a smooth kernel): Platt's sigmoid
  // is fitted on libsvm's internal cross-validation, so a memorising fit would give it nothing.
  core::TrainOptions options;
  options.standardise = true;
  options.svm.gamma = 0.01;
  options.svm.C = 1;
  options.svm.probability = true;
  auto trained = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, options);
  ASSERT_TRUE(trained.ok()) << trained.error().message();
  const auto& m = trained.value();
  ASSERT_TRUE(m.hasProbabilities());
  ASSERT_TRUE(m.save(dir.file("p.model")).ok());
  auto loaded = core::Model::load(dir.file("p.model"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const auto& l = loaded.value();
  EXPECT_TRUE(l.params.probability);
  ASSERT_TRUE(l.hasProbabilities());
  ASSERT_EQ(svm_check_probability_model(l.svm()), 1);
  EXPECT_NEAR(l.svm()->probA[0], m.svm()->probA[0], 1e-6 * std::abs(m.svm()->probA[0]));
  EXPECT_NEAR(l.svm()->probB[0], m.svm()->probB[0], 1e-6 + 1e-6 * std::abs(m.svm()->probB[0]));
  // Used: P(peduncle) from the loaded model for rows it has not seen, the same as from the
  // trained model.
  // Platt's sigmoid is monotone in the decision value, so the probabilities rank the rows as
  // the decisions do, and the peduncle rows are the likely ones.
  const auto unseen = trainingSet(500, 9);
  const auto decisions = core::BatchPredictor(l).decision(asMatrix(unseen));
  std::vector<double> p(unseen.rows());
  for (std::size_t i = 0; i < unseen.rows(); ++i) {
    p[i] = l.peduncleProbability(&unseen.values[i * 36]);
    ASSERT_TRUE(p[i] >= 0.0 && p[i] <= 1.0) << p[i];
    EXPECT_NEAR(p[i], m.peduncleProbability(&unseen.values[i * 36]), 1e-6);
  }
  std::vector<std::size_t> order(unseen.rows());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return decisions[a] < decisions[b]; });
  for (std::size_t k = 1; k < order.size(); ++k)
    EXPECT_LE(p[order[k - 1]], p[order[k]] + 1e-7) << k;
  double meanPos = 0, meanNeg = 0;
  std::size_t pos = 0;
  for (std::size_t i = 0; i < unseen.rows(); ++i) {
    (unseen.y[i] > 0 ? meanPos : meanNeg) += p[i];
    pos += unseen.y[i] > 0;
  }
  meanPos /= static_cast<double>(pos);
  meanNeg /= static_cast<double>(unseen.rows() - pos);
  EXPECT_GT(meanPos, 0.6);
  EXPECT_LT(meanNeg, 0.4);
  // Without --probability the model has no Platt parameters.
  auto plain = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, {});
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain.value().hasProbabilities());
  EXPECT_TRUE(std::isnan(plain.value().peduncleProbability(&set.values[0])));
}

}  // namespace

// Our libsvm parser (LibsvmText.cpp) builds, from what svm_save_model writes, the same model
// libsvm's own loader builds from it, for every kernel and with probabilities.
TEST(Model, OurLibsvmParserBuildsWhatLibsvmsLoaderBuilds) {
  const auto set = trainingSet(300, 5);
  TempDir dir;
  for (core::Kernel k :
       {core::Kernel::Linear, core::Kernel::Poly, core::Kernel::Rbf, core::Kernel::Sigmoid}) {
    SCOPED_TRACE(core::kernelName(k));
    core::TrainOptions options;
    options.svm.kernel = k;
    options.svm.C = 1;
    options.svm.gamma = k == core::Kernel::Sigmoid ? 1e-5 : 1e-3;
    options.svm.probability = k == core::Kernel::Rbf;
    options.standardise = k != core::Kernel::Linear;
    auto m = core::trainModel(set, core::FeatureConfig{}, core::PreprocessConfig{}, options);
    ASSERT_TRUE(m.ok()) << m.error().message();
    const svm_model* ours = m.value().svm();
    const std::string file = dir.file(std::string(core::kernelName(k)) + ".libsvm");
    test::writeBytes(file, m.value().libsvmText());
    svm_model* theirs = svm_load_model(file.c_str());  // libsvm's own output: trusted here
    ASSERT_TRUE(theirs);
    EXPECT_EQ(ours->param.kernel_type, theirs->param.kernel_type);
    // The parameters the kernel uses (libsvm leaves the others uninitialised).
    if (k == core::Kernel::Poly) {
      EXPECT_EQ(ours->param.degree, theirs->param.degree);
    }
    if (k != core::Kernel::Linear) {
      EXPECT_EQ(ours->param.gamma, theirs->param.gamma);
    }
    if (k == core::Kernel::Poly || k == core::Kernel::Sigmoid) {
      EXPECT_EQ(ours->param.coef0, theirs->param.coef0);
    }
    ASSERT_EQ(ours->l, theirs->l);
    EXPECT_EQ(ours->nr_class, theirs->nr_class);
    EXPECT_EQ(ours->rho[0], theirs->rho[0]);
    EXPECT_EQ(ours->label[0], theirs->label[0]);
    EXPECT_EQ(ours->label[1], theirs->label[1]);
    EXPECT_EQ(ours->nSV[0], theirs->nSV[0]);
    EXPECT_EQ(ours->nSV[1], theirs->nSV[1]);
    ASSERT_EQ(ours->probA != nullptr, theirs->probA != nullptr);
    EXPECT_EQ(options.svm.probability, ours->probA != nullptr);
    if (ours->probA) {
      EXPECT_EQ(ours->probA[0], theirs->probA[0]);
      EXPECT_EQ(ours->probB[0], theirs->probB[0]);
    }
    std::size_t nodes = 0;
    for (int i = 0; i < ours->l; ++i) {
      EXPECT_EQ(ours->sv_coef[0][i], theirs->sv_coef[0][i]) << i;
      const svm_node* a = ours->SV[i];
      const svm_node* b = theirs->SV[i];
      for (; a->index != -1 && b->index != -1; ++a, ++b, ++nodes) {
        ASSERT_EQ(a->index, b->index) << "vector " << i;
        ASSERT_EQ(a->value, b->value) << "vector " << i;
      }
      ASSERT_EQ(a->index, b->index) << "vector " << i << " ends elsewhere";
    }
    EXPECT_GT(nodes, static_cast<std::size_t>(ours->l));
    svm_free_and_destroy_model(&theirs);
  }
}
