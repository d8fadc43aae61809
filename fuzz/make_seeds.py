#!/usr/bin/python3
"""Writes the seed corpora of the fuzz harnesses into fuzz/corpus/<harness>/.

fuzz_ros_inputs: valid ROS 1 serializations (rospy/genpy, the same wire format as roscpp) of
two sensor_msgs/LaserScan and a geometry_msgs/WrenchStamped in the harness's layout (see
fuzz/fuzz_ros_inputs.cpp): open space, a wall ahead, a box at a corner with -Inf and NaN beams,
intensities, a 1081-beam scan pair, a wrench in the FT frame (turned, or its tf lost) and one
in an unknown frame, and each of the watchdog's cases (a stale, a never received and a blind
LiDAR, silent inputs, a stamp in the future, a wrench spike).
fuzz_capi: C-API input blobs in the layout of fuzz/fuzz_capi.cpp.

Run with Debian's interpreter (it has the ROS message modules): /usr/bin/python3 fuzz/make_seeds.py
"""
import io
import math
import os
import struct
import sys

import geometry_msgs.msg
import sensor_msgs.msg

HERE = os.path.dirname(os.path.abspath(__file__))

# robot.launch mounts (x, y, yaw) of the front-right and rear-left LiDARs.
MOUNTS = [(0.45, -0.40, -1.5707963), (-0.45, 0.40, 1.5707963)]


def serialize(msg):
    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


def ray_to_world(mount, angle, world):
    """Range along a beam of `mount` to the nearest segment of `world` (segments in the base
    frame), or +inf."""
    mx, my, yaw = mount
    dx, dy = math.cos(yaw + angle), math.sin(yaw + angle)
    best = math.inf
    for (ax, ay), (bx, by) in world:
        ex, ey = bx - ax, by - ay
        den = dx * ey - dy * ex
        if abs(den) < 1e-12:
            continue
        t = ((ax - mx) * ey - (ay - my) * ex) / den
        s = ((ax - mx) * dy - (ay - my) * dx) / den
        if t > 0 and 0 <= s <= 1:
            best = min(best, t)
    return best


def scan(lidar, world, beams=271, range_min=0.02, range_max=10.0, stamp=100.0, frame=None,
         intensities=False, edit=None):
    m = sensor_msgs.msg.LaserScan()
    m.header.seq = 7
    m.header.stamp.secs = int(stamp)
    m.header.stamp.nsecs = int((stamp - int(stamp)) * 1e9)
    m.header.frame_id = frame or ("lidar_front_right" if lidar == 0 else "lidar_rear_left")
    # 270 deg field, -90 .. +180 deg of the sensor frame (perception/scan_fusion.h).
    m.angle_min = -math.pi / 2
    m.angle_max = math.pi
    m.angle_increment = (m.angle_max - m.angle_min) / (beams - 1)
    m.time_increment = 0.025 / beams
    m.scan_time = 0.025
    m.range_min = range_min
    m.range_max = range_max
    ranges = []
    for i in range(beams):
        r = ray_to_world(MOUNTS[lidar], m.angle_min + i * m.angle_increment, world)
        ranges.append(r if r <= range_max else math.inf)
    if edit:
        edit(ranges)
    m.ranges = ranges
    m.intensities = [100.0] * beams if intensities else []
    return serialize(m)


def wrench(fx, fy, tz, frame="base_link", fz=0.0, tx=0.0, ty=0.0):
    m = geometry_msgs.msg.WrenchStamped()
    m.header.stamp.secs = 100
    m.header.frame_id = frame
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = fx, fy, fz
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = tx, ty, tz
    return serialize(m)


# Flags of fuzz_ros_inputs.cpp.
LEGS, ODOM, FT_TF_LOST, FT_TURNED, SILENT = 1, 2, 4, 8, 16
NEVER = 255  # an age byte: never received


def ros_input(flags, periods, scan0, scan1, w, ages=(10, 10), wrench_age=5, clock=128,
              odom=None):
    """ages: per scan [ms]; wrench_age [2 ms]; clock: ROS clock minus the newest stamp,
    128 + [ms]."""
    out = bytes([flags, periods - 1, ages[0], ages[1], wrench_age, clock])
    for part in (scan0, scan1, w):
        out += struct.pack("<I", len(part)) + part
    if odom is not None:
        out += struct.pack("<3d", *odom)
    return out


def box(x0, y0, x1, y1):
    return [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))]


def ros_seeds():
    empty = []
    wall = [((1.2, -3.0), (1.2, 3.0))]
    corridor = [((-3.0, 0.75), (4.0, 0.75)), ((-3.0, -0.75), (4.0, -0.75))]
    corner_box = box(0.46, -0.70, 0.80, -0.41)  # touching the front-right corner

    def too_close(ranges):
        for i in range(0, 40):
            ranges[i] = -math.inf
        for i in range(100, 140, 3):
            ranges[i] = math.nan

    def blind(ranges):  # two beams in three NaN: below min_valid_beam_fraction
        for i in range(len(ranges)):
            if i % 3:
                ranges[i] = math.nan

    seeds = {
        "open_space_push": ros_input(0, 2, scan(0, empty), scan(1, empty), wrench(30, 0, 0)),
        "wall_ahead_ft_frame": ros_input(
            0, 3, scan(0, wall), scan(1, wall), wrench(40, 5, 2, frame="ft_sensor")),
        "ft_turned": ros_input(
            FT_TURNED, 2, scan(0, wall), scan(1, wall), wrench(40, 5, 2, frame="ft_sensor")),
        "ft_tf_lost": ros_input(
            FT_TF_LOST, 1, scan(0, wall), scan(1, wall), wrench(40, 5, 2, frame="ft_sensor")),
        "corridor_odom_legs": ros_input(
            LEGS | ODOM, 3, scan(0, corridor, intensities=True),
            scan(1, corridor, intensities=True), wrench(25, -10, 3), odom=(0.3, -0.1, 0.05)),
        "corner_box_too_close": ros_input(
            0, 2, scan(0, corner_box, edit=too_close), scan(1, corner_box), wrench(20, -30, 0)),
        "front_right_stale": ros_input(0, 2, scan(0, wall), scan(1, wall), wrench(30, -20, 1),
                                       ages=(150, 10)),
        "rear_left_never": ros_input(0, 2, scan(0, corridor), scan(1, corridor),
                                     wrench(-30, 20, -1), ages=(10, NEVER)),
        "rear_left_blind": ros_input(0, 1, scan(0, corridor), scan(1, corridor, edit=blind),
                                     wrench(-30, 20, -1)),
        "inputs_go_silent": ros_input(SILENT, 3, scan(0, wall), scan(1, wall), wrench(30, 0, 0)),
        "stamp_in_future": ros_input(0, 1, scan(0, wall), scan(1, wall), wrench(30, 0, 0),
                                     clock=128 - 80),
        "wrench_spike": ros_input(0, 2, scan(0, wall), scan(1, wall), wrench(450, 0, 0)),
        "unknown_wrench_frame": ros_input(0, 2, scan(0, wall), scan(1, wall),
                                          wrench(30, 0, 0, frame="somewhere")),
        "beams_1081": ros_input(0, 1, scan(0, corridor + wall, beams=1081),
                                scan(1, corridor + wall, beams=1081), wrench(35, 0, 0)),
    }
    return seeds


# ---- C API blobs (fuzz/fuzz_capi.cpp) ------------------------------------------------------
def typical():
    return bytes([0])


def exact(v):
    return bytes([14]) + struct.pack("<d", v)


def special(tag):
    return bytes([tag])


def integer(v):
    return bytes([7]) + struct.pack("<i", v)


def size(v):
    """A struct_size value, raw (Reader::size)."""
    return bytes([7]) + struct.pack("<Q", v)


def calls(message_size, count):
    """The message buffer size byte and the call count byte (1 + b % 4 calls)."""
    return bytes([message_size, count - 1])


def step_call(flags, wrench_xyz, velocity, points):
    out = bytes([flags])
    for v in list(wrench_xyz) + list(velocity):
        out += exact(v)
    out += bytes([len(points)])
    for x, y in points:
        out += exact(x) + exact(y)
    return out


# Field bits of fuzz_capi.cpp overrideSettings(): the members of cbmpc_settings after
# struct_size, in declaration order (bits 0 .. 31), then struct_size (bit 32).
FIELDS = ["admittance_mass", "admittance_damping", "footprint_half_length",
          "footprint_half_width", "horizon_steps", "step_time", "weight_tracking",
          "weight_effort", "weight_jerk", "cbf_rate", "input_limit", "slack_weight_linear",
          "slack_weight_quadratic", "max_obstacles", "safety_margin", "row_face",
          "corner_face_margin", "near_end_beam_angle", "effort_term", "jerk_term", "yaw_band",
          "inner_constraint_tolerance", "constraint_backoff", "feasibility_tolerance",
          "relative_cost_tolerance", "max_inner_iterations", "max_outer_iterations",
          "max_solve_time", "working_set_margin", "bound_activation_ratio",
          "braking_deceleration", "braking_jerk", "struct_size"]
assert len(FIELDS) == 33 and FIELDS.index("struct_size") == 32

# sizeof(cbmpc_settings) of cbmpc.h 0.2.0 (no struct_size; test_capi_contract's
# cbmpc_settings_v0_2) on x86_64.
SETTINGS_V0_2_SIZE = 344


def settings(overrides):
    """overrides: {field: encoded bytes}; the payload is in bit order."""
    unknown = set(overrides) - set(FIELDS)
    assert not unknown, unknown
    mask = 0
    payload = b""
    for i, name in enumerate(FIELDS):
        if name in overrides:
            mask |= 1 << i
            payload += overrides[name]
    return struct.pack("<Q", mask) + payload


def capi_seeds():
    wall = [(1.0, y / 10.0) for y in range(-5, 6, 2)]
    corner = [(0.46, -0.41), (0.5, -0.45), (0.47, -0.6)]
    seeds = {
        "defaults_free_push": settings({}) + calls(64, 1) +
        step_call(0, (40, 0, 0), (0, 0, 0), []),
        "defaults_wall_three_steps": settings({}) + calls(64, 3) +
        step_call(0, (40, 0, 0), (0.5, 0, 0), wall) +
        step_call(0, (40, 5, 1), (0.6, 0, 0), wall) +
        step_call(0, (0, 0, 0), (0.4, 0, 0), wall),
        "small_horizon_corner": settings({
            "horizon_steps": integer(8),
            "max_obstacles": integer(4),
            "step_time": exact(0.05),
        }) + calls(32, 2) +
        step_call(0, (20, -30, 2), (0.2, -0.3, 0.1), corner) +
        step_call(0, (20, -30, 2), (0.2, -0.3, 0.1), corner[:2]),
        "too_many_points_then_null": settings({"max_obstacles": integer(2)}) + calls(16, 3) +
        step_call(0, (40, 0, 0), (0.5, 0, 0), wall[:2]) +
        step_call(3 << 1, (40, 0, 0), (0.5, 0, 0), wall[:3]) +
        step_call(1 << 1, (40, 0, 0), (0.5, 0, 0), []),
        "non_finite_input_brakes": settings({}) + calls(64, 3) +
        step_call(0, (60, 0, 0), (1.0, 0, 0), []) +
        step_call(0, (math.nan, 0, 0), (0.5, 0, 0), []) +
        step_call(0, (40, 0, 0), (math.inf, 0, 0), []),
        "invalid_mass_nan": settings({"admittance_mass": special(1) + typical() + typical()}) +
        calls(40, 1),
        "invalid_horizon_and_solve_time": settings({
            "horizon_steps": integer(201),
            "max_solve_time": exact(-1.0),
        }) + calls(0, 1),
        "solve_problem": settings({"horizon_steps": integer(5)}) + calls(64, 2) +
        step_call(4 << 1, (0, 0, 0), (0, 0, 0), [(1.0, 0.0)]) +
        b"".join(exact(0.05 * k) + exact(0.0) + exact(0.0) for k in range(6)) +
        b"".join(exact(0.1) + exact(0.0) + exact(0.0) for k in range(5)) +
        exact(0.2) + exact(0.0) + exact(0.0) + exact(0.1) + exact(0.0) + exact(0.0) +
        step_call(0, (40, 0, 0), (0.3, 0, 0), [(1.0, 0.0)]),
        # Braking after slowing down, with a tiny (valid) jerk limit: a per-term release-loss
        # sum in braking.cpp would run |a| / (jerk T) terms, forever below rounding.
        "tiny_braking_jerk": settings({
            "braking_jerk": exact(1e-20) + exact(1e-20) + exact(1e-20),
        }) + calls(64, 4) +
        step_call(0, (60, 0, 0), (0, 0, 0), []) +
        step_call(0, (60, 0, 0), (0.2, 0, 0), []) +
        step_call(0, (-150, 0, 0), (0.4, 0, 0), []) +
        step_call(0, (math.nan, 0, 0), (0.2, 0, 0), []),
        "reset_between_steps": settings({"horizon_steps": integer(10)}) + calls(64, 2) +
        step_call(0, (40, 0, 0), (0.5, 0, 0), wall) + step_call(1, (40, 0, 0), (0.0, 0, 0), wall),
        # The literal cost terms of Eq. 3, the yaw band off and the widest near-end beam, at a
        # corner (the settings added in 1.0).
        "absolute_terms_corner": settings({
            "horizon_steps": integer(10),
            "near_end_beam_angle": exact(math.pi / 4),
            "effort_term": integer(0),
            "jerk_term": integer(0),
            "yaw_band": exact(-1.0),
        }) + calls(64, 2) +
        step_call(0, (20, -30, 2), (0.2, -0.3, 0.1), corner) +
        step_call(0, (30, 0, 0), (0.3, 0, 0), wall),
        # Enum members outside their values, a beam angle beyond pi/4 and a NaN yaw band.
        "invalid_new_fields": settings({
            "row_face": integer(2),
            "effort_term": integer(-1),
            "jerk_term": integer(1 << 30),
            "near_end_beam_angle": exact(1.0),
            "yaw_band": special(1),
        }) + calls(80, 1),
        # A program built against cbmpc.h 0.2: struct_size is the old struct's size.
        "abi_struct_size_v0_2": settings({"struct_size": size(SETTINGS_V0_2_SIZE)}) +
        calls(80, 1),
        # struct_size 0 (a caller that never called cbmpc_default_settings) and an invalid
        # field: the size wins.
        "abi_struct_size_zero_and_invalid_mass": settings({
            "admittance_mass": special(1) + typical() + typical(),
            "struct_size": bytes([1]),
        }) + calls(80, 1),
    }
    return seeds


def write(harness, seeds):
    folder = os.path.join(HERE, "corpus", harness)
    os.makedirs(folder, exist_ok=True)
    for name, data in seeds.items():
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)
    print(f"{harness}: {len(seeds)} seeds in {folder}")


def main():
    write("fuzz_ros_inputs", ros_seeds())
    write("fuzz_capi", capi_seeds())
    return 0


if __name__ == "__main__":
    sys.exit(main())
