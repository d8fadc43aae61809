// Links the installed core library and runs one step.
#include <cstdio>

#include "iwander_cbmpc/core/cbmpc_controller.h"

int main() {
  iwander_cbmpc::CbmpcController controller{iwander_cbmpc::CbmpcSettings()};
  iwander_cbmpc::StepInput input;
  input.wrench = iwander_cbmpc::Wrench(20.0, 0.0, 0.0);
  const auto& result = controller.step(input);
  std::printf("consumer_cpp: %s, vx %.4f m/s\n", iwander_cbmpc::toString(result.outcome),
              result.command.x());
  return result.outcome == iwander_cbmpc::StepOutcome::kSolved && result.command.x() > 0.0 ? 0 : 1;
}
