// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/navigator.hpp>

#include <chrono>

namespace catageo {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

struct Navigator::Impl {
  UnifiedCamera camera;
  NavigatorOptions options;
  FreeSpaceExtractor extractor;

  Impl(const UnifiedCamera& c, const NavigatorOptions& o) : camera(c), options(o), extractor(c, o.free_space) {
    options.euclidean.metric = PathMetric::Euclidean;
  }
};

Navigator::Navigator(const UnifiedCamera& camera, const NavigatorOptions& options)
    : impl_(std::make_unique<Impl>(camera, options)) {}
Navigator::~Navigator() = default;
Navigator::Navigator(Navigator&&) noexcept = default;
Navigator& Navigator::operator=(Navigator&&) noexcept = default;

const UnifiedCamera& Navigator::camera() const { return impl_->camera; }
const NavigatorOptions& Navigator::options() const { return impl_->options; }

FreeSpace Navigator::freeSpace(cv::InputArray image) { return impl_->extractor.extract(image); }

NavigationFrame Navigator::process(cv::InputArray image, const cv::Point2d& start, const cv::Point2d& goal) {
  NavigationFrame frame;
  process(image, start, goal, frame);
  return frame;
}

void Navigator::process(cv::InputArray image, const cv::Point2d& start, const cv::Point2d& goal,
                        NavigationFrame& frame) {
  Impl& d = *impl_;
  const auto t0 = Clock::now();
  frame = NavigationFrame();
  auto t = Clock::now();
  frame.free_space = d.extractor.extract(image);
  frame.seconds.free_space = since(t);
  t = Clock::now();
  frame.space = std::make_shared<const FreeSpaceMesh>(frame.free_space.mask, d.camera, d.options.mesh,
                                                      d.options.riemannian.floor_radius);
  frame.seconds.mesh = since(t);
  t = Clock::now();
  frame.riemannian = PathPlanner(frame.space, d.options.riemannian).plan(start, goal);
  frame.seconds.riemannian = since(t);
  if (d.options.compare_euclidean) {
    t = Clock::now();
    frame.euclidean = PathPlanner(frame.space, d.options.euclidean).plan(start, goal);
    frame.seconds.euclidean = since(t);
  }
  frame.seconds.total = since(t0);
}

}  // namespace catageo
