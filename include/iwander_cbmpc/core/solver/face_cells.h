// Steps 2 and 3 of the working-set SLSQP solver (slsqp_ocp_solver.cpp): the working set as a
// grid of cells, one per (step k, obstacle point i), each holding the faces its CBF row takes
// inside SLSQP (a bit mask over the four faces; 0: the cell is not in the working set), the
// faces it has ever taken during this solve, and whether it must enter SLSQP whatever the hull
// pruning says.
//
// A point that changes face at step k moves round the footprint along the plan: at the next
// run the plan shifts and the same change shows at step k + 1, costing one SLSQP run per step
// (a walker pressed into a corner would re-face its corner points one step per run for the
// whole horizon). So the first re-facing of a point in a round is noted, and
// propagateRefacing() gives its later steps that still had the old faces the new ones at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace iwander_cbmpc {

class FaceCells {
 public:
  FaceCells(int horizon, int max_points);

  std::size_t index(int k, int point) const {
    return static_cast<std::size_t>(k) * static_cast<std::size_t>(max_points_) +
           static_cast<std::size_t>(point);
  }

  /// Every cell out of the working set, no history, nothing forced.
  void clear();

  std::uint8_t& mask(std::size_t cell) { return mask_[cell]; }
  std::uint8_t mask(std::size_t cell) const { return mask_[cell]; }
  std::uint8_t& history(std::size_t cell) { return history_[cell]; }
  std::uint8_t& forced(std::size_t cell) { return forced_[cell]; }
  std::uint8_t forced(std::size_t cell) const { return forced_[cell]; }

  /// Forgets the re-facings noted in the previous round.
  void beginRound();
  /// Notes that `point` changed its faces at step k from `from` to `to`; only the first such
  /// change of a point in a round is kept.
  void noteRefacing(int point, int k, std::uint8_t from, std::uint8_t to);
  /// For each of the first `points` points re-faced this round at step k, every later step
  /// whose cell still has exactly the old faces takes the new ones (and adds them to its
  /// history).
  void propagateRefacing(int points);

 private:
  int horizon_;
  int max_points_;
  std::vector<std::uint8_t> mask_;
  std::vector<std::uint8_t> history_;
  std::vector<std::uint8_t> forced_;
  std::vector<int> reface_step_;           ///< per point: first step re-faced this round, or -1
  std::vector<std::uint8_t> reface_from_;  ///< per point: its faces before that
  std::vector<std::uint8_t> reface_to_;    ///< per point: its faces after that
};

}  // namespace iwander_cbmpc
