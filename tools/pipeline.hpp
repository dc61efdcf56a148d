// SPDX-License-Identifier: GPL-3.0-or-later
//
// What several subcommands share: reading inputs that must match the
// calibration, JSON of planned paths, pictures of maps with paths drawn.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/freespace.hpp>
#include <catageo/planning.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace catageo::cli {

/// Keeps stderr (fd 2) pointed at /dev/null while it lives: the decoders'
/// own messages (libpng, libjpeg, FFmpeg, GStreamer) stay off it, and the
/// error reaches the user once, through an exception. Only the thread that
/// reads inputs uses it; no other thread of the CLI writes to stderr.
class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

/// catageo::readImage, quietly.
cv::Mat readImageQuietly(const std::string& path, int flags);

/// Throws DataError unless the image has the calibration's size.
void checkImageSize(const cv::Mat& image, const std::string& path, const UnifiedCamera& camera);

/// Reads a colour image (grey images are expanded) of the calibration's
/// size, refused from its header before decoding when the size differs.
cv::Mat readCameraImage(const std::string& path, const UnifiedCamera& camera);
/// Reads a mask (8-bit, one channel) of the calibration's size, the same way.
cv::Mat readCameraMask(const std::string& path, const UnifiedCamera& camera);

/// "sphere", "floor", "euclidean" to PathMetric; "riemannian" = floor when
/// the calibration has floor_height, else sphere.
PathMetric pathMetricOf(const std::string& name, const UnifiedCamera& camera);

/// The figures of a free space: free pixels, holes, the threshold, the rule
/// that chose it (threshold_method) and its confidence, the warnings.
nlohmann::json freeSpaceJson(const FreeSpace& free);

/// A start or goal as the user gave it: a pixel (X,Y), the robot itself
/// ("robot": robotPixel), or a floor point of the robot frame in metres.
struct PlanPoint {
  cv::Point2d pixel;
  std::string given;  ///< how it was given when not as a pixel ("--goal-m 1,0.5"), named in errors
};

/// planner.plan(); a PlanningError about a point given in metres or as the
/// robot names the option it came from.
PlannedPath planBetween(const PathPlanner& planner, const PlanPoint& start, const PlanPoint& goal,
                        cv::OutputArray potential = cv::noArray());

/// The JSON of a planned path: path in pixels (and on the floor), lengths,
/// clearance figures, velocity profile; with floor_height the path for a
/// controller in the robot frame (path_m, poses, s_m, clearance_along_m,
/// velocity_mps) and the frame's definition. Without `points`, none of the
/// per-point arrays (path, path_floor_m, velocity_profile, path_m, poses,
/// s_m, clearance_along_m, velocity_mps): the figures of a path, for
/// summaries (a frame's report, where the arrays cost a few ms a frame).
nlohmann::json pathJson(const PlannedPath& path, const UnifiedCamera& camera, bool points = true);

/// The path for a controller as CSV: a header line
/// "s_m,x,y,yaw,clearance_m,velocity_mps", then one line per point of
/// path_m, every number exact (17 significant digits; nan where the
/// clearance is not defined).
std::string pathCsv(const PlannedPath& path);


/// The unit of a metric's lengths: "m" (floor), "rad" (sphere), "px".
const char* metricUnit(PathMetric metric);

/// The colour-bar labels of F1 and F2 in a metric: "clearance F1 [m]",
/// "weighted distance F2 [m]" (rad, px).
std::string clearanceLabel(PathMetric metric);
std::string potentialLabel(PathMetric metric);

/// A float map coloured with viridis (NaN black), paths drawn on it as by
/// drawPaths, and a colour bar appended on the right: `label` (what the
/// map is, with its unit) and the values at its ends. The map's pixels
/// keep their coordinates.
cv::Mat colourMap(const cv::Mat& map, const std::vector<std::vector<cv::Point2d>>& paths,
                  const std::vector<cv::Scalar>& colours, const std::string& label);

/// Paths drawn over an image (grey masks are expanded to colour): each a
/// polyline in its colour, its start a green disc, its goal a magenta
/// square, and a legend in the top-left corner naming the paths by their
/// colour (kRiemannianColour "Riemannian", kEuclideanColour "Euclidean")
/// and the two markers.
cv::Mat drawPaths(const cv::Mat& image, const std::vector<std::vector<cv::Point2d>>& paths,
                  const std::vector<cv::Scalar>& colours);
/// The same for paths in pieces (a view's seam cuts them): one polyline
/// per piece, the start at the first piece's first point, the goal at the
/// last piece's last point; nothing is drawn between pieces.
cv::Mat drawPaths(const cv::Mat& image, const std::vector<std::vector<std::vector<cv::Point2d>>>& paths,
                  const std::vector<cv::Scalar>& colours);

/// A scale bar in metres (1, 2 or 5 times a power of ten, about a fifth of
/// the width) drawn in the bottom-left corner of a bird's-eye picture of
/// `px_per_m` pixels per metre (grey images are expanded to colour).
cv::Mat withScaleBar(const cv::Mat& picture, double px_per_m);

/// The colours (BGR) of the start and goal markers.
extern const cv::Scalar kStartColour, kGoalColour;

/// Colours of the Riemannian and Euclidean paths (BGR): red and blue, as in
/// the paper's figures.
extern const cv::Scalar kRiemannianColour, kEuclideanColour;

}  // namespace catageo::cli
