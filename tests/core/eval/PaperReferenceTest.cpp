// The paper's numbers as data (Sa et al. 2017): what `peduncle reproduce` compares with.

#include <gtest/gtest.h>

#include "peduncle/core/eval/PaperReference.h"

using namespace peduncle;

namespace {

TEST(PaperReference, HoldsThePapersNumbers) {
  const auto& ref = core::paperReference();
  EXPECT_EQ(ref.selectionKernel, core::Kernel::Rbf);
  EXPECT_EQ(ref.selectionGamma, 0.01);
  EXPECT_EQ(ref.selectionC, 100);
  EXPECT_EQ(ref.selectionAuc.text, "0.971");
  ASSERT_NE(ref.aucOf("all"), nullptr);
  EXPECT_EQ(ref.aucOf("all")->text, "0.71");
  EXPECT_TRUE(ref.aucOf("trip2")->agrees(0.6, 0));
  EXPECT_FALSE(ref.aucOf("trip2")->agrees(0.5, 0.01));
  EXPECT_EQ(ref.aucOf("green")->low, 0.52);
  EXPECT_FALSE(ref.aucOf("red")->numeric());  // "high": described, not measured
  EXPECT_EQ(ref.aucOf("cloud7"), nullptr);
  EXPECT_EQ(ref.predictPoints, 6094u);
  // Tables I-III: 72 clouds per split, 28 from trip 1 and 44 from trip 2.
  for (const char* split : {"50-50", "79-21"}) {
    int trip1 = 0, trip2 = 0;
    for (const auto& n : ref.splitCounts)
      if (n.split == split)
        (n.trip == 1 ? trip1 : trip2) += n.total();
    EXPECT_EQ(trip1, 28) << split;
    EXPECT_EQ(trip2, 44) << split;
  }
}

}  // namespace
