#!/usr/bin/env python3
"""The C API through ctypes, as a Python or MATLAB user drives it.

Usage: /usr/bin/python3 test_capi_ctypes.py /path/to/libcbmpc.so [unittest options]

Only the standard library: the structs below mirror cbmpc.h field by field, in order, so a
field added to or moved in the header without updating a binding shows up here first (the
sentinel tests catch a struct that is too small, the default values one whose fields shifted,
and cbmpc_default_settings refuses a settings struct of another size).
"""
import ctypes
import math
import sys
import unittest

if len(sys.argv) < 2:
    sys.stderr.write("usage: test_capi_ctypes.py /path/to/libcbmpc.so [unittest options]\n")
    sys.exit(2)
LIB_PATH = sys.argv.pop(1)  # unittest.main must not see the library path

c_double3 = ctypes.c_double * 3

# cbmpc_status values used here (cbmpc.h).
CBMPC_OK = 0
CBMPC_ERROR_NULL_ARGUMENT = 1
CBMPC_ERROR_INVALID_INPUT = 2
CBMPC_ERROR_ABI_MISMATCH = 8
CBMPC_ERROR_INVALID_SETTING = 9
CBMPC_OUTCOME_SOLVED = 0
CBMPC_OUTCOME_FALLBACK = 2
CBMPC_FALLBACK_NONE = 0
CBMPC_FALLBACK_INVALID_INPUT = 1
# cbmpc_row_face and cbmpc_input_penalty (int-sized enums).
CBMPC_ROW_FACE_LARGEST_ROW = 1
CBMPC_PENALTY_ABSOLUTE = 0
CBMPC_PENALTY_REFERENCE_DEVIATION = 1


class Settings(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_size_t),
        ("admittance_mass", c_double3),
        ("admittance_damping", c_double3),
        ("footprint_half_length", ctypes.c_double),
        ("footprint_half_width", ctypes.c_double),
        ("horizon_steps", ctypes.c_int),
        ("step_time", ctypes.c_double),
        ("weight_tracking", c_double3),
        ("weight_effort", c_double3),
        ("weight_jerk", c_double3),
        ("cbf_rate", ctypes.c_double),
        ("input_limit", c_double3),
        ("slack_weight_linear", ctypes.c_double),
        ("slack_weight_quadratic", ctypes.c_double),
        ("max_obstacles", ctypes.c_int),
        ("safety_margin", ctypes.c_double),
        ("row_face", ctypes.c_int),
        ("corner_face_margin", ctypes.c_double),
        ("near_end_beam_angle", ctypes.c_double),
        ("effort_term", ctypes.c_int),
        ("jerk_term", ctypes.c_int),
        ("yaw_band", ctypes.c_double),
        ("inner_constraint_tolerance", ctypes.c_double),
        ("constraint_backoff", ctypes.c_double),
        ("feasibility_tolerance", ctypes.c_double),
        ("relative_cost_tolerance", ctypes.c_double),
        ("max_inner_iterations", ctypes.c_int),
        ("max_outer_iterations", ctypes.c_int),
        ("max_solve_time", ctypes.c_double),
        ("working_set_margin", ctypes.c_double),
        ("bound_activation_ratio", ctypes.c_double),
        ("braking_deceleration", c_double3),
        ("braking_jerk", c_double3),
    ]


class StepInput(ctypes.Structure):
    _fields_ = [
        ("wrench", c_double3),
        ("velocity", c_double3),
        ("points", ctypes.POINTER(ctypes.c_double)),
        ("n_points", ctypes.c_size_t),
    ]


class StepInfo(ctypes.Structure):
    _fields_ = [
        ("outcome", ctypes.c_int),
        ("fallback_reason", ctypes.c_int),
        ("command", c_double3),
        ("min_clearance", ctypes.c_double),
        ("min_predicted_barrier", ctypes.c_double),
        ("max_slack", ctypes.c_double),
        ("intrusions", ctypes.c_int),
        ("max_violation", ctypes.c_double),
        ("cost", ctypes.c_double),
        ("iterations", ctypes.c_int),
        ("inner_solves", ctypes.c_int),
        ("working_rows", ctypes.c_int),
        ("solve_time", ctypes.c_double),
        ("horizon_steps", ctypes.c_int),
        ("n_points", ctypes.c_size_t),
    ]


def load(path):
    lib = ctypes.CDLL(path)
    ptr = ctypes.c_void_p
    status = ctypes.c_int
    signatures = {
        "cbmpc_version": (ctypes.c_char_p, []),
        "cbmpc_status_string": (ctypes.c_char_p, [status]),
        "cbmpc_default_settings": (status, [ctypes.POINTER(Settings), ctypes.c_size_t]),
        "cbmpc_validate_settings": (
            status, [ctypes.POINTER(Settings), ctypes.c_char_p, ctypes.c_size_t]),
        "cbmpc_create": (status, [ctypes.POINTER(Settings), ctypes.POINTER(ptr),
                                  ctypes.c_char_p, ctypes.c_size_t]),
        "cbmpc_destroy": (None, [ptr]),
        "cbmpc_reset": (status, [ptr]),
        "cbmpc_step": (status, [ptr, ctypes.POINTER(StepInput)]),
        "cbmpc_last_error": (ctypes.c_char_p, [ptr]),
        "cbmpc_get_step_info": (status, [ptr, ctypes.POINTER(StepInfo)]),
        "cbmpc_get_command": (status, [ptr, ctypes.POINTER(ctypes.c_double)]),
        "cbmpc_get_plan": (status, [ptr, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t]),
    }
    for name, (restype, argtypes) in signatures.items():
        function = getattr(lib, name)
        function.restype = restype
        function.argtypes = argtypes
    return lib


LIB = load(LIB_PATH)


def defaults():
    s = Settings()
    assert LIB.cbmpc_default_settings(ctypes.byref(s), ctypes.sizeof(s)) == CBMPC_OK
    return s


def create(settings):
    handle = ctypes.c_void_p()
    message = ctypes.create_string_buffer(512)
    status = LIB.cbmpc_create(ctypes.byref(settings), ctypes.byref(handle), message,
                              len(message))
    return status, handle, message.value.decode()


def clearance(x, y, a, b):
    """Distance from the footprint rectangle to (x, y); minus the depth inside (cbmpc.h)."""
    ex, ey = abs(x) - a, abs(y) - b
    if ex <= 0.0 and ey <= 0.0:
        return max(ex, ey)
    return math.hypot(max(ex, 0.0), max(ey, 0.0))


class CtypesTest(unittest.TestCase):
    def setUp(self):
        self.settings = defaults()
        # Behaviour, not timing: a loaded CI machine must not hit the 50 ms solve budget.
        self.settings.max_solve_time = 0.5
        status, self.handle, message = create(self.settings)
        self.assertEqual(status, CBMPC_OK, message)
        self.assertTrue(self.handle.value)

    def tearDown(self):
        LIB.cbmpc_destroy(self.handle)

    def step(self, wrench, velocity=(0.0, 0.0, 0.0), points=()):
        """One control period; points is a flat (x0, y0, x1, y1, ...) sequence."""
        flat = (ctypes.c_double * max(len(points), 1))(*points)
        request = StepInput(c_double3(*wrench), c_double3(*velocity),
                            ctypes.cast(flat, ctypes.POINTER(ctypes.c_double)) if points
                            else None, len(points) // 2)
        status = LIB.cbmpc_step(self.handle, ctypes.byref(request))
        info = StepInfo()
        self.assertEqual(LIB.cbmpc_get_step_info(self.handle, ctypes.byref(info)), CBMPC_OK)
        return status, info

    def test_version_is_a_dotted_string(self):
        version = LIB.cbmpc_version().decode()
        self.assertRegex(version, r"^\d+\.\d+\.\d+")

    def test_defaults_land_in_the_right_fields(self):
        # A field list out of step with the header shifts these values into wrong slots.
        s = defaults()
        self.assertEqual(list(s.admittance_mass), [20.0, 20.0, 20.0])
        self.assertEqual(list(s.admittance_damping), [20.0, 20.0, 20.0])
        self.assertEqual((s.footprint_half_length, s.footprint_half_width), (0.45, 0.40))
        self.assertEqual((s.horizon_steps, s.step_time), (20, 0.1))
        self.assertEqual(list(s.weight_tracking), [15.0, 15.0, 45.0])
        self.assertEqual(list(s.weight_effort), [25.0, 25.0, 50.0])
        self.assertEqual(list(s.weight_jerk), [0.1, 0.1, 0.3])
        self.assertEqual(s.cbf_rate, 1.0)
        self.assertEqual(list(s.input_limit), [1.0, 1.0, 1.5])
        self.assertEqual((s.slack_weight_linear, s.slack_weight_quadratic), (1e4, 1e4))
        self.assertEqual(s.struct_size, ctypes.sizeof(Settings))
        self.assertEqual(s.max_obstacles, 20)
        self.assertEqual((s.safety_margin, s.row_face, s.corner_face_margin),
                         (0.01, CBMPC_ROW_FACE_LARGEST_ROW, 0.02))
        self.assertEqual(s.near_end_beam_angle, 0.2618)
        self.assertEqual((s.effort_term, s.jerk_term),
                         (CBMPC_PENALTY_REFERENCE_DEVIATION, CBMPC_PENALTY_REFERENCE_DEVIATION))
        self.assertEqual(s.yaw_band, 1e-5)
        self.assertEqual((s.inner_constraint_tolerance, s.constraint_backoff,
                          s.feasibility_tolerance, s.relative_cost_tolerance),
                         (1e-8, 1e-7, 1e-6, 5e-8))
        self.assertEqual((s.max_inner_iterations, s.max_outer_iterations), (200, 16))
        self.assertEqual((s.max_solve_time, s.working_set_margin, s.bound_activation_ratio),
                         (0.05, 0.05, 0.95))
        self.assertEqual(list(s.braking_deceleration), [1.0, 1.0, 2.0])
        self.assertEqual(list(s.braking_jerk), [4.0, 4.0, 8.0])
        self.assertEqual(LIB.cbmpc_validate_settings(ctypes.byref(s), None, 0), CBMPC_OK)

    def test_library_writes_nothing_past_the_mirrored_structs(self):
        # If the C structs were larger than these mirrors, the library would write into the
        # sentinel tail (or, for the settings, refuse the mirror's size as an ABI mismatch).
        for struct, fill in ((Settings,
                              lambda p: LIB.cbmpc_default_settings(p, ctypes.sizeof(Settings))),
                             (StepInfo, lambda p: LIB.cbmpc_get_step_info(self.handle, p))):
            self.step((20.0, 0.0, 0.0))
            size = ctypes.sizeof(struct)
            buffer = (ctypes.c_ubyte * (size + 64))(*([0xA5] * (size + 64)))
            self.assertEqual(fill(ctypes.cast(buffer, ctypes.POINTER(struct))), CBMPC_OK)
            self.assertEqual(list(buffer[size:]), [0xA5] * 64, struct.__name__)

    def test_wall_closed_loop_stops_short(self):
        # The user pushes at a wall 0.3 m ahead of the front face, wider than the walker. The
        # walker obeys each command (measured velocity = command) and the static wall moves
        # by -v T in the robot frame (rotation ignored: the push is straight).
        s = self.settings
        a, b, t = s.footprint_half_length, s.footprint_half_width, s.step_time
        gap = 0.3
        wall = [[a + gap, -0.5 + 0.1 * i] for i in range(11)]
        velocity = (0.0, 0.0, 0.0)
        travelled = 0.0
        for k in range(50):
            flat = [c for p in wall for c in p]
            status, info = self.step((20.0, 0.0, 0.0), velocity, flat)
            self.assertEqual(status, CBMPC_OK, LIB.cbmpc_last_error(self.handle))
            self.assertNotEqual(info.outcome, CBMPC_OUTCOME_FALLBACK,
                                "step %d braked, reason %d" % (k, info.fallback_reason))
            self.assertEqual(info.n_points, len(wall))
            # The library's clearance and ours agree, and neither ever goes negative.
            ours = min(clearance(x, y, a, b) for x, y in wall)
            self.assertAlmostEqual(info.min_clearance, ours, delta=1e-12)
            self.assertGreaterEqual(ours, 0.0, "step %d: the walker hit the wall" % k)
            velocity = tuple(info.command)
            travelled += velocity[0] * t
            wall = [[x - velocity[0] * t, y - velocity[1] * t] for x, y in wall]
        final = min(clearance(x, y, a, b) for x, y in wall)
        self.assertGreater(final, 0.0)
        self.assertLess(final, 0.05, "the CBF lets the walker approach, it does not freeze")
        self.assertLess(velocity[0], 0.05, "still %.3f m/s after 5 s at the wall" % velocity[0])
        self.assertLess(travelled, gap)

    def test_free_push_moves_forward(self):
        status, info = self.step((20.0, 0.0, 0.0))
        self.assertEqual(status, CBMPC_OK)
        self.assertEqual(info.outcome, CBMPC_OUTCOME_SOLVED)
        self.assertEqual(info.fallback_reason, CBMPC_FALLBACK_NONE)
        self.assertGreater(info.command[0], 0.0)
        self.assertEqual(info.horizon_steps, 20)
        self.assertEqual(info.n_points, 0)
        self.assertTrue(math.isinf(info.min_clearance))
        plan = (ctypes.c_double * 60)()
        self.assertEqual(LIB.cbmpc_get_plan(self.handle, plan, 60), CBMPC_OK)
        self.assertEqual(plan[0], info.command[0])

    def test_invalid_settings_are_invalid_setting_and_named(self):
        cases = (("horizon_steps", 1, "ocp.horizon_steps"),
                 ("cbf_rate", float("nan"), "ocp.cbf_rate"),
                 ("bound_activation_ratio", 1.5, "solver.bound_activation_ratio"),
                 ("near_end_beam_angle", 1.0, "ocp.near_end_beam_angle"),
                 ("effort_term", 2, "ocp.effort_term"),
                 ("yaw_band", float("inf"), "ocp.yaw_band"))
        for field, value, key in cases:
            with self.subTest(field=field):
                s = defaults()
                setattr(s, field, value)
                self.assertEqual(LIB.cbmpc_validate_settings(ctypes.byref(s), None, 0),
                                 CBMPC_ERROR_INVALID_SETTING)
                status, handle, message = create(s)
                self.assertEqual(status, CBMPC_ERROR_INVALID_SETTING)
                self.assertIsNone(handle.value, "*out must stay NULL on failure")
                self.assertTrue(message.startswith("%s (%s): is " % (field, key)), message)
        self.assertNotEqual(LIB.cbmpc_status_string(CBMPC_ERROR_INVALID_SETTING),
                            LIB.cbmpc_status_string(999))

    def test_another_struct_size_is_an_abi_mismatch(self):
        # A binding whose struct is not the library's: refused, and nothing is written.
        for size in (ctypes.sizeof(Settings) - 8, ctypes.sizeof(Settings) + 8, 0):
            with self.subTest(size=size):
                buffer = (ctypes.c_ubyte * (ctypes.sizeof(Settings) + 64))(
                    *([0xA5] * (ctypes.sizeof(Settings) + 64)))
                pointer = ctypes.cast(buffer, ctypes.POINTER(Settings))
                self.assertEqual(LIB.cbmpc_default_settings(pointer, size),
                                 CBMPC_ERROR_ABI_MISMATCH)
                self.assertEqual(list(buffer), [0xA5] * len(buffer))
                s = defaults()
                s.struct_size = size
                self.assertEqual(LIB.cbmpc_validate_settings(ctypes.byref(s), None, 0),
                                 CBMPC_ERROR_ABI_MISMATCH)
                status, handle, message = create(s)
                self.assertEqual(status, CBMPC_ERROR_ABI_MISMATCH)
                self.assertIsNone(handle.value, "*out must stay NULL on failure")
                self.assertIn("struct_size", message)

    def test_nan_wrench_is_invalid_input_and_brakes(self):
        velocity = (0.0, 0.0, 0.0)
        for _ in range(5):
            status, info = self.step((20.0, 0.0, 0.0), velocity)
            self.assertEqual(status, CBMPC_OK)
            velocity = tuple(info.command)
        self.assertGreater(velocity[0], 0.05)
        status, info = self.step((float("nan"), 0.0, 0.0), velocity)
        self.assertEqual(status, CBMPC_ERROR_INVALID_INPUT)
        self.assertEqual(status, 2)
        self.assertNotEqual(LIB.cbmpc_last_error(self.handle), b"")
        self.assertEqual(info.outcome, CBMPC_OUTCOME_FALLBACK)
        self.assertEqual(info.fallback_reason, CBMPC_FALLBACK_INVALID_INPUT)
        self.assertTrue(all(math.isfinite(u) for u in info.command))
        self.assertLess(info.command[0], velocity[0], "braking slows the walker down")
        self.assertGreaterEqual(info.command[0], 0.0, "braking never reverses")
        # The next valid step clears the error.
        status, _ = self.step((20.0, 0.0, 0.0), tuple(info.command))
        self.assertEqual(status, CBMPC_OK)
        self.assertEqual(LIB.cbmpc_last_error(self.handle), b"")

    def test_null_handle_is_refused_and_destroy_null_is_a_no_op(self):
        request = StepInput()
        self.assertEqual(LIB.cbmpc_step(None, ctypes.byref(request)),
                         CBMPC_ERROR_NULL_ARGUMENT)
        self.assertIsNotNone(LIB.cbmpc_last_error(None))
        LIB.cbmpc_destroy(None)


if __name__ == "__main__":
    unittest.main()
