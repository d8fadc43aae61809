// A test double for fault injection: the real SLSQP solver, whose every answer is turned into a
// numerical failure while `*fail` is set (so the controller's fallback and the supervisor's brake
// can be watched in closed loop, the rest of the time solving as on the walker).
#pragma once

#include <memory>

#include "iwander_cbmpc/core/ocp_model.h"
#include "iwander_cbmpc/core/ocp_solver.h"
#include "iwander_cbmpc/core/settings.h"

namespace iwander_cbmpc {
namespace testing_support {

class FailingWhileFlagged final : public OcpSolver {
 public:
  FailingWhileFlagged(const CbmpcSettings& s, const bool* fail)
      : real_(makeSlsqpSolver(OcpModel(s.ocp, s.footprint), s.solver, s.ocp.max_obstacles)),
        fail_(fail) {}
  void solve(const OcpData& data, const InputSequence& warm, OcpSolution& sol) override {
    real_->solve(data, warm, sol);
    if (*fail_) {
      sol.status = SolveStatus::kNumericalFailure;
      sol.message = "injected failure";
    }
  }

 private:
  std::unique_ptr<OcpSolver> real_;
  const bool* fail_;
};

}  // namespace testing_support
}  // namespace iwander_cbmpc
