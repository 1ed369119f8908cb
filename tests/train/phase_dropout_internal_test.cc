// Phase dropout: the share of rows, only the phase columns, the same rows again on a resumed run.
// (An "internal" test: it includes the private code of src/train.)
#include <gtest/gtest.h>

#include <vector>

#include "phase_dropout.h"

namespace mib::train {
namespace {

constexpr int kColumns = 10, kBegin = 6, kEnd = 9;

std::vector<float> ones(int rows) {
  return std::vector<float>(static_cast<size_t>(rows * kColumns), 1.0f);
}

TEST(PhaseDropout, ZeroesOnlyThePhaseColumnsOfAboutTheShare) {
  const int rows = 20000;
  std::vector<float> x = ones(rows);
  const int dropped = drop_phase_rows(0.3, 23456, 4, 17, rows, kColumns, kBegin, kEnd, x.data());
  EXPECT_NEAR(dropped / static_cast<double>(rows), 0.3, 0.015);
  int zero_rows = 0;
  for (int i = 0; i < rows; ++i) {
    const float* row = x.data() + i * kColumns;
    const bool zeroed = row[kBegin] == 0.0f;
    zero_rows += zeroed;
    for (int c = 0; c < kColumns; ++c) {
      const bool phase = c >= kBegin && c < kEnd;
      EXPECT_EQ(row[c], phase && zeroed ? 0.0f : 1.0f) << "row " << i << " column " << c;
    }
  }
  EXPECT_EQ(zero_rows, dropped);
}

TEST(PhaseDropout, SameRowsForTheSameBatchOtherRowsForAnother) {
  std::vector<float> a = ones(256), b = ones(256), c = ones(256);
  drop_phase_rows(0.5, 1, 2, 3, 256, kColumns, kBegin, kEnd, a.data());
  drop_phase_rows(0.5, 1, 2, 3, 256, kColumns, kBegin, kEnd, b.data());
  drop_phase_rows(0.5, 1, 2, 4, 256, kColumns, kBegin, kEnd, c.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(PhaseDropout, NoneAllAndEmptyBlock) {
  std::vector<float> x = ones(64);
  EXPECT_EQ(drop_phase_rows(0.0, 1, 0, 0, 64, kColumns, kBegin, kEnd, x.data()), 0);
  EXPECT_EQ(x, ones(64));
  EXPECT_EQ(drop_phase_rows(1.0, 1, 0, 0, 64, kColumns, kBegin, kBegin, x.data()), 0);
  EXPECT_EQ(drop_phase_rows(1.0, 1, 0, 0, 64, kColumns, kBegin, kEnd, x.data()), 64);
}

}  // namespace
}  // namespace mib::train
