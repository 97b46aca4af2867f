// The PR chart PNG: drawn headless from curves core computed, with the shared legend text.

#include <gtest/gtest.h>

#include <QImage>

#include <cstdio>
#include <random>

#include "TestSupport.h"
#include "peduncle/plot/PrChart.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

/// Scores of `n` points, a quarter of them positive and shifted up by `separation`.
core::PrCurve curveOf(std::size_t n, double separation, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  std::vector<float> scores(n);
  std::vector<uint8_t> positive(n);
  for (std::size_t i = 0; i < n; ++i) {
    positive[i] = i % 4 == 0;
    scores[i] = noise(rng) + (positive[i] ? static_cast<float>(separation) : 0.0f);
  }
  return core::precisionRecall(scores, positive).value();
}

/// Pixels of `image` for which `keep(QRgb)` holds.
template <typename Keep>
std::size_t pixelsWhere(const QImage& image, Keep keep) {
  std::size_t n = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x)
      n += keep(image.pixel(x, y)) ? 1 : 0;
  return n;
}

TEST(PrChart, LegendTextNamesTheCurveWithAucAndAp) {
  const core::PrCurve c = curveOf(400, 1.5, 3);
  char expected[64];
  std::snprintf(expected, sizeof(expected), "trip1  AUC %.3f  AP %.3f", c.aucPr,
                c.averagePrecision);
  EXPECT_EQ(plot::prLegendText("trip1", c), expected);
  // A '%' in the name is text, not a placeholder.
  EXPECT_EQ(plot::prLegendText("50% red", c).rfind("50% red  AUC ", 0), 0u);
}

TEST(PrChart, SeriesColoursDifferAndRepeatAfterThePalette) {
  EXPECT_NE(plot::seriesColour(0), plot::seriesColour(1));
  EXPECT_EQ(plot::seriesColour(0), plot::seriesColour(10));
}

TEST(PrChart, RendersAPngOfTheRequestedSizeWithEveryCurve) {
  TempDir dir;
  const core::PrCurve good = curveOf(600, 2.5, 1), poor = curveOf(600, 0.5, 2);
  ASSERT_GT(good.aucPr, poor.aucPr);
  const std::string path = dir.file("pr.png");
  ASSERT_TRUE(
      plot::renderPrChart(path, "Two curves", {{"good", &good}, {"poor", &poor}}, 640, 480).ok());
  EXPECT_EQ(test::readBytes(path).substr(1, 3), "PNG");
  QImage image;
  ASSERT_TRUE(image.load(QString::fromStdString(path)));
  EXPECT_EQ(image.width(), 640);
  EXPECT_EQ(image.height(), 480);
  // Not blank: every series' colour is drawn (curve and legend swatch), and there is text.
  for (std::size_t s = 0; s < 2; ++s) {
    const auto c = plot::seriesColour(s);
    const QRgb colour = qRgb(c[0], c[1], c[2]);
    EXPECT_GT(pixelsWhere(image, [&](QRgb p) { return p == colour; }), 50u) << s;
  }
  EXPECT_GT(pixelsWhere(image, [](QRgb p) { return qGray(p) < 100; }), 500u);  // axes, text
  EXPECT_GT(pixelsWhere(image, [](QRgb p) { return p == qRgb(255, 255, 255); }),
            std::size_t(640 * 480 / 2));  // a white background
}

TEST(PrChart, AnUnwritableFolderIsAnError) {
  TempDir dir;
  const core::PrCurve c = curveOf(100, 1.0, 4);
  const auto st = plot::renderPrChart(dir.file("missing/pr.png"), "t", {{"c", &c}});
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("missing"), std::string::npos) << st.error().message();
}

}  // namespace
