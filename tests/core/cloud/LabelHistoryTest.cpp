// Guards against undo or redo that does not restore the labels exactly, locked classes that
// change, no-op strokes recorded as steps, and an unbounded history.
#include <gtest/gtest.h>

#include "peduncle/core/cloud/LabelHistory.h"
#include "peduncle/core/cloud/LabelSchema.h"

using namespace peduncle;

namespace {

TEST(LabelHistory, UndoRestoresExactlyAndRedoReapplies) {
  std::vector<uint32_t> labels = {0, 1, 2, 3, 0, 1, 2, 3};
  const auto original = labels;
  core::LabelHistory h;
  EXPECT_EQ(h.apply(labels, {0, 1, 4, 5}, core::kPeduncle), 4u);
  EXPECT_EQ(labels, (std::vector<uint32_t>{2, 2, 2, 3, 2, 2, 2, 3}));
  const auto afterFirst = labels;
  EXPECT_EQ(h.apply(labels, {2, 3}, core::kUnlabelled), 2u);
  EXPECT_EQ(h.undo(labels), (std::vector<uint32_t>{2, 3}));
  EXPECT_EQ(labels, afterFirst);
  h.undo(labels);
  EXPECT_EQ(labels, original);
  EXPECT_FALSE(h.canUndo());
  h.redo(labels);
  EXPECT_EQ(labels, afterFirst);
  h.redo(labels);
  EXPECT_EQ(labels[2], 0u);
  EXPECT_FALSE(h.canRedo());
}

TEST(LabelHistory, LockedClassesStayAndNoOpStrokesAreNotRecorded) {
  std::vector<uint32_t> labels = {1, 1, 3, 0};
  core::LabelHistory h;
  EXPECT_EQ(h.apply(labels, {0, 1, 2, 3}, core::kPeduncle, {core::kPepper}), 2u);
  EXPECT_EQ(labels, (std::vector<uint32_t>{1, 1, 2, 2}));
  EXPECT_EQ(h.apply(labels, {2, 3}, core::kPeduncle), 0u);  // already peduncle
  EXPECT_EQ(h.undoSteps(), 1u);
}

TEST(LabelHistory, NewStrokeClearsRedoAndMemoryIsBounded) {
  std::vector<uint32_t> labels(100000, 0);
  core::LabelHistory h(1u << 20);  // 1 MiB
  std::vector<uint32_t> all(labels.size());
  for (uint32_t i = 0; i < all.size(); ++i)
    all[i] = i;
  for (int k = 0; k < 20; ++k)
    h.apply(labels, all, static_cast<uint32_t>(1 + k % 3));
  EXPECT_LE(h.bytes(), 1u << 20);
  EXPECT_GE(h.undoSteps(), 1u);
  EXPECT_LT(h.undoSteps(), 20u);
  h.undo(labels);
  EXPECT_TRUE(h.canRedo());
  h.apply(labels, {0}, 3);
  EXPECT_FALSE(h.canRedo());
}

TEST(LabelHistory, PerPointRelabelIsOneStep) {
  std::vector<uint32_t> labels = {0, 0, 0};
  core::LabelHistory h;
  EXPECT_EQ(h.applyEach(labels, {0, 2}, {1, 3}), 2u);
  EXPECT_EQ(labels, (std::vector<uint32_t>{1, 0, 3}));
  h.undo(labels);
  EXPECT_EQ(labels, (std::vector<uint32_t>{0, 0, 0}));
  h.redo(labels);
  EXPECT_EQ(labels, (std::vector<uint32_t>{1, 0, 3}));
}

}  // namespace
