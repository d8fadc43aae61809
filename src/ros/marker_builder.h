// RViz markers of one control step, in the base frame: the footprint with its four faces (faces
// active for some point highlighted green), the obstacle points used (grey), the admittance
// reference (red), the predicted trajectory (green), the user's force (arrow) and a text with
// the outcome, slack and clearance. Every marker has a unique (ns, id), a lifetime and a valid
// quaternion, so stale markers vanish when the node stops.
#pragma once

#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/input_watchdog.h"

namespace iwander_cbmpc {
namespace ros_node {

struct MarkerInputs {
  const StepResult* result = nullptr;   ///< null for the admittance baseline or braking
  const PointList* obstacles = nullptr;
  Wrench wrench = Wrench::Zero();
  Input command = Input::Zero();
  SafetyDecision decision;
};

class MarkerBuilder {
 public:
  MarkerBuilder(const FootprintSettings& footprint, std::string frame, double lifetime_s);

  const visualization_msgs::MarkerArray& build(const MarkerInputs& in, const ros::Time& stamp);

 private:
  visualization_msgs::Marker& next(const std::string& ns, int type, const ros::Time& stamp);

  FootprintSettings footprint_;
  std::string frame_;
  ros::Duration lifetime_;
  visualization_msgs::MarkerArray array_;
  std::size_t used_ = 0;
};

}  // namespace ros_node
}  // namespace iwander_cbmpc
