#pragma once

// Our own reader of libsvm's model text, the section of a model file after its JSON header.
// libsvm's svm_load_model trusts its input (a missing `rho` or `nr_sv`, or `label` before
// `nr_class`, makes it dereference or allocate what it never should), so a model file's text
// is parsed and checked here and the svm_model is built here; libsvm's loader never sees it.

#include <memory>
#include <string>
#include <string_view>

struct svm_model;

namespace peduncle::core::detail {

/// Frees a model built by parseLibsvmModel (or by libsvm) with svm_free_and_destroy_model.
struct SvmModelDeleter {
  void operator()(svm_model* model) const;
};
using SvmModelPtr = std::unique_ptr<svm_model, SvmModelDeleter>;

/// What a detector's libsvm section must be.
struct LibsvmExpectation {
  int kernelType = 2;                 ///< libsvm's kernel_type (RBF)
  std::string kernelName = "rbf";     ///< for messages: the model header's kernel
  int dimension = 0;                  ///< feature indices run 1..dimension
  std::size_t maxSupportVectors = 0;  ///< 0: bounded by the text only
};

/// Parses the text svm_save_model writes for a two-class C-SVC: the keys svm_type,
/// kernel_type, the kernel's parameters (degree, gamma, coef0: exactly those the kernel uses),
/// nr_class, total_sv, rho, label, probA and probB (both or neither), nr_sv, SV, in that order;
/// then total_sv lines `coef index:value ...` with increasing indices in 1..dimension, finite
/// values, coefficients signed as nr_sv says (the first class's positive). Nothing may follow.
/// Returns an empty string and sets `out`, or the reason the text is refused.
std::string parseLibsvmModel(std::string_view text, const LibsvmExpectation& expect,
                             SvmModelPtr& out);

}  // namespace peduncle::core::detail
