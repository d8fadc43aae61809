// Message rate of one input, from its receipt times on the steady clock.
#pragma once

#include <ros/time.h>

#include <deque>

namespace iwander_cbmpc {
namespace ros_node {

class RateMeter {
 public:
  void tick(const ros::SteadyTime& t) {
    times_.push_back(t);
    while (times_.size() > kWindow) times_.pop_front();
  }

  /// Messages per second over the last kWindow receipts; 0 if none came in the last second.
  double rate(const ros::SteadyTime& now) const {
    if (times_.size() < 2 || (now - times_.back()).toSec() > 1.0) return 0.0;
    const double span = (times_.back() - times_.front()).toSec();
    return span > 0.0 ? (times_.size() - 1) / span : 0.0;
  }

 private:
  static constexpr std::size_t kWindow = 50;
  std::deque<ros::SteadyTime> times_;
};

}  // namespace ros_node
}  // namespace iwander_cbmpc
