#include "ropetrack/offline/mask_view.hpp"

#include <opencv2/imgproc.hpp>

namespace ropetrack::offline {
namespace {

void caption(cv::Mat& panel, const std::string& text, int line) {
  const cv::Point at(10, 24 + 22 * line);
  cv::putText(panel, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(panel, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
}

}  // namespace

MaskView::MaskView(const perception::PerceptionOptions& options)
    : options_(options), front_(options), segmenter_(options.segmentation) {}

cv::Mat MaskView::draw(const RgbdFrame& frame) {
  const int w = frame.bgr.cols, h = frame.bgr.rows;
  cv::Mat out(h, 3 * w, CV_8UC3, cv::Scalar(0, 0, 0));
  frame.bgr.copyTo(out(cv::Rect(0, 0, w, h)));
  cv::Mat image = out(cv::Rect(0, 0, w, h));
  caption(image, "frame " + std::to_string(frame.sequence), 0);
  draw_masks(frame).copyTo(out(cv::Rect(w, 0, 2 * w, h)));
  return out;
}

cv::Mat MaskView::note_panels(cv::Size frame_size, const std::string& line1, const std::string& line2) {
  cv::Mat out(frame_size.height, 2 * frame_size.width, CV_8UC3, cv::Scalar(40, 40, 40));
  caption(out, line1, 0);
  if (!line2.empty()) caption(out, line2, 1);
  return out;
}

cv::Mat MaskView::draw_masks(const RgbdFrame& frame) {
  const perception::FrontEndResult fe = front_.process(frame);
  const int w = frame.bgr.cols, h = frame.bgr.rows;
  cv::Mat out(h, 2 * w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat hsv;
  segmenter_.segment(frame.bgr, frame.depth_mm, hsv);
  cv::Mat panel = out(cv::Rect(0, 0, w, h));
  cv::cvtColor(hsv, panel, cv::COLOR_GRAY2BGR);
  const auto& s = options_.segmentation;
  caption(panel,
          "perception.segmentation: hue " + std::to_string(s.hue_min) + ".." + std::to_string(s.hue_max) +
              ", saturation >= " + std::to_string(s.saturation_min),
          0);
  caption(panel,
          std::to_string(cv::countNonZero(hsv == 255)) + " rope-coloured pixels with depth, " +
              std::to_string(cv::countNonZero(hsv == perception::kRopeColorNoDepth)) + " without",
          1);

  cv::Mat fg_panel = out(cv::Rect(w, 0, w, h));
  if (fe.status == perception::FrontEndStatus::kOk || front_.background_ready()) {
    const cv::Mat& fg = front_.background().raw_foreground();
    if (fg.size() == frame.bgr.size()) cv::cvtColor(fg, fg_panel, cv::COLOR_GRAY2BGR);
    caption(fg_panel, "foreground (differs from the background)", 0);
    caption(fg_panel, std::to_string(fg.empty() ? 0 : cv::countNonZero(fg)) + " pixels", 1);
  } else {
    caption(fg_panel,
            "capturing the background: " + std::to_string(front_.background().frames_added()) + " of " +
                std::to_string(options_.background.frames) + " frames",
            0);
    if (!fe.message.empty()) caption(fg_panel, fe.message.substr(0, 60), 1);
  }
  return out;
}

}  // namespace ropetrack::offline
