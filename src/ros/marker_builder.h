// RViz markers of one control period, in the base frame, drawn so that a person who has never
// read the paper can say which face holds the walker, where it will be in a second, and why it
// slowed (README "What RViz shows" has the legend):
//   footprint_faces  each face coloured by its barrier value h_j, the distance to the nearest
//                    point it holds (the face the plan's first step imposes on the point), on a
//                    fixed scale: red at the point's floor (ocp.safety_margin), yellow halfway,
//                    green at floor + input_limit.x / cbf_rate (beyond it the face's CBF cannot
//                    limit any speed the walker can drive); grey and thin when it holds nothing
//   ocp_points       the points the OCP used (magenta), distinct from the fused cloud
//   reference        the admittance reference's path over the horizon (orange line)
//   predicted        the plan's path (cyan line) and ghosts of the footprint at 0.5, 1, 1.5
//                    and 2 s along it, fading
//   force            the user's force (blue arrow, 2 cm per N) from behind the back face, so
//                    that it does not cover the paths
//   status           labelled text beside the walker's left face: action and outcome, the
//                    command (speed m/s, yaw rate rad/s), the nearest point seen (m) and slack;
//                    "n/a" until the first plan
// Every marker has a unique (ns, id), a lifetime and a valid quaternion, so stale markers vanish
// when the node stops.
#pragma once

#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <string>

#include "iwander_cbmpc/core/cbmpc_controller.h"
#include "iwander_cbmpc/core/input_watchdog.h"

namespace iwander_cbmpc {
namespace ros_node {

struct MarkerInputs {
  const StepResult* result = nullptr;   ///< the plan in force; null for the AC or braking
  const PointList* obstacles = nullptr;
  Wrench wrench = Wrench::Zero();
  Input command = Input::Zero();
  SafetyDecision decision;
  const char* outcome = "";             ///< the period's outcome (supervisor::toString)
};

/// The face colour scale: red at h <= floor, yellow at (floor + top) / 2, green at h >= top.
std_msgs::ColorRGBA faceColour(double h, double floor, double top);

/// Per face, the smallest h_j of the points it holds: the face imposed at the plan's first step
/// (result->active_faces[i], k = 0) or, without a plan, the separating face of each point;
/// +infinity for a face that holds none.
std::array<double, 4> heldFaceValues(const FootprintSettings& footprint, const StepResult* result,
                                     const PointList* obstacles);

class MarkerBuilder {
 public:
  MarkerBuilder(const CbmpcSettings& settings, std::string frame, double lifetime_s);

  const visualization_msgs::MarkerArray& build(const MarkerInputs& in, const ros::Time& stamp);

 private:
  visualization_msgs::Marker& next(const std::string& ns, int type, const ros::Time& stamp);

  FootprintSettings footprint_;
  double floor_;      ///< the scale's red end [m]
  double scale_top_;  ///< its green end [m]
  double step_s_;     ///< the plan's step T [s]
  std::string frame_;
  ros::Duration lifetime_;
  bool planned_ = false;  ///< a plan was drawn at least once
  visualization_msgs::MarkerArray array_;
  std::size_t used_ = 0;
};

}  // namespace ros_node
}  // namespace iwander_cbmpc
