#include <catch2/catch.hpp>

#include <cmath>

#include "ropetrack/estimator/perception/downsample.hpp"
#include "ropetrack/estimator/perception/recovery.hpp"

using namespace ropetrack;

TEST_CASE("voxel downsampling averages per voxel, keeps labels, bounds the size", "[perception][downsample]") {
  CameraIntrinsics k;
  cv::Mat labels = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::Mat depth = cv::Mat::zeros(480, 640, CV_16UC1);
  // A horizontal line of 400 pixels at 1 m: 400 px * 1/525 m = 0.76 m.
  for (int x = 100; x < 500; ++x) {
    labels.at<uint8_t>(240, x) = x < 300 ? perception::kPixelObserved : perception::kPixelRecovered;
    depth.at<uint16_t>(240, x) = 1000;
  }
  perception::DownsampleOptions o;
  o.voxel_size = 0.01;
  perception::VoxelDownsampler ds(o);
  perception::LabeledCloud cloud;
  ds.run(labels, depth, k, cloud);
  CHECK(cloud.size() >= 76);
  CHECK(cloud.size() <= 78);
  for (int i = 0; i < cloud.size(); ++i) {
    CHECK(cloud.points(i, 2) == Approx(1.0).margin(1e-6));
    CHECK(std::abs(cloud.points(i, 1) - (240 - k.cy) / k.fy) < 1e-6);
  }
  // Left part observed, right part recovered.
  int recovered = cloud.recovered_count();
  CHECK(recovered >= 36);
  CHECK(recovered <= 40);

  o.max_points = 20;
  perception::VoxelDownsampler bounded(o);
  bounded.run(labels, depth, k, cloud);
  CHECK(cloud.size() <= 20);
  CHECK(bounded.last_voxel_size() > 0.01);

  // Deterministic.
  perception::LabeledCloud again;
  bounded.run(labels, depth, k, again);
  CHECK(again.points == cloud.points);
}

TEST_CASE("an empty label image gives an empty cloud", "[perception][downsample]") {
  perception::VoxelDownsampler ds(perception::DownsampleOptions{});
  perception::LabeledCloud cloud;
  ds.run(cv::Mat::zeros(48, 64, CV_8UC1), cv::Mat::zeros(48, 64, CV_16UC1), CameraIntrinsics{}, cloud);
  CHECK(cloud.size() == 0);
}

TEST_CASE("absurd intrinsics (tiny focal length) give a bounded, finite cloud", "[perception][downsample]") {
  // Found by the tracker fuzzer: a voxel index past int64's range was undefined behaviour
  // (UBSan: float-cast-overflow). Such points now go to the outermost voxel, or are dropped when
  // they leave float range.
  for (const double fx : {1e-6, 1e-30}) {
    CameraIntrinsics k;
    k.fx = k.fy = fx;
    cv::Mat labels(48, 64, CV_8UC1, cv::Scalar(perception::kPixelObserved));
    cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(1000));
    perception::VoxelDownsampler ds(perception::DownsampleOptions{});
    perception::LabeledCloud cloud;
    ds.run(labels, depth, k, cloud);
    CHECK(cloud.size() > 0);  // at least the pixels on the principal axis' column and row
    CHECK(cloud.points.allFinite());
  }
}

TEST_CASE("an all-rope view gives a bounded cloud from a bounded number of pixels", "[perception][downsample]") {
  // A view that is rope-coloured everywhere (or a colour filter that accepts everything): 307,200
  // labelled pixels. The cloud stays within max_points, and the voxel grew in few steps.
  CameraIntrinsics k;
  k.fx = k.fy = 525;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  cv::Mat labels(480, 640, CV_8UC1, cv::Scalar(perception::kPixelObserved));
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(900));
  perception::DownsampleOptions options;
  perception::VoxelDownsampler ds(options);
  perception::LabeledCloud cloud;
  ds.run(labels, depth, k, cloud);
  CHECK(cloud.size() > 0);
  CHECK(cloud.size() <= options.max_points);
  // The square-root step lands near the fitting size: within two 1.25 steps of the smallest
  // voxel that fits a 0.98 m x 0.74 m plane into max_points voxels.
  const double fitting = std::sqrt((640 * 0.9 / 525) * (480 * 0.9 / 525) / options.max_points);
  CHECK(ds.last_voxel_size() < fitting * 1.25 * 1.25);
}
