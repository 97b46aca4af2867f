#include "detector/LibsvmText.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace peduncle::core::detail {

void SvmModelDeleter::operator()(svm_model* model) const {
  if (model)
    svm_free_and_destroy_model(&model);
}

namespace {

constexpr const char* kMalformed = "the libsvm model section is malformed: ";

/// A line as it may appear in a message: at most 32 characters, unprintable bytes as '?'.
std::string excerpt(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 32))
    out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > 32)
    out += "...";
  return "'" + out + "'";
}

bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

/// The text line by line, each split into blank-separated words.
class Lines {
 public:
  explicit Lines(std::string_view text) : m_text(text) {}

  /// The next line (without '\n'); false at the end of the text.
  bool next(std::string_view& line) {
    if (m_pos >= m_text.size())
      return false;
    const std::size_t nl = m_text.find('\n', m_pos);
    const std::size_t end = nl == std::string_view::npos ? m_text.size() : nl;
    line = m_text.substr(m_pos, end - m_pos);
    m_pos = nl == std::string_view::npos ? m_text.size() : nl + 1;
    ++m_number;
    return true;
  }
  std::size_t number() const { return m_number; }
  std::size_t offset() const { return m_pos; }

 private:
  std::string_view m_text;
  std::size_t m_pos = 0;
  std::size_t m_number = 0;
};

/// The next blank-separated word of `line` from `pos`; empty at the end.
std::string_view nextWord(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && isBlank(line[pos]))
    ++pos;
  const std::size_t start = pos;
  while (pos < line.size() && !isBlank(line[pos]))
    ++pos;
  return line.substr(start, pos - start);
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  for (auto w = nextWord(line, pos); !w.empty(); w = nextWord(line, pos))
    out.push_back(w);
  return out;
}

bool parseDouble(std::string_view s, double& out) {
  if (s.empty())
    return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+')  // from_chars does not take a leading '+', printf never writes one
    return false;
  const auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e && std::isfinite(out);
}

bool parseInt(std::string_view s, long long lo, long long hi, long long& out) {
  if (s.empty())
    return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && out >= lo && out <= hi;
}

/// Every buffer a model owns, allocated with malloc as svm_free_and_destroy_model frees them.
template <typename T>
T* allocate(std::size_t n) {
  return static_cast<T*>(std::calloc(n == 0 ? 1 : n, sizeof(T)));
}

}  // namespace

std::string parseLibsvmModel(std::string_view text, const LibsvmExpectation& expect,
                             SvmModelPtr& out) {
  Lines lines(text);
  std::string_view line;
  std::vector<std::string_view> w;
  auto where = [&] { return " (libsvm line " + std::to_string(lines.number()) + ")"; };
  // The next header line, which must start with `key`.
  auto expectKey = [&](const char* key) -> std::string {
    if (!lines.next(line))
      return kMalformed + std::string("it ends before its '") + key + "' line";
    w = words(line);
    if (w.empty() || w[0] != key)
      return kMalformed + std::string("expected '") + key + "', found " + excerpt(line) + where();
    return {};
  };
  auto oneNumber = [&](const char* key, double& value) -> std::string {
    if (w.size() != 2 || !parseDouble(w[1], value))
      return kMalformed + std::string("'") + key + "' needs one finite number, found " +
             excerpt(line) + where();
    return {};
  };

  if (auto e = expectKey("svm_type"); !e.empty())
    return e;
  if (w.size() != 2)
    return kMalformed + std::string("bad svm_type line ") + excerpt(line) + where();
  if (w[1] != "c_svc")
    return "the libsvm model is not a C-SVC (svm_type " + excerpt(w[1]) + ")";

  if (auto e = expectKey("kernel_type"); !e.empty())
    return e;
  static const char* kKernels[] = {"linear", "polynomial", "rbf", "sigmoid", "precomputed"};
  int kernel = -1;
  for (int k = 0; k < 5; ++k)
    if (w.size() == 2 && w[1] == kKernels[k])
      kernel = k;
  if (kernel < 0)
    return kMalformed + std::string("unknown kernel_type in ") + excerpt(line) + where();
  if (kernel != expect.kernelType)
    return "the libsvm model's kernel does not match the header's '" + expect.kernelName + "'";

  // The kernel's parameters: exactly those it uses, each once, in svm_save_model's order.
  double gamma = 0, coef0 = 0;
  long long degree = 3;
  std::vector<const char*> params;
  if (kernel == POLY)
    params.push_back("degree");
  if (kernel == POLY || kernel == RBF || kernel == SIGMOID)
    params.push_back("gamma");
  if (kernel == POLY || kernel == SIGMOID)
    params.push_back("coef0");
  for (const char* key : params) {
    if (auto e = expectKey(key); !e.empty())
      return e;
    if (std::strcmp(key, "degree") == 0) {
      if (w.size() != 2 || !parseInt(w[1], 0, 100, degree))
        return kMalformed + std::string("'degree' needs an integer in 0..100, found ") +
               excerpt(line) + where();
    } else if (auto e2 = oneNumber(key, std::strcmp(key, "gamma") == 0 ? gamma : coef0);
               !e2.empty()) {
      return e2;
    }
  }

  if (auto e = expectKey("nr_class"); !e.empty())
    return e;
  long long nrClass = 0;
  if (w.size() != 2 || !parseInt(w[1], 0, INT_MAX, nrClass))
    return kMalformed + std::string("bad nr_class line ") + excerpt(line) + where();
  if (nrClass != 2)
    return "the libsvm model has " + std::to_string(nrClass) +
           " classes; a detector has 2 (peduncle, other)";

  if (auto e = expectKey("total_sv"); !e.empty())
    return e;
  long long total = 0;
  if (w.size() != 2 || !parseInt(w[1], 0, INT_MAX, total))
    return kMalformed + std::string("bad total_sv line ") + excerpt(line) + where();
  if (total == 0)
    return "the libsvm model has no support vectors";
  if (expect.maxSupportVectors && static_cast<std::size_t>(total) > expect.maxSupportVectors)
    return "the libsvm model declares " + std::to_string(total) + " support vectors, more than " +
           std::to_string(expect.maxSupportVectors);

  double rho = 0;
  if (auto e = expectKey("rho"); !e.empty())
    return e;
  if (auto e = oneNumber("rho", rho); !e.empty())
    return e;

  if (auto e = expectKey("label"); !e.empty())
    return e;
  long long labels[2] = {0, 0};
  if (w.size() != 3 || !parseInt(w[1], INT_MIN, INT_MAX, labels[0]) ||
      !parseInt(w[2], INT_MIN, INT_MAX, labels[1]))
    return kMalformed + std::string("'label' needs two integers, found ") + excerpt(line) + where();
  if (!((labels[0] == 1 && labels[1] == -1) || (labels[0] == -1 && labels[1] == 1)))
    return "the libsvm model's class labels are not +1/-1";

  if (!lines.next(line))
    return kMalformed + std::string("it ends before its 'nr_sv' line");
  w = words(line);
  bool hasProbability = false;
  double probA = 0, probB = 0;
  if (!w.empty() && w[0] == "probA") {
    hasProbability = true;
    if (auto e = oneNumber("probA", probA); !e.empty())
      return e;
    if (auto e = expectKey("probB"); !e.empty())
      return e;
    if (auto e = oneNumber("probB", probB); !e.empty())
      return e;
    if (!lines.next(line))
      return kMalformed + std::string("it ends before its 'nr_sv' line");
    w = words(line);
  }
  if (w.empty() || w[0] != "nr_sv")
    return kMalformed + std::string("expected 'nr_sv', found ") + excerpt(line) + where();
  long long nSV[2] = {0, 0};
  if (w.size() != 3 || !parseInt(w[1], 0, INT_MAX, nSV[0]) || !parseInt(w[2], 0, INT_MAX, nSV[1]))
    return kMalformed + std::string("'nr_sv' needs two counts, found ") + excerpt(line) + where();
  if (nSV[0] + nSV[1] != total)
    return kMalformed + std::string("nr_sv ") + std::to_string(nSV[0]) + " + " +
           std::to_string(nSV[1]) + " is not total_sv " + std::to_string(total);

  if (auto e = expectKey("SV"); !e.empty())
    return e;
  if (w.size() != 1)
    return kMalformed + std::string("bad SV line ") + excerpt(line) + where();

  // The support vectors. What is allocated is bounded by the text: no more vectors than lines,
  // no more nodes than ':' plus one terminator a vector.
  const std::string_view rest = text.substr(lines.offset());
  std::size_t lineCount = static_cast<std::size_t>(std::count(rest.begin(), rest.end(), '\n'));
  if (!rest.empty() && rest.back() != '\n')
    ++lineCount;
  if (static_cast<std::size_t>(total) > lineCount)
    return kMalformed + std::string("total_sv says ") + std::to_string(total) + " but only " +
           std::to_string(lineCount) + " lines follow";
  const auto l = static_cast<std::size_t>(total);
  const std::size_t capacity =
      static_cast<std::size_t>(std::count(rest.begin(), rest.end(), ':')) + l;

  svm_model* m = allocate<svm_model>(1);
  if (!m)
    return "out of memory for the libsvm model";
  SvmModelPtr model(m);  // frees whatever is allocated below, as svm_load_model's would be
  m->param.svm_type = C_SVC;
  m->param.kernel_type = kernel;
  m->param.degree = static_cast<int>(degree);
  m->param.gamma = gamma;
  m->param.coef0 = coef0;
  m->param.probability = hasProbability ? 1 : 0;
  m->nr_class = 2;
  m->l = static_cast<int>(total);
  m->free_sv = 1;  // SV[0] owns every node
  m->rho = allocate<double>(1);
  m->label = allocate<int>(2);
  m->nSV = allocate<int>(2);
  m->sv_coef = allocate<double*>(1);
  m->SV = allocate<svm_node*>(l);
  svm_node* space = allocate<svm_node>(capacity);
  if (space && m->SV)
    m->SV[0] = space;
  else
    std::free(space);
  if (m->sv_coef)
    m->sv_coef[0] = allocate<double>(l);
  if (hasProbability) {
    m->probA = allocate<double>(1);
    m->probB = allocate<double>(1);
  }
  if (!m->rho || !m->label || !m->nSV || !m->sv_coef || !m->sv_coef[0] || !m->SV || !space ||
      (hasProbability && (!m->probA || !m->probB)))
    return "out of memory for the libsvm model";
  m->rho[0] = rho;
  m->label[0] = static_cast<int>(labels[0]);
  m->label[1] = static_cast<int>(labels[1]);
  m->nSV[0] = static_cast<int>(nSV[0]);
  m->nSV[1] = static_cast<int>(nSV[1]);
  if (hasProbability) {
    m->probA[0] = probA;
    m->probB[0] = probB;
  }

  std::size_t used = 0;  // nodes written into space
  std::size_t j = 0;     // vectors read
  while (lines.next(line)) {
    std::size_t pos = 0;
    const std::string_view first = nextWord(line, pos);
    if (first.empty()) {
      // Only blank lines may follow the last vector.
      std::string_view after;
      while (lines.next(after))
        if (!words(after).empty())
          return kMalformed + std::string("a blank line inside the support vectors") + where();
      break;
    }
    if (j >= l)
      return kMalformed + std::string("more support vector lines than total_sv ") +
             std::to_string(total) + where();
    double coef = 0;
    if (!parseDouble(first, coef))
      return kMalformed + std::string("support vector ") + std::to_string(j) +
             ": the coefficient " + excerpt(first) + " is not a finite number" + where();
    // libsvm stores the first class's vectors first, with y = +1: coefficients >= 0, then <= 0.
    const bool firstClass = j < static_cast<std::size_t>(nSV[0]);
    if ((firstClass && coef < 0) || (!firstClass && coef > 0))
      return kMalformed + std::string("support vector ") + std::to_string(j) +
             " has a coefficient whose sign disagrees with nr_sv " + std::to_string(nSV[0]) + " " +
             std::to_string(nSV[1]) + where();
    m->sv_coef[0][j] = coef;
    m->SV[j] = space + used;
    long long previous = 0;
    for (auto word = nextWord(line, pos); !word.empty(); word = nextWord(line, pos)) {
      const std::size_t colon = word.find(':');
      long long index = 0;
      double value = 0;
      if (colon == std::string_view::npos ||
          !parseInt(word.substr(0, colon), LLONG_MIN, LLONG_MAX, index) ||
          !parseDouble(word.substr(colon + 1), value))
        return kMalformed + std::string("support vector ") + std::to_string(j) + ": " +
               excerpt(word) + " is not index:value with a finite value" + where();
      if (index < 1 || index > expect.dimension)
        return "support vector " + std::to_string(j) + " has feature index " +
               std::to_string(index) + " outside 1.." + std::to_string(expect.dimension);
      if (index <= previous)
        return kMalformed + std::string("support vector ") + std::to_string(j) +
               ": feature indices are not increasing" + where();
      previous = index;
      space[used++] = {static_cast<int>(index), value};  // one ':' each: within capacity
    }
    space[used++] = {-1, 0.0};  // one terminator a vector: within capacity
    ++j;
  }
  if (j != l)
    return kMalformed + std::string("total_sv says ") + std::to_string(total) + " but " +
           std::to_string(j) + " support vectors follow";
  out = std::move(model);
  return {};
}

}  // namespace peduncle::core::detail
