#include "peduncle/core/detector/NamedConfig.h"

namespace peduncle::core {

Result<DetectorConfig> namedConfig(const std::string& name) {
  DetectorConfig c;
  if (name == "paper")
    return c;  // the defaults are the paper's
  if (name == "best") {
    // Chosen by `peduncle tune` (3 folds grouped by cloud on the 50-50 training clouds of the
    // paper preset, gamma 0.001-0.1 x C 0.1-100): mean validation AUC 0.843.
    c.features.colour = ColourFeature::CircularHue;
    c.features.geometry = GeometryFeature::FpfhMultiScale;
    c.features.context = true;
    c.train.standardise = true;
    c.train.svm.kernel = Kernel::Rbf;
    c.train.svm.gamma = 0.002;
    c.train.svm.C = 10;
    return c;
  }
  return Error{"", "unknown configuration '" + name + "' (paper or best)", ErrorKind::Invalid};
}

}  // namespace peduncle::core
