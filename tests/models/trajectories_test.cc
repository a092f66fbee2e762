#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "common/temp_path.h"

#include "kinetune/models/circle_trajectory.h"
#include "kinetune/models/lemniscate_trajectory.h"
#include "kinetune/models/reference_series.h"
#include "kinetune/models/sampled_trajectory.h"

namespace kinetune::models {
namespace {

// The paper quotes the "initial" reference poses to two or three digits; they are the
// reference at t = dt = 0.5 s (paper-preset section 2). The paper truncates some digits
// (0.797 -> 0.79) and rounds others (0.04998 -> 0.05), so each value must agree within one
// unit of its last quoted digit.
TEST(CircleTrajectory, ReferenceAtHalfSecondIsThePapersInitialPose) {
  const CircleTrajectory circle{CircleParams{}};
  const ReferenceSample r = circle.At(0.5);
  EXPECT_NEAR(r.pose.x, 0.99, 0.01);  // paper: 0.9[9] (the preset's reading of "0.9")
  EXPECT_NEAR(r.pose.y, 0.05, 0.01);
  EXPECT_NEAR(r.pose.theta, 1.62, 0.01);
}

TEST(LemniscateTrajectory, ReferenceAtHalfSecondIsThePapersInitialPose) {
  const LemniscateTrajectory lemniscate{LemniscateParams{}};
  const ReferenceSample r = lemniscate.At(0.5);
  EXPECT_NEAR(r.pose.x, 0.79, 0.01);
  EXPECT_NEAR(r.pose.y, 0.12, 0.01);
  EXPECT_NEAR(r.pose.theta, 1.21, 0.01);
}

TEST(CircleTrajectory, FeedforwardIsTheCirclesSpeeds) {
  const CircleTrajectory circle{CircleParams{.radius_m = 2.0, .angular_rate_radps = 0.25}};
  const ReferenceSample r = circle.At(3.0);
  EXPECT_DOUBLE_EQ(r.twist.v, 0.5);
  EXPECT_DOUBLE_EQ(r.twist.omega, 0.25);
  EXPECT_DOUBLE_EQ(r.pose.x, 2.0 * std::cos(0.75));
  EXPECT_DOUBLE_EQ(r.pose.theta, std::numbers::pi / 2 + 0.75);
}

// The analytic heading and feedforward twist against central differences of the positions.
TEST(LemniscateTrajectory, HeadingAndTwistMatchFiniteDifferences) {
  const LemniscateTrajectory path{LemniscateParams{}};
  const double h = 1e-5;
  for (double t : {0.0, 3.0, 11.0, 18.75, 26.0, 40.0}) {
    const Pose<double> a = path.At(t - h).pose;
    const Pose<double> b = path.At(t + h).pose;
    const ReferenceSample r = path.At(t);
    const double dx = (b.x - a.x) / (2 * h);
    const double dy = (b.y - a.y) / (2 * h);
    EXPECT_NEAR(std::remainder(r.pose.theta - std::atan2(dy, dx), 2 * std::numbers::pi), 0.0,
                1e-8)
        << t;  // due west, +pi and -pi are the same heading
    EXPECT_NEAR(r.twist.v, std::hypot(dx, dy), 1e-8) << t;
    // Turn rate: derivative of the (unwrapped) heading.
    double dtheta = path.At(t + h).pose.theta - path.At(t - h).pose.theta;
    dtheta -= 2 * std::numbers::pi * std::round(dtheta / (2 * std::numbers::pi));
    EXPECT_NEAR(r.twist.omega, dtheta / (2 * h), 1e-6) << t;
  }
}

TEST(Trajectories, InvalidParamsAreRejectedByName) {
  EXPECT_THROW(CircleTrajectory(CircleParams{.radius_m = -1}), std::invalid_argument);
  try {
    LemniscateTrajectory(LemniscateParams{.period_s = 0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "trajectory.period_s = 0; must be a finite number > 0");
  }
}

TEST(ReferenceSeries, SamplesEveryDt) {
  const CircleTrajectory circle{CircleParams{}};
  const auto samples = SampleReference(circle, 0.5, 4);
  ASSERT_EQ(samples.size(), 4u);
  EXPECT_DOUBLE_EQ(samples[3].pose.x, std::cos(0.15));
}

TEST(ReferenceSeries, FiniteDifferenceHeadings) {
  const LemniscateTrajectory path{LemniscateParams{}};
  const auto backward = SampleReference(path, 0.5, 5, HeadingMode::kFdBackward);
  const auto forward = SampleReference(path, 0.5, 5, HeadingMode::kFdForward);
  const auto central = SampleReference(path, 0.5, 5, HeadingMode::kFdCentral);
  auto heading = [&](double t0, double t1) {
    const Pose<double> a = path.At(t0).pose, b = path.At(t1).pose;
    return std::atan2(b.y - a.y, b.x - a.x);
  };
  EXPECT_DOUBLE_EQ(backward[2].pose.theta, heading(0.5, 1.0));
  EXPECT_DOUBLE_EQ(forward[2].pose.theta, heading(1.0, 1.5));
  EXPECT_DOUBLE_EQ(central[2].pose.theta, heading(0.5, 1.5));
  EXPECT_EQ(ToString(HeadingModeFromString("fd_central")), "fd_central");
  EXPECT_THROW(HeadingModeFromString("spline"), std::invalid_argument);
}

class SampledTrajectoryTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    const auto path =
        kinetune::test_support::TestTempPath("kinetune-traj-" + std::to_string(counter_++));
    std::ofstream(path) << text;
    files_.push_back(path);
    return path.string();
  }
  void TearDown() override {
    for (const auto& f : files_) std::filesystem::remove(f);
  }
  std::vector<std::filesystem::path> files_;
  int counter_ = 0;
};

TEST_F(SampledTrajectoryTest, ReadsCsvAndInterpolates) {
  const auto traj = SampledTrajectory::FromCsvFile(
      Write("t,x,y,theta\n# a comment\n0, 0, 0, 0\n1, 1, 0, 0\n\n2, 1, 1, 1.5707963267948966\n"));
  ASSERT_EQ(traj.samples().size(), 3u);
  const ReferenceSample mid = traj.At(0.5);
  EXPECT_DOUBLE_EQ(mid.pose.x, 0.5);
  EXPECT_DOUBLE_EQ(mid.twist.v, 1.0);
  EXPECT_DOUBLE_EQ(mid.twist.omega, 0.0);
  const ReferenceSample later = traj.At(1.5);
  EXPECT_DOUBLE_EQ(later.pose.y, 0.5);
  EXPECT_DOUBLE_EQ(later.pose.theta, std::numbers::pi / 4);
  EXPECT_DOUBLE_EQ(later.twist.omega, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(traj.At(2.0).pose.y, 1.0);
  EXPECT_THROW(traj.At(2.5), std::out_of_range);
}

TEST_F(SampledTrajectoryTest, UnwrapsHeadingsBeforeInterpolating) {
  const auto traj = SampledTrajectory::FromCsvFile(Write("0,0,0,3.1\n1,-1,0,-3.1\n"));
  // 3.1 -> -3.1 is a turn of 2 pi - 6.2 = 0.083 rad, not -6.2 rad.
  EXPECT_NEAR(traj.At(1.0).pose.theta - 3.1, 2 * std::numbers::pi - 6.2, 1e-12);
}

TEST_F(SampledTrajectoryTest, BadFilesGiveClearErrors) {
  auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message([&] { SampledTrajectory::FromCsvFile("/nonexistent/path.csv"); }),
            "trajectory file '/nonexistent/path.csv' cannot be opened");
  const std::string nonmonotone = Write("0,0,0,0\n1,1,0,0\n1,2,0,0\n");
  EXPECT_NE(message([&] { SampledTrajectory::FromCsvFile(nonmonotone); })
                .find("sample 2: t = 1 after t = 1; times must be strictly increasing"),
            std::string::npos);
  const std::string with_nan = Write("0,0,0,0\n1,nan,0,0\n2,1e999,0,0\n");
  EXPECT_NE(message([&] { SampledTrajectory::FromCsvFile(with_nan); })
                .find(":2: x = \"nan\"; must be a finite number"),
            std::string::npos);
  const std::string bad_row = Write("t,x,y,theta\n0,0,0,0\n1,1,zero,0\n");
  EXPECT_NE(message([&] { SampledTrajectory::FromCsvFile(bad_row); })
                .find(":3: y = \"zero\"; must be a finite number"),
            std::string::npos);
  const std::string three_fields = Write("0,0,0\n");
  EXPECT_NE(message([&] { SampledTrajectory::FromCsvFile(three_fields); })
                .find(":1: expected four numbers 't,x,y,theta', found 3 fields"),
            std::string::npos);
  const std::string one_row = Write("0,0,0,0\n");
  EXPECT_NE(message([&] { SampledTrajectory::FromCsvFile(one_row); })
                .find("has 1 samples; must have at least 2"),
            std::string::npos);
}

TEST_F(SampledTrajectoryTest, HorizonBeyondTheSamplesIsAnError) {
  const auto traj = SampledTrajectory::FromCsvFile(Write("0,0,0,0\n1,1,0,0\n"));
  EXPECT_NO_THROW(SampleReference(traj, 0.5, 3));
  EXPECT_THROW(SampleReference(traj, 0.5, 4), std::invalid_argument);
}

}  // namespace
}  // namespace kinetune::models
