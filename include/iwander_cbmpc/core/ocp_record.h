// One OCP instance as the controller handed it to its solver (data and warm start), written as
// text so that a step that failed in a closed loop can be solved again alone: by a test that
// pins the failure's mechanism, or by a person with a debugger. Numbers are written with 17
// significant digits, so a record read back is the same instance bit for bit.
//
//   cbmpc-ocp-record 3
//   horizon N
//   reference   N+1 lines: x y theta
//   previous_input vx vy wz
//   previous_input2 vx vy wz
//   row_face largest_value|largest_row
//   effort_term absolute|reference_deviation
//   jerk_term absolute|reference_deviation
//   yaw_band B
//   yaw_rate_reference  N numbers on one line
//   reference_inputs M  then M lines: vx vy wz   (M = 0 or N)
//   obstacles P  then P lines: x y floor kind   (kind: 0 sample, 1 too-close near end, 2 side
//                             surface; version 2: 0|1 only; version 1: x y floor, no kind)
//   warm  N lines: vx vy wz
//   end
//
// A record holds the instance only; the settings (weights, limits, solver options) are the
// caller's, so a test states them next to the record it reads.
#pragma once

#include <iosfwd>
#include <string>

#include "iwander_cbmpc/core/ocp_model.h"

namespace iwander_cbmpc {

struct OcpRecord {
  OcpData data;
  InputSequence warm;
};

/// Writes `data` and `warm` in the format above.
void writeOcpRecord(std::ostream& out, const OcpData& data, const InputSequence& warm);

/// Reads one record; false with `error` set on a malformed or truncated one (nothing is
/// guessed: every key must be present, in order, with finite numbers).
bool readOcpRecord(std::istream& in, OcpRecord& record, std::string& error);

}  // namespace iwander_cbmpc
