// Hand-computed geometry of the footprint CBF (paper Sec. III-D with the corrections of
// paper/NOTES.md) and finite-difference checks of its derivatives.
//
// Default footprint: a = 0.45 m (half length, body x), b = 0.40 m (half width, body y).
// Faces: 0 front (+x), 1 back (-x), 2 left (+y), 3 right (-y); h_j = n_j^T O - d_j.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "finite_difference.h"
#include "iwander_cbmpc/core/footprint_cbf.h"
#include "iwander_cbmpc/core/kinematics.h"

using iwander_cbmpc::FootprintCbf;
using iwander_cbmpc::FootprintSettings;
using iwander_cbmpc::Input;
using iwander_cbmpc::kFaceCount;
using iwander_cbmpc::Point2;
using iwander_cbmpc::State;

constexpr double kTol = 1e-12;
// Central differences of smooth trigonometric functions of O(1) size: error ~ 1e-10.
constexpr double kFdTol = 1e-7;
const double kPi = std::acos(-1.0);

static FootprintCbf defaultCbf() { return FootprintCbf(FootprintSettings{}); }

// Dyadic half sizes, so that values such as 0.75 - 0.5 and 0.5 - 0.25 are exact and a tie
// between two faces is a real tie, not a rounding accident.
static FootprintCbf dyadicCbf() {
  FootprintSettings f;
  f.half_length = 0.5;
  f.half_width = 0.25;
  return FootprintCbf(f);
}

static Eigen::Vector4d toVector(const std::array<double, kFaceCount>& h) {
  return Eigen::Vector4d(h[0], h[1], h[2], h[3]);
}

// Random poses, points and inputs over a range that covers every heading quadrant.
struct RandomCase {
  State x;
  Point2 p;
  Input u;
};

static std::vector<RandomCase> randomCases(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.0, 1.0);
  std::uniform_real_distribution<double> pt(-2.0, 2.0);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  std::vector<RandomCase> out;
  for (int i = 0; i < count; ++i) {
    RandomCase c;
    c.x = State(pos(rng), pos(rng), ang(rng));
    c.p = Point2(pt(rng), pt(rng));
    c.u = Input(pos(rng), pos(rng), 1.5 * pos(rng));
    out.push_back(c);
  }
  return out;
}

// ---- normals and offsets --------------------------------------------------------------------

TEST(FootprintCbf, NormalsAndOffsetsFollowTheFaceOrder) {
  EXPECT_VEC_NEAR(iwander_cbmpc::faceNormal(0), Eigen::Vector2d(1.0, 0.0), 0.0);
  EXPECT_VEC_NEAR(iwander_cbmpc::faceNormal(1), Eigen::Vector2d(-1.0, 0.0), 0.0);
  EXPECT_VEC_NEAR(iwander_cbmpc::faceNormal(2), Eigen::Vector2d(0.0, 1.0), 0.0);
  EXPECT_VEC_NEAR(iwander_cbmpc::faceNormal(3), Eigen::Vector2d(0.0, -1.0), 0.0);
  const FootprintCbf cbf = defaultCbf();
  EXPECT_DOUBLE_EQ(cbf.halfLength(), 0.45);
  EXPECT_DOUBLE_EQ(cbf.halfWidth(), 0.40);
  EXPECT_DOUBLE_EQ(cbf.faceOffset(0), 0.45);
  EXPECT_DOUBLE_EQ(cbf.faceOffset(1), 0.45);
  EXPECT_DOUBLE_EQ(cbf.faceOffset(2), 0.40);
  EXPECT_DOUBLE_EQ(cbf.faceOffset(3), 0.40);
}

// ---- bodyFramePoint -------------------------------------------------------------------------

TEST(FootprintCbf, BodyFramePointAtTheStartPoseIsThePoint) {
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(State::Zero(), Point2(0.7, -0.3)),
                  Point2(0.7, -0.3), 0.0);
}

TEST(FootprintCbf, BodyFramePointOfATranslatedPose) {
  // Robot at (1, 2), heading 0: the point (1.5, 1) is 0.5 ahead and 1 to the right.
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(State(1.0, 2.0, 0.0), Point2(1.5, 1.0)),
                  Point2(0.5, -1.0), kTol);
}

TEST(FootprintCbf, BodyFramePointOfARotatedPose) {
  // Facing start-frame +y: a point on start-frame +x is on the robot's right (body -y), a
  // point on start-frame +y is straight ahead.
  const State facing_left(0.0, 0.0, kPi / 2.0);
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(facing_left, Point2(1.0, 0.0)), Point2(0.0, -1.0),
                  kTol);
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(facing_left, Point2(0.0, 2.0)), Point2(2.0, 0.0),
                  kTol);
  // Heading pi/4: (1, 1) lies on the body x axis at distance sqrt(2).
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(State(0.0, 0.0, kPi / 4.0), Point2(1.0, 1.0)),
                  Point2(std::sqrt(2.0), 0.0), kTol);
  // Heading pi: everything is mirrored.
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(State(0.0, 0.0, kPi), Point2(0.3, -0.6)),
                  Point2(-0.3, 0.6), kTol);
}

TEST(FootprintCbf, BodyFramePointOfARotatedAndTranslatedPose) {
  // Robot at (1, 1) facing +y; the point (1, 3) is 2 m straight ahead, (0, 1) 1 m to its left.
  const State x(1.0, 1.0, kPi / 2.0);
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(x, Point2(1.0, 3.0)), Point2(2.0, 0.0), kTol);
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(x, Point2(0.0, 1.0)), Point2(0.0, 1.0), kTol);
  // Robot at (-1, 0.5) facing -y (theta = -pi/2): the point (-2, 0.5) is on its right.
  EXPECT_VEC_NEAR(FootprintCbf::bodyFramePoint(State(-1.0, 0.5, -kPi / 2.0), Point2(-2.0, 0.5)),
                  Point2(0.0, -1.0), kTol);
}

// ---- faceValues, activeFace, barrier, clearance ----------------------------------------------

TEST(FootprintCbf, FaceValuesByHand) {
  // O = (0.7, -0.1): h = (0.7 - 0.45, -0.7 - 0.45, -0.1 - 0.40, 0.1 - 0.40).
  const FootprintCbf cbf = defaultCbf();
  EXPECT_VEC_NEAR(toVector(cbf.faceValues(Point2(0.7, -0.1))),
                  Eigen::Vector4d(0.25, -1.15, -0.5, -0.3), kTol);
  EXPECT_VEC_NEAR(toVector(cbf.faceValues(Point2(0.0, 0.0))),
                  Eigen::Vector4d(-0.45, -0.45, -0.40, -0.40), kTol);
}

TEST(FootprintCbf, ActiveFaceInTheFourSideRegions) {
  const FootprintCbf cbf = defaultCbf();
  EXPECT_EQ(cbf.activeFace(Point2(0.8, 0.1)), 0);    // ahead
  EXPECT_EQ(cbf.activeFace(Point2(-0.8, -0.2)), 1);  // behind
  EXPECT_EQ(cbf.activeFace(Point2(0.1, 0.7)), 2);    // left
  EXPECT_EQ(cbf.activeFace(Point2(-0.2, -0.9)), 3);  // right
}

TEST(FootprintCbf, ActiveFaceInTheFourDiagonalRegionsIsTheMostSeparatingFace) {
  // Beyond a corner both adjacent faces are positive; the larger one separates best.
  const FootprintCbf cbf = defaultCbf();
  EXPECT_EQ(cbf.activeFace(Point2(0.6, 0.5)), 0);     // h0 = 0.15 > h2 = 0.10
  EXPECT_EQ(cbf.activeFace(Point2(0.5, 0.7)), 2);     // h2 = 0.30 > h0 = 0.05
  EXPECT_EQ(cbf.activeFace(Point2(-0.7, 0.5)), 1);    // h1 = 0.25 > h2 = 0.10
  EXPECT_EQ(cbf.activeFace(Point2(-0.5, -0.9)), 3);   // h3 = 0.50 > h1 = 0.05
  EXPECT_EQ(cbf.activeFace(Point2(0.6, -0.45)), 0);   // h0 = 0.15 > h3 = 0.05
  EXPECT_EQ(cbf.activeFace(Point2(0.46, -0.9)), 3);   // h3 = 0.50 > h0 = 0.01
}

TEST(FootprintCbf, PointsBeyondACornerAreOutside) {
  // The paper's "|O_x| > a AND |O_y| > b" would call only these corner points outside and the
  // side points inside; with "at least one h_j > 0" every one of them is outside.
  const FootprintCbf cbf = defaultCbf();
  for (const Point2& o : {Point2(0.6, 0.5), Point2(-0.6, 0.5), Point2(-0.6, -0.5),
                          Point2(0.6, -0.5), Point2(0.8, 0.0), Point2(0.0, -0.5)}) {
    EXPECT_GT(cbf.barrier(o), 0.0) << "O = " << o.transpose();
    EXPECT_GT(cbf.clearance(o), 0.0) << "O = " << o.transpose();
  }
}

TEST(FootprintCbf, InsidePointActiveFaceIsTheNearestFace) {
  const FootprintCbf cbf = defaultCbf();
  EXPECT_EQ(cbf.activeFace(Point2(0.3, 0.1)), 0);    // 0.15 from the front, 0.30 from the left
  EXPECT_EQ(cbf.activeFace(Point2(0.1, -0.35)), 3);  // 0.05 from the right
}

TEST(FootprintCbf, TiesGoToTheLowestFaceIndex) {
  // Dyadic footprint a = 0.5, b = 0.25: on each corner's diagonal the two adjacent faces are
  // exactly equal (0.25 each), and at the centre h = (-0.5, -0.5, -0.25, -0.25).
  const FootprintCbf cbf = dyadicCbf();
  EXPECT_EQ(cbf.activeFace(Point2(0.75, 0.5)), 0);    // h0 = h2
  EXPECT_EQ(cbf.activeFace(Point2(-0.75, 0.5)), 1);   // h1 = h2
  EXPECT_EQ(cbf.activeFace(Point2(-0.75, -0.5)), 1);  // h1 = h3
  EXPECT_EQ(cbf.activeFace(Point2(0.75, -0.5)), 0);   // h0 = h3
  EXPECT_EQ(cbf.activeFace(Point2(0.0, 0.0)), 2);     // h2 = h3
  EXPECT_EQ(cbf.activeFace(Point2(0.0, 0.5)), 2);     // h2 = 0.25, the rest lower
  EXPECT_EQ(cbf.activeFace(Point2(0.5, 0.0)), 0);     // on the front face, h0 = 0
  // Exactly at the corner (a, b): h0 = h2 = 0 and h1, h3 < 0.
  EXPECT_EQ(cbf.activeFace(Point2(0.5, 0.25)), 0);
  EXPECT_EQ(cbf.activeFace(Point2(-0.5, -0.25)), 1);
}

TEST(FootprintCbf, BarrierAndClearanceInside) {
  // Inside, both equal minus the depth to the nearest face.
  const FootprintCbf cbf = defaultCbf();
  EXPECT_NEAR(cbf.barrier(Point2(0.3, 0.1)), -0.15, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(0.3, 0.1)), -0.15, kTol);
  EXPECT_NEAR(cbf.barrier(Point2(0.1, 0.35)), -0.05, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(0.1, 0.35)), -0.05, kTol);
  EXPECT_NEAR(cbf.barrier(Point2(-0.2, -0.1)), -0.25, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(-0.2, -0.1)), -0.25, kTol);
  EXPECT_NEAR(cbf.barrier(Point2(0.0, 0.0)), -0.40, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(0.0, 0.0)), -0.40, kTol);
}

TEST(FootprintCbf, BarrierAndClearanceOnTheBoundary) {
  const FootprintCbf cbf = dyadicCbf();  // exact: the boundary is a = 0.5, b = 0.25
  for (const Point2& o : {Point2(0.5, 0.1), Point2(-0.5, -0.2), Point2(0.3, 0.25),
                          Point2(-0.1, -0.25), Point2(0.5, 0.25), Point2(-0.5, 0.25)}) {
    EXPECT_EQ(cbf.barrier(o), 0.0) << "O = " << o.transpose();
    EXPECT_EQ(cbf.clearance(o), 0.0) << "O = " << o.transpose();
  }
}

TEST(FootprintCbf, BarrierAndClearanceBesideAFace) {
  // In a side region the distance to the rectangle is the distance to that face.
  const FootprintCbf cbf = defaultCbf();
  EXPECT_NEAR(cbf.barrier(Point2(0.8, 0.1)), 0.35, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(0.8, 0.1)), 0.35, kTol);
  EXPECT_NEAR(cbf.barrier(Point2(-0.2, 1.0)), 0.60, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(-0.2, 1.0)), 0.60, kTol);
  EXPECT_NEAR(cbf.barrier(Point2(-1.45, 0.0)), 1.0, kTol);
  EXPECT_NEAR(cbf.clearance(Point2(-1.45, 0.0)), 1.0, kTol);
}

TEST(FootprintCbf, ClearanceBeyondACornerIsTheDistanceToTheCorner) {
  // (0.75, 0.8) is (0.3, 0.4) beyond the corner (0.45, 0.4): distance 0.5, barrier 0.4 (the
  // barrier is the larger face value, a lower bound of the Euclidean distance).
  const FootprintCbf cbf = defaultCbf();
  for (const Point2& sign : {Point2(1, 1), Point2(-1, 1), Point2(-1, -1), Point2(1, -1)}) {
    const Point2 o(0.75 * sign.x(), 0.8 * sign.y());
    EXPECT_NEAR(cbf.clearance(o), 0.5, kTol) << "O = " << o.transpose();
    EXPECT_NEAR(cbf.barrier(o), 0.4, kTol) << "O = " << o.transpose();
  }
  // (0.50, 1.6): (0.05, 1.2) beyond the corner.
  EXPECT_NEAR(cbf.clearance(Point2(0.5, 1.6)), std::hypot(0.05, 1.2), kTol);
}

// ---- faceRate -------------------------------------------------------------------------------

TEST(FootprintCbf, FaceRateOfPureTranslation) {
  // A static point seen from a base moving with v drifts by -v in the body frame, wherever it
  // is: driving forward at 0.5 closes on the front face at 0.5 m/s.
  const Input u(0.5, -0.2, 0.0);
  for (const Point2& o : {Point2(0.8, 0.3), Point2(-1.0, 2.0)}) {
    EXPECT_NEAR(FootprintCbf::faceRate(o, u, 0), -0.5, kTol);
    EXPECT_NEAR(FootprintCbf::faceRate(o, u, 1), 0.5, kTol);
    EXPECT_NEAR(FootprintCbf::faceRate(o, u, 2), 0.2, kTol);
    EXPECT_NEAR(FootprintCbf::faceRate(o, u, 3), -0.2, kTol);
  }
}

TEST(FootprintCbf, FaceRateOfPureRotation) {
  // Turning left at 1 rad/s by d_theta maps O = (0.8, 0.3) to R(d_theta) O
  // = (0.8 + 0.3 d_theta, 0.3 - 0.8 d_theta): the point moves forward and to the right.
  const Input u(0.0, 0.0, 1.0);
  const Point2 o(0.8, 0.3);
  EXPECT_NEAR(FootprintCbf::faceRate(o, u, 0), 0.3, kTol);
  EXPECT_NEAR(FootprintCbf::faceRate(o, u, 1), -0.3, kTol);
  EXPECT_NEAR(FootprintCbf::faceRate(o, u, 2), -0.8, kTol);
  EXPECT_NEAR(FootprintCbf::faceRate(o, u, 3), 0.8, kTol);
  // Twice the turn rate, twice the rate; a point at the centre does not move.
  EXPECT_NEAR(FootprintCbf::faceRate(o, Input(0.0, 0.0, -2.0), 2), 1.6, kTol);
  EXPECT_NEAR(FootprintCbf::faceRate(Point2::Zero(), u, 0), 0.0, kTol);
}

TEST(FootprintCbf, FaceRateIsTheDerivativeOfTheFaceValueAlongTheDynamics) {
  // dh_j/dt = grad h_j . g(x, u): central difference of h along x +- dt g(x, u).
  const FootprintCbf cbf = defaultCbf();
  constexpr double dt = 1e-6;
  for (const RandomCase& c : randomCases(11u, 12)) {
    const State g = iwander_cbmpc::startFrameVelocity(c.x, c.u);
    const Point2 o = FootprintCbf::bodyFramePoint(c.x, c.p);
    for (int j = 0; j < kFaceCount; ++j) {
      const double up = cbf.faceValues(FootprintCbf::bodyFramePoint(c.x + dt * g, c.p))[j];
      const double down = cbf.faceValues(FootprintCbf::bodyFramePoint(c.x - dt * g, c.p))[j];
      EXPECT_NEAR(FootprintCbf::faceRate(o, c.u, j), (up - down) / (2.0 * dt), kFdTol)
          << "face " << j << " x = " << c.x.transpose() << " p = " << c.p.transpose();
    }
  }
}

// ---- faceGradient ---------------------------------------------------------------------------

TEST(FootprintCbf, FaceGradientSignOfTheHeadingTermByHand) {
  // p = (1, 0.5) from the start pose. Turning left by d_theta moves the point's body x to
  // 1 + 0.5 d_theta, so dh_front/dtheta = +0.5 (the paper's Eq. (11) would give -0.5), and
  // moving the base forward by dq_x lowers h_front by dq_x.
  const Eigen::Vector3d g = FootprintCbf::faceGradient(State::Zero(), Point2(1.0, 0.5), 0);
  EXPECT_VEC_NEAR(g, Eigen::Vector3d(-1.0, 0.0, 0.5), kTol);
  // Left face: body y becomes 0.5 - 1 d_theta.
  EXPECT_VEC_NEAR(FootprintCbf::faceGradient(State::Zero(), Point2(1.0, 0.5), 2),
                  Eigen::Vector3d(0.0, -1.0, -1.0), kTol);
}

TEST(FootprintCbf, FaceGradientMatchesFiniteDifferencesForEveryFace) {
  const FootprintCbf cbf = defaultCbf();
  for (const RandomCase& c : randomCases(23u, 15)) {
    for (int j = 0; j < kFaceCount; ++j) {
      const auto h = [&](const Eigen::VectorXd& x) {
        return cbf.faceValues(FootprintCbf::bodyFramePoint(State(x), c.p))[j];
      };
      const Eigen::VectorXd fd = centralDifferenceGradient(h, Eigen::VectorXd(c.x));
      EXPECT_VEC_NEAR(FootprintCbf::faceGradient(c.x, c.p, j), fd, kFdTol)
          << "face " << j << " x = " << c.x.transpose() << " p = " << c.p.transpose();
    }
  }
}

// ---- row and rowGradient --------------------------------------------------------------------

TEST(FootprintCbf, RowByHand) {
  // x = 0, p = O = (0.8, 0.3), u = (0.5, -0.2, 1): front face rate = -0.5 + 1 * 0.3 = -0.2,
  // h_front = 0.35.
  const FootprintCbf cbf = defaultCbf();
  const Point2 p(0.8, 0.3);
  const Input u(0.5, -0.2, 1.0);
  EXPECT_NEAR(cbf.row(State::Zero(), u, p, 0, 1.0, 0.0), -0.2 + 0.35, kTol);
  // gamma = 2, floor -0.1: -0.2 + 2 (0.35 + 0.1).
  EXPECT_NEAR(cbf.row(State::Zero(), u, p, 0, 2.0, -0.1), 0.7, kTol);
  // Left face: rate = 0.2 - 0.8 = -0.6, h_left = 0.3 - 0.4 = -0.1.
  EXPECT_NEAR(cbf.row(State::Zero(), u, p, 2, 1.0, 0.0), -0.7, kTol);
}

TEST(FootprintCbf, RowEqualsFaceRatePlusGammaTimesFloorShiftedBarrier) {
  const FootprintCbf cbf = defaultCbf();
  const double gamma = 0.7;
  const double floor = -0.12;
  for (const RandomCase& c : randomCases(5u, 10)) {
    const Point2 o = FootprintCbf::bodyFramePoint(c.x, c.p);
    const auto h = cbf.faceValues(o);
    for (int j = 0; j < kFaceCount; ++j) {
      EXPECT_NEAR(cbf.row(c.x, c.u, c.p, j, gamma, floor),
                  FootprintCbf::faceRate(o, c.u, j) + gamma * (h[j] - floor), kTol)
          << "face " << j;
    }
  }
}

TEST(FootprintCbf, RowGradientMatchesFiniteDifferencesForEveryFace) {
  const FootprintCbf cbf = defaultCbf();
  for (const double gamma : {1.0, 0.3}) {
    for (const RandomCase& c : randomCases(41u, 15)) {
      for (int j = 0; j < kFaceCount; ++j) {
        Eigen::Vector3d d_state;
        Eigen::Vector3d d_input;
        cbf.rowGradient(c.x, c.u, c.p, j, gamma, d_state, d_input);
        const auto r_of_x = [&](const Eigen::VectorXd& x) {
          return cbf.row(State(x), c.u, c.p, j, gamma, -0.05);
        };
        const auto r_of_u = [&](const Eigen::VectorXd& u) {
          return cbf.row(c.x, Input(u), c.p, j, gamma, -0.05);
        };
        EXPECT_VEC_NEAR(d_state, centralDifferenceGradient(r_of_x, Eigen::VectorXd(c.x)),
                        kFdTol)
            << "face " << j << " gamma " << gamma << " x = " << c.x.transpose();
        EXPECT_VEC_NEAR(d_input, centralDifferenceGradient(r_of_u, Eigen::VectorXd(c.u)),
                        kFdTol)
            << "face " << j << " gamma " << gamma << " u = " << c.u.transpose();
      }
    }
  }
}

TEST(FootprintCbf, RowGradientWithRespectToTheInputByHand) {
  // dr/dv = -n_j, dr/domega = n_j^T J O = n_j^T (O_y, -O_x); O = (0.8, 0.3) at x = 0.
  const FootprintCbf cbf = defaultCbf();
  Eigen::Vector3d d_state;
  Eigen::Vector3d d_input;
  cbf.rowGradient(State::Zero(), Input(0.1, 0.2, 0.0), Point2(0.8, 0.3), 3, 1.0, d_state,
                  d_input);
  EXPECT_VEC_NEAR(d_input, Eigen::Vector3d(0.0, 1.0, 0.8), kTol);
  // With omega = 0 and gamma = 1 the state part is gamma * grad h_right = (0, 1, n^T J O).
  EXPECT_VEC_NEAR(d_state, Eigen::Vector3d(0.0, 1.0, 0.8), kTol);
}

// ---- rowFace: which face a row imposes ------------------------------------------------------

using iwander_cbmpc::RowFace;

TEST(FootprintCbf, RowFaceBesideAFaceIsThatFaceUnderBothRules) {
  // Only one face separates a point beside a face, whatever the motion.
  const FootprintCbf cbf = defaultCbf();
  for (const Input& u : {Input(0.0, 0.0, 0.0), Input(0.5, -0.3, 1.0), Input(-1.0, 1.0, -1.5)}) {
    for (RowFace rule : {RowFace::kLargestValue, RowFace::kLargestRow}) {
      EXPECT_EQ(cbf.rowFace(State::Zero(), u, Point2(0.6, 0.1), 1.0, 0.0, rule), 0);
      EXPECT_EQ(cbf.rowFace(State::Zero(), u, Point2(0.2, -0.5), 1.0, 0.0, rule), 3);
    }
  }
}

TEST(FootprintCbf, RowFaceBeyondACornerByHand) {
  // O = (a + 0.02, b + 0.01): h_front = 0.02, h_left = 0.01, gamma = 1, floor 0.
  const FootprintCbf cbf = defaultCbf();
  const Point2 p(0.47, 0.41);
  // At rest every row is gamma h_j: both rules take the larger face.
  EXPECT_EQ(cbf.rowFace(State::Zero(), Input::Zero(), p, 1.0, 0.0, RowFace::kLargestRow), 0);
  // Forward at 0.1 m/s: row_front = -0.1 + 0.02 = -0.08, row_left = 0 + 0.01 = 0.01.
  const Input forward(0.1, 0.0, 0.0);
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, p, 1.0, 0.0, RowFace::kLargestValue), 0);
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, p, 1.0, 0.0, RowFace::kLargestRow), 2);
  EXPECT_NEAR(cbf.row(State::Zero(), forward, p, 2, 1.0, 0.0), 0.01, kTol);
  // Leftward at 0.1 m/s: row_left = -0.09, row_front = 0.02: the front face holds the point.
  EXPECT_EQ(cbf.rowFace(State::Zero(), Input(0.0, 0.1, 0.0), p, 1.0, 0.0, RowFace::kLargestRow),
            0);
}

TEST(FootprintCbf, RowFaceSkipsAFaceThatSeparatesByLessThanTheFloor) {
  const FootprintCbf cbf = defaultCbf();
  const Point2 p(0.47, 0.41);  // h_front = 0.02, h_left = 0.01
  const Input forward(0.1, 0.0, 0.0);
  // Floor 0.015: only the front face keeps the point at its floor.
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, p, 1.0, 0.015, RowFace::kLargestRow), 0);
  // Floor above both faces (a point closer than the margin lets no face qualify): j*.
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, p, 1.0, 0.05, RowFace::kLargestRow), 0);
  // A corner margin of 0.01 asks the smaller face for floor + 0.01 = 0.02 > 0.01: front again;
  // the larger face itself needs only the floor.
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, p, 1.0, 0.0, RowFace::kLargestRow, 0.011), 0);
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, p, 1.0, 0.0, RowFace::kLargestRow, 0.009), 2);
  // A point inside with its floor at h_0: the face at h_0 qualifies, the others do not.
  const Point2 inside(0.40, 0.30);  // h = (-0.05, -0.85, -0.10, -0.70), floor h_0 = -0.05
  EXPECT_EQ(cbf.rowFace(State::Zero(), Input(1.0, 0.0, 0.0), inside, 1.0, -0.05,
                        RowFace::kLargestRow), 0);
}

TEST(FootprintCbf, RowFaceTrustsTheStartFaceWithinTheCornerMargin) {
  // a = 0.45, b = 0.40, gamma = 1, floor 0.001, corner margin 0.02.
  const FootprintCbf cbf = defaultCbf();
  constexpr double kFloor = 0.001;
  constexpr double kMargin = 0.02;
  // Start-frame point (0.452, -0.399): h_front = 0.002, h_right = -0.001 at x_0 = 0, so the
  // front face separates it at the start. At pose (0, 0.004, 0) it is O = (0.452, -0.403):
  // h_front = 0.002, h_right = 0.003, the right face is the larger one.
  const Point2 p(0.452, -0.399);
  const State moved_left(0.0, 0.004, 0.0);
  // Moving back right at 0.01 m/s: row_front = 0 + (0.002 - 0.001) = 0.001,
  // row_right = -0.01 + (0.003 - 0.001) = -0.008.
  const Input back_right(0.0, -0.01, 0.0);
  EXPECT_NEAR(cbf.row(moved_left, back_right, p, 0, 1.0, kFloor), 0.001, kTol);
  EXPECT_NEAR(cbf.row(moved_left, back_right, p, 3, 1.0, kFloor), -0.008, kTol);
  // The front face separated the point at the start and still does by the floor: it holds the
  // point although it is the smaller face by less than the corner margin.
  EXPECT_EQ(cbf.rowFace(moved_left, back_right, p, 1.0, kFloor, RowFace::kLargestRow, kMargin),
            0);
  // The same body-frame situation reached from a start where the right face separated the point
  // ((0.448, -0.403): h_front = -0.002, h_right = 0.003), at pose (-0.004, 0, 0): the front face
  // is neither the larger nor the start face, so it still needs floor + margin.
  const Point2 q(0.448, -0.403);
  const State moved_back(-0.004, 0.0, 0.0);
  EXPECT_NEAR(cbf.row(moved_back, back_right, q, 0, 1.0, kFloor), 0.001, kTol);
  EXPECT_EQ(cbf.rowFace(moved_back, back_right, q, 1.0, kFloor, RowFace::kLargestRow, kMargin),
            3);
  // The paper's rule takes the larger face in both cases.
  EXPECT_EQ(cbf.rowFace(moved_left, back_right, p, 1.0, kFloor, RowFace::kLargestValue), 3);
}

TEST(FootprintCbf, BesideACornerEitherFaceHoldsATooCloseNearEndAtItsSmallerFaceValue) {
  // a = 0.45, b = 0.40, gamma = 1, safety margin 0.01, corner margin 0.02, beam angle 15 deg.
  const FootprintCbf cbf = defaultCbf();
  constexpr double kSafety = 0.01;
  constexpr double kCorner = 0.02;
  constexpr double kAngle = 0.2618;
  // A too-close near end 1 mm from the front-right corner on a beam 40 deg from the right face's
  // line: h_front = 0.00077, h_right = 0.00064 (hand-computed, rounded); 0.64 >= tan(15 deg)
  // 0.77 = 0.206.
  const Point2 near_end(0.45077, -0.40064);
  EXPECT_TRUE(cbf.besideCorner(near_end, kCorner, kAngle));
  EXPECT_NEAR(cbf.barrierFloor(near_end, kSafety, true), 0.00064, kTol);
  EXPECT_NEAR(cbf.barrierFloor(near_end, kSafety, false), 0.00077, kTol);  // h_0, capped
  // Sliding forward at 0.1 m/s from x_0: row_front = -0.1 + (0.00077 - 0.00064) = -0.09987,
  // row_right = 0 + (0.00064 - 0.00064) = 0: the right face holds it when either face may.
  const Input forward(0.1, 0.0, 0.0);
  const double floor = cbf.barrierFloor(near_end, kSafety, true);
  EXPECT_NEAR(cbf.row(State::Zero(), forward, near_end, 0, 1.0, floor), -0.09987, kTol);
  EXPECT_NEAR(cbf.row(State::Zero(), forward, near_end, 3, 1.0, floor), 0.0, kTol);
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, near_end, 1.0, floor, RowFace::kLargestRow,
                        kCorner, true), 3);
  // Otherwise (a measured point there) the larger face with its own floor.
  EXPECT_EQ(cbf.rowFace(State::Zero(), forward, near_end, 1.0, 0.00077, RowFace::kLargestRow,
                        kCorner, false), 0);
  // A beam 10 deg from the right face's line (h_front = 0.000985, h_right = 0.000174 < 0.206
  // 0.985): the larger face only, whose row stops the slide.
  EXPECT_FALSE(cbf.besideCorner(Point2(0.450985, -0.400174), kCorner, kAngle));
  EXPECT_TRUE(cbf.besideCorner(Point2(0.450985, -0.400174), kCorner, 0.0));
  // Farther from the corner than the margin (5.4 cm ahead, 2.8 cm beside), beside a face, inside.
  EXPECT_FALSE(cbf.besideCorner(Point2(0.504, -0.428), kCorner, kAngle));
  EXPECT_FALSE(cbf.besideCorner(Point2(0.455, 0.0), kCorner, 0.0));
  EXPECT_FALSE(cbf.besideCorner(Point2(0.44, 0.1), kCorner, 0.0));
  EXPECT_NEAR(cbf.barrierFloor(Point2(0.44, 0.1), kSafety, false), -0.01, kTol);
  // 1.5 cm out along the corner's diagonal: both faces 1.06 cm, floor the safety margin.
  EXPECT_TRUE(cbf.besideCorner(Point2(0.4606, -0.4106), kCorner, kAngle));
  EXPECT_NEAR(cbf.barrierFloor(Point2(0.4606, -0.4106), kSafety, true), kSafety, kTol);
  // The controller's rule: only a too-close near end, and only where the rows may take the
  // smaller face.
  iwander_cbmpc::OcpSettings ocp;
  ocp.row_face = iwander_cbmpc::RowFace::kLargestRow;
  EXPECT_TRUE(eitherFaceHolds(cbf, near_end, ocp, iwander_cbmpc::PointKind::kNearEnd));
  EXPECT_FALSE(eitherFaceHolds(cbf, near_end, ocp, iwander_cbmpc::PointKind::kSample));
  EXPECT_NEAR(restFloor(cbf, near_end, ocp, iwander_cbmpc::PointKind::kNearEnd), 0.00064, kTol);
  EXPECT_NEAR(restFloor(cbf, near_end, ocp, iwander_cbmpc::PointKind::kSample), 0.00077, kTol);
  ocp.near_end_beam_angle = std::atan(1.0);  // pi/4: the larger face only (no tie here)
  EXPECT_FALSE(eitherFaceHolds(cbf, near_end, ocp, iwander_cbmpc::PointKind::kNearEnd));
  ocp.near_end_beam_angle = 0.2618;
  ocp.row_face = iwander_cbmpc::RowFace::kLargestValue;
  EXPECT_FALSE(eitherFaceHolds(cbf, near_end, ocp, iwander_cbmpc::PointKind::kNearEnd));
  EXPECT_NEAR(restFloor(cbf, near_end, ocp, iwander_cbmpc::PointKind::kNearEnd), 0.00077, kTol);
}

TEST(FootprintCbf, EitherFaceOfItsCornerHoldsASideSurfaceSampleAtAMeasuredPointsFloor) {
  using iwander_cbmpc::PointKind;
  const FootprintCbf cbf(FootprintSettings{});
  iwander_cbmpc::OcpSettings ocp;
  ocp.row_face = iwander_cbmpc::RowFace::kLargestRow;
  // A wall 2.1 cm beside the right face, sampled 5.8 cm ahead of the front-right corner: the
  // front face has the larger value, the right face 2.1 cm < floor 1 cm + corner margin 2 cm.
  const Point2 wall(0.45 + 0.058, -(0.40 + 0.021));
  const double floor = restFloor(cbf, wall, ocp, PointKind::kSideSurface);
  EXPECT_NEAR(floor, 0.01, kTol);  // min(h_0, safety_margin), as for a sample
  EXPECT_NEAR(restFloor(cbf, wall, ocp, PointKind::kSample), 0.01, kTol);
  EXPECT_TRUE(eitherFaceHolds(cbf, wall, ocp, PointKind::kSideSurface));
  EXPECT_FALSE(eitherFaceHolds(cbf, wall, ocp, PointKind::kSample));
  // Walking on at 0.5 m/s: a sample's row is the front face's, which allows only
  // gamma (h_front - floor) = 4.8 cm/s; a side-surface sample's is the right face's.
  const Input forward(0.5, 0.0, 0.0);
  const auto face = [&](PointKind kind) {
    return cbf.rowFace(State::Zero(), forward, wall, ocp.cbf_rate, floor, ocp.row_face,
                       ocp.corner_face_margin, eitherFaceHolds(cbf, wall, ocp, kind));
  };
  EXPECT_EQ(face(PointKind::kSample), 0);
  EXPECT_LT(cbf.row(State::Zero(), forward, wall, 0, ocp.cbf_rate, floor), 0.0);
  EXPECT_EQ(face(PointKind::kSideSurface), 3);
  EXPECT_NEAR(cbf.row(State::Zero(), forward, wall, 3, ocp.cbf_rate, floor), 0.011, kTol);
  // Sliding toward the wall the right face's row still binds: 1.1 cm/s at most.
  EXPECT_LT(cbf.row(State::Zero(), Input(0.5, -0.02, 0.0), wall, 3, ocp.cbf_rate, floor), 0.0);
  // Beside a face (one face separates it) there is no corner to choose from; nor with the
  // paper's face rule.
  EXPECT_FALSE(eitherFaceHolds(cbf, Point2(0.3, -0.421), ocp, PointKind::kSideSurface));
  ocp.row_face = iwander_cbmpc::RowFace::kLargestValue;
  EXPECT_FALSE(eitherFaceHolds(cbf, wall, ocp, PointKind::kSideSurface));
}

TEST(FootprintCbf, RowFaceAtAMovedPoseReadsTheFacesThere) {
  // Pose (0.1, 0, 0): start-frame point (0.57, 0.41) is O = (0.47, 0.41) in that body frame.
  const FootprintCbf cbf = defaultCbf();
  const State x(0.1, 0.0, 0.0);
  EXPECT_EQ(cbf.rowFace(x, Input(0.1, 0.0, 0.0), Point2(0.57, 0.41), 1.0, 0.0,
                        RowFace::kLargestRow), 2);
  EXPECT_EQ(cbf.rowFace(x, Input(0.1, 0.0, 0.0), Point2(0.57, 0.41), 1.0, 0.0,
                        RowFace::kLargestValue), 0);
}

TEST(FootprintCbf, AHeldRowOfTheImposedFaceKeepsThePointAtItsFloor) {
  // The safety argument of kLargestRow: if the imposed face's row holds, that face stays at or
  // above the floor along the motion, so the point stays outside by at least the floor. Points
  // 0..5 cm beyond a random corner, random poses, inputs and floors: follow the exact dynamics
  // for 1 ms whenever the imposed row holds; the barrier may fall below the floor by
  // second-order terms only.
  const FootprintCbf cbf = defaultCbf();
  constexpr double kGamma = 1.0;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> beyond(0.0, 0.05);
  std::uniform_real_distribution<double> floor_draw(0.0, 0.02);
  std::uniform_real_distribution<double> margin_draw(0.0, 0.02);
  std::bernoulli_distribution sign;
  int held = 0;
  int smaller_face = 0;
  for (const RandomCase& c : randomCases(29, 5000)) {
    const Point2 o((sign(rng) ? 1.0 : -1.0) * (cbf.halfLength() + beyond(rng)),
                   (sign(rng) ? 1.0 : -1.0) * (cbf.halfWidth() + beyond(rng)));
    const double floor = std::min(floor_draw(rng), cbf.barrier(o));
    const double co = std::cos(c.x.z());
    const double si = std::sin(c.x.z());
    const Point2 p(c.x.x() + co * o.x() - si * o.y(), c.x.y() + si * o.x() + co * o.y());
    ASSERT_NEAR((FootprintCbf::bodyFramePoint(c.x, p) - o).norm(), 0.0, 1e-12);
    const int face = cbf.rowFace(c.x, c.u, p, kGamma, floor, RowFace::kLargestRow,
                                 margin_draw(rng));
    if (cbf.row(c.x, c.u, p, face, kGamma, floor) < 0.0) continue;
    ++held;
    if (face != cbf.activeFace(o)) ++smaller_face;
    State x = c.x;
    for (int i = 0; i < 10; ++i) x = iwander_cbmpc::propagate(x, c.u, 1e-4);
    const double after = cbf.barrier(FootprintCbf::bodyFramePoint(x, p));
    EXPECT_GE(after, floor - 1e-5) << "x " << c.x.transpose() << " O " << o.transpose()
                                   << " u " << c.u.transpose() << " face " << face;
  }
  EXPECT_GT(held, 500);
  EXPECT_GT(smaller_face, 100);  // the rule did take the smaller face often enough to matter
}
