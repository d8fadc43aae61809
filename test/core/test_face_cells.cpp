// The solver's working-set grid (core/solver/face_cells.h): cells, clearing, and the
// propagation of a point's re-facing to its later steps.
#include <gtest/gtest.h>

#include "iwander_cbmpc/core/solver/face_cells.h"

using iwander_cbmpc::FaceCells;

TEST(FaceCells, IndexIsStepMajor) {
  const FaceCells cells(5, 3);
  EXPECT_EQ(cells.index(0, 0), 0u);
  EXPECT_EQ(cells.index(0, 2), 2u);
  EXPECT_EQ(cells.index(1, 0), 3u);
  EXPECT_EQ(cells.index(4, 2), 14u);
}

TEST(FaceCells, ClearEmptiesMaskHistoryAndForced) {
  FaceCells cells(2, 2);
  cells.mask(cells.index(1, 1)) = 0b0101;
  cells.history(cells.index(1, 1)) = 0b0111;
  cells.forced(cells.index(0, 1)) = 1;
  cells.clear();
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_EQ(cells.mask(c), 0);
    EXPECT_EQ(cells.history(c), 0);
    EXPECT_EQ(cells.forced(c), 0);
  }
}

TEST(FaceCells, ARefacingReachesTheLaterStepsThatStillHadTheOldFace) {
  // Point 0 goes from the front face (bit 0) to the left face (bit 2) at step 1; steps 2 and 4
  // still had the front face, step 3 had another face, step 0 is before the change.
  FaceCells cells(5, 2);
  const std::uint8_t front = 1u << 0, left = 1u << 2, back = 1u << 1;
  for (int k = 0; k < 5; ++k) {
    cells.mask(cells.index(k, 0)) = front;
    cells.history(cells.index(k, 0)) = front;
  }
  cells.mask(cells.index(3, 0)) = back;
  cells.mask(cells.index(2, 1)) = front;  // point 1: not re-faced
  cells.beginRound();
  cells.mask(cells.index(1, 0)) = left;
  cells.noteRefacing(0, 1, front, left);
  cells.noteRefacing(0, 3, back, front);  // a second change of the same point: not kept
  cells.propagateRefacing(2);
  EXPECT_EQ(cells.mask(cells.index(0, 0)), front);
  EXPECT_EQ(cells.mask(cells.index(2, 0)), left);
  EXPECT_EQ(cells.mask(cells.index(3, 0)), back);
  EXPECT_EQ(cells.mask(cells.index(4, 0)), left);
  EXPECT_EQ(cells.history(cells.index(4, 0)), front | left);
  EXPECT_EQ(cells.mask(cells.index(2, 1)), front);
  // A new round forgets the noted change.
  cells.beginRound();
  cells.mask(cells.index(4, 0)) = front;
  cells.propagateRefacing(2);
  EXPECT_EQ(cells.mask(cells.index(4, 0)), front);
}
