#include "iwander_cbmpc/core/solver/face_cells.h"

#include <algorithm>

namespace iwander_cbmpc {

FaceCells::FaceCells(int horizon, int max_points) : horizon_(horizon), max_points_(max_points) {
  const std::size_t cells = static_cast<std::size_t>(horizon) * static_cast<std::size_t>(max_points);
  mask_.assign(cells, 0);
  history_.assign(cells, 0);
  forced_.assign(cells, 0);
  reface_step_.assign(static_cast<std::size_t>(max_points), -1);
  reface_from_.assign(static_cast<std::size_t>(max_points), 0);
  reface_to_.assign(static_cast<std::size_t>(max_points), 0);
}

void FaceCells::clear() {
  std::fill(mask_.begin(), mask_.end(), 0);
  std::fill(history_.begin(), history_.end(), 0);
  std::fill(forced_.begin(), forced_.end(), 0);
}

void FaceCells::beginRound() { std::fill(reface_step_.begin(), reface_step_.end(), -1); }

void FaceCells::noteRefacing(int point, int k, std::uint8_t from, std::uint8_t to) {
  const auto i = static_cast<std::size_t>(point);
  if (reface_step_[i] >= 0) return;
  reface_step_[i] = k;
  reface_from_[i] = from;
  reface_to_[i] = to;
}

void FaceCells::propagateRefacing(int points) {
  for (int i = 0; i < points; ++i) {
    const auto p = static_cast<std::size_t>(i);
    if (reface_step_[p] < 0) continue;
    for (int k = reface_step_[p] + 1; k < horizon_; ++k) {
      std::uint8_t& m = mask_[index(k, i)];
      if (m != reface_from_[p]) continue;
      m = reface_to_[p];
      history_[index(k, i)] = static_cast<std::uint8_t>(history_[index(k, i)] | m);
    }
  }
}

}  // namespace iwander_cbmpc
