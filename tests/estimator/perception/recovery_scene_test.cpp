// Algorithm 1 on synthetic scenes against ground truth: coverage of the true centreline under the
// arm. (No ghosts after the rope slides out from under a still occluder: tracker_test, where
// the closed loop prunes them.)
#include <catch2/catch.hpp>

#include <cstdlib>
#include <limits>

#include "ropetrack/estimator/perception/front_end.hpp"
#include "ropetrack/synthetic/scene.hpp"

using namespace ropetrack;

namespace {

// Fraction of the true centreline (finely resampled) with a cloud point within `radius`.
double coverage(const perception::LabeledCloud& cloud, const Eigen::MatrixX3d& truth, double radius,
                bool observed_only) {
  int covered = 0, total = 0;
  for (Eigen::Index i = 0; i + 1 < truth.rows(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::RowVector3d c = truth.row(i) + (truth.row(i + 1) - truth.row(i)) * (k / 4.0);
      ++total;
      for (int p = 0; p < cloud.size(); ++p) {
        if (observed_only && cloud.recovered[static_cast<size_t>(p)]) continue;
        if ((cloud.points.row(p) - c).norm() < radius) {
          ++covered;
          break;
        }
      }
    }
  }
  return covered / static_cast<double>(total);
}

}  // namespace

TEST_CASE("arm over half the rope: recovered cloud covers >= 90 %, raw <= 60 %", "[perception][recovery][scene]") {
  const auto scene = synthetic::Scene::make("arm_over");
  perception::PerceptionOptions o;
  o.background.frames = scene.background_frames();
  perception::PerceptionFrontEnd fe(o);
  int checked = 0;
  double worst_recovered = 1.0, best_raw = 0.0;
  for (int i = 0; i < scene.frame_count(); ++i) {
    const auto sf = scene.render(i);
    const auto r = fe.process(sf.frame);
    if (r.status != perception::FrontEndStatus::kOk || sf.truth.occluded_fraction < 0.45) continue;
    ++checked;
    worst_recovered = std::min(worst_recovered, coverage(r.cloud, sf.truth.nodes, 0.01, false));
    best_raw = std::max(best_raw, coverage(r.cloud, sf.truth.nodes, 0.01, true));
  }
  REQUIRE(checked > 20);
  INFO("frames with the arm over >= 45 % of the rope: " << checked << "; worst recovered coverage " << worst_recovered
                                                        << ", best raw coverage " << best_raw);
  CHECK(worst_recovered >= 0.90);
  CHECK(best_raw <= 0.60);
}

TEST_CASE("a recovered piece no longer touching the observed rope is dropped", "[perception][recovery]") {
  perception::CloudRecovery recovery(perception::RecoveryOptions{});
  cv::Mat depth(40, 80, CV_16UC1, cv::Scalar(900));
  cv::Mat fg = cv::Mat::zeros(40, 80, CV_8UC1);
  fg(cv::Rect(30, 0, 20, 40)).setTo(255);  // a still occluder over x in [30, 50)
  cv::Mat seen = cv::Mat::zeros(40, 80, CV_8UC1);
  seen(cv::Rect(0, 10, 80, 1)).setTo(255);
  recovery.update(seen, depth, cv::Mat::zeros(40, 80, CV_8UC1));  // rope along y = 10
  cv::Mat now = seen.clone();
  now(cv::Rect(30, 10, 20, 1)).setTo(0);  // hidden under the occluder
  CHECK(recovery.update(now, depth, fg).recovered == 20);
  // The rope slides to y = 30: the hidden piece at y = 10 touches nothing observed any more.
  cv::Mat moved = cv::Mat::zeros(40, 80, CV_8UC1);
  moved(cv::Rect(0, 30, 30, 1)).setTo(255);
  moved(cv::Rect(50, 30, 30, 1)).setTo(255);
  const auto c = recovery.update(moved, depth, fg);
  CHECK(c.recovered == 0);
  CHECK(c.discarded >= 20);
}
