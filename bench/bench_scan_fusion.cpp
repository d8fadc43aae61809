// cbmpc_bench_scan_fusion [--iterations N]
//
// Time of one control period of the scan fusion: clear(), addScan() for both LiDARs, obstacles().
// The scans are the paper's setup (front-right and rear-left corners, 1081 beams of 0.25 deg
// over -90 .. +180 deg, 5 m) ray-cast once in a corridor 1.3 m wide with a doorway, a box in the
// way and an open end (+Inf beams), with NaN beams (a dark patch and scattered dropouts) and a
// few -Inf beams. Prints median, p90, p99 and max [ms] over N iterations (default 5000) after
// 200 warm-up iterations, single threaded: wall-clock time (what the control period sees) and
// this thread's CPU time (the same without the time the scheduler gave to other processes, so a
// tail caused by a loaded machine can be told from one caused by the fusion).
// Then the stopping guard of the same period (surfacePoints() and stoppableFraction()) on the
// same points for a few commands: straight on, diagonal and turning at the input limits, a
// cruise, a slide toward a wall and backing away; per command the fraction it lets through and
// median, p99 and max [ms].
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <vector>

#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/percentile.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/supervisor/stopping_guard.h"
#include "../tools/command_line.h"

namespace {

using namespace iwander_cbmpc;
using perception::LaserScan;
using perception::MountPose;

constexpr double kPi = 3.14159265358979323846;

struct Segment {
  Point2 a, b;
};

// Distance along the unit ray (origin o, direction d) to the nearest segment; +Inf if none.
double rayCast(const Point2& o, const Point2& d, const std::vector<Segment>& world) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : world) {
    const Point2 e = s.b - s.a;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-12) continue;  // parallel
    const Point2 w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / denom;  // along the ray
    const double u = (w.x() * d.y() - w.y() * d.x()) / denom;  // along the segment
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

LaserScan castScan(const MountPose& mount, const std::vector<Segment>& world, int seed) {
  LaserScan scan;
  scan.angle_min = -kPi / 2;
  scan.angle_max = kPi;
  scan.angle_increment = 0.25 * kPi / 180.0;
  scan.range_min = 0.02;
  scan.range_max = 5.0;
  scan.scan_time = 0.025;
  scan.time_increment = scan.scan_time / 1440.0;
  scan.stamp_s = 1234.5;
  const int beams = 1081;
  scan.ranges.resize(beams);
  scan.intensities.assign(beams, 1000.0f);
  const Point2 origin(mount.x, mount.y);
  for (int i = 0; i < beams; ++i) {
    const double angle = mount.yaw + scan.angle_min + i * scan.angle_increment;
    const double r = rayCast(origin, Point2(std::cos(angle), std::sin(angle)), world);
    scan.ranges[i] = r > scan.range_max ? std::numeric_limits<float>::infinity()
                                        : static_cast<float>(r);
    const bool dark_patch = i >= 400 + seed && i < 430 + seed;
    const bool dropout = (i + seed) % 53 == 0;
    if (dark_patch || dropout) scan.ranges[i] = std::numeric_limits<float>::quiet_NaN();
    if (i == 700 + seed || i == 701 + seed || i == 900) {
      scan.ranges[i] = -std::numeric_limits<float>::infinity();
    }
  }
  return scan;
}

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

constexpr const char* kUsage =
    "usage: cbmpc_bench_scan_fusion [--iterations N>0]\n"
    "Time of one control period of the scan fusion (clear, addScan for both LiDARs,\n"
    "obstacles) on the paper's two 1081-beam scans of a corridor with NaN and Inf beams.\n"
    "Prints median, p90, p99 and max [ms] over N iterations (default 5000) after 200 warm-up\n"
    "iterations, single threaded: wall-clock time and this thread's CPU time.\n";

}  // namespace

int main(int argc, char** argv) {
  int iterations = 5000;
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--iterations") == 0 && i + 1 < argc) {
      iterations = std::atoi(argv[++i]);
    } else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (iterations < 1) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  // Walker at the origin facing +x. Corridor walls at y = +-0.65 from x = -2.5 to 8 (the far
  // end is beyond 5 m: no return), a doorway in the left wall, a box in the way on the right.
  const std::vector<Segment> world = {
      {Point2(-2.5, -0.65), Point2(8.0, -0.65)},  {Point2(-2.5, 0.65), Point2(1.5, 0.65)},
      {Point2(2.5, 0.65), Point2(8.0, 0.65)},     {Point2(-2.5, -0.65), Point2(-2.5, 0.65)},
      {Point2(2.0, -0.65), Point2(2.0, -0.25)},   {Point2(2.0, -0.25), Point2(2.4, -0.25)},
      {Point2(2.4, -0.25), Point2(2.4, -0.65)},
  };
  const MountPose front_right{0.45, -0.40, 0.30, -kPi / 2};
  const MountPose rear_left{-0.45, 0.40, 0.30, kPi / 2};
  const LaserScan front = castScan(front_right, world, 0);
  const LaserScan rear = castScan(rear_left, world, 17);

  perception::FusionSettings settings;
  // The frame struts next to each sensor, inside the footprint (the fusion rejects a box that
  // reaches outside it: it would hide the world next to the walker).
  settings.self_hit_boxes.push_back({{0.35, -0.40, 0.0}, {0.45, -0.30, 1.2}});
  settings.self_hit_boxes.push_back({{-0.45, 0.30, 0.0}, {-0.35, 0.40, 1.2}});
  perception::ScanFusion fusion(settings);

  std::vector<double> ms, cpu_ms;
  ms.reserve(static_cast<std::size_t>(iterations));
  cpu_ms.reserve(static_cast<std::size_t>(iterations));
  double sink = 0.0;
  const int warm_up = 200;
  for (int k = 0; k < warm_up + iterations; ++k) {
    const double cpu_start = threadCpuMs();
    const auto start = std::chrono::steady_clock::now();
    fusion.clear();
    const auto e1 = fusion.addScan(front, front_right);
    const auto e2 = fusion.addScan(rear, rear_left);
    const PointList& obstacles = fusion.obstacles();
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = threadCpuMs();
    if (e1 != perception::ScanError::kOk || e2 != perception::ScanError::kOk) {
      std::fprintf(stderr, "scan rejected: %s / %s\n", toString(e1), toString(e2));
      return 1;
    }
    sink += obstacles.empty() ? 0.0 : obstacles[0].x();
    if (k >= warm_up) {
      ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
      cpu_ms.push_back(cpu_stop - cpu_start);
    }
  }
  const auto& c = fusion.counters();
  std::printf("scan fusion: 2 scans x 1081 beams, %zu fused points, %zu obstacles "
              "(nearest %.3f m), per scan %llu NaN / %llu +Inf / %llu -Inf beams\n",
              fusion.fused().size(), fusion.obstacles().size(),
              FootprintCbf(settings.footprint).clearance(fusion.obstacles().front()),
              static_cast<unsigned long long>(c.invalid / c.scans_accepted),
              static_cast<unsigned long long>(c.no_return / c.scans_accepted),
              static_cast<unsigned long long>(c.too_close / c.scans_accepted));
  std::printf("iterations %d  wall: median %.4f  p90 %.4f  p99 %.4f  max %.4f ms\n", iterations,
              percentile(ms, 0.5), percentile(ms, 0.9), percentile(ms, 0.99), percentile(ms, 1.0));
  std::printf("iterations %d  cpu:  median %.4f  p90 %.4f  p99 %.4f  max %.4f ms  (sink %.1f)\n",
              iterations, percentile(cpu_ms, 0.5), percentile(cpu_ms, 0.9),
              percentile(cpu_ms, 0.99), percentile(cpu_ms, 1.0), sink);

  CbmpcSettings cbmpc;
  cbmpc.footprint = settings.footprint;
  supervisor::StoppingGuard guard(cbmpc);
  PointList surface;
  fusion.surfacePoints(surface);
  std::printf("stopping guard: %zu surface points\n", surface.size());
  const Input commands[] = {Input(1.0, 0.0, 0.0),  Input(1.0, 1.0, 1.5), Input(0.8, 0.0, 0.05),
                            Input(0.3, -0.5, -1.0), Input(-0.5, 0.0, 0.0)};
  for (const Input& u : commands) {
    std::vector<double> guard_ms;
    guard_ms.reserve(static_cast<std::size_t>(iterations));
    double fraction = 1.0;
    for (int k = 0; k < warm_up + iterations; ++k) {
      const auto start = std::chrono::steady_clock::now();
      fusion.surfacePoints(surface);
      fraction = guard.stoppableFraction(surface, u, u);  // the base cruising at u
      const auto stop = std::chrono::steady_clock::now();
      if (k >= warm_up) guard_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
    }
    std::printf("  u = (%5.2f, %5.2f, %5.2f): fraction %.4f  wall: median %.4f  p99 %.4f  max %.4f ms\n",
                u.x(), u.y(), u.z(), fraction, percentile(guard_ms, 0.5),
                percentile(guard_ms, 0.99), percentile(guard_ms, 1.0));
  }
  return 0;
}
