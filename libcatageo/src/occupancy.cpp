// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/io.hpp>
#include <catageo/occupancy.hpp>

#include "footprint.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

namespace catageo {
namespace {

constexpr int kMaxCellsPerSide = 16384;

// What a ray on the floor meets at one point.
enum class Seen {
  Footprint,  // hidden by the blind spot or the robot's body
  Free,       // seen, and free in the mask
  Obstacle,   // seen, and not free
  Unseen      // beyond the rim, the horizon or the floor's radius, outside the image
};

cv::Mat checkedMask(cv::InputArray in, const UnifiedCamera& camera) {
  const cv::Mat m = in.getMat();
  if (m.empty() || m.type() != CV_8U)
    throw DataError("mask", "", "the free-space mask must be an 8-bit single-channel image");
  if (m.size() != camera.imageSize())
    throw DataError("mask", "", "the free-space mask is " + std::to_string(m.cols) + "x" +
                                  std::to_string(m.rows) + " but the calibration is " +
                                  std::to_string(camera.imageSize().width) + "x" +
                                  std::to_string(camera.imageSize().height));
  return m;
}

class FloorRays {
 public:
  FloorRays(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Mat& mask, const cv::Mat& body)
      : camera_(camera), floor_(floor), frame_(RobotFrame::of(camera, floor)), mask_(mask), body_(body) {}

  // The class of floor point (x, y) of the robot frame, and its pixel u.
  // The point is classified as its nearest pixel is: the mask, the body
  // mask and the camera's domain (domainMask) are all sampled at pixel
  // centres, so a mask whose hole is exactly the blind spot meets no
  // obstacle at the blind spot's edge.
  Seen at(double x, double y, cv::Vec2d& u) const {
    if (std::hypot(x, y) > floor_.max_radius) return Seen::Unseen;
    const cv::Vec3d X = frame_.toSphere(cv::Vec3d(x, y, 0.0));
    if (!camera_.project(X, u)) return Seen::Unseen;
    const int i = cvRound(u[0]), j = cvRound(u[1]);
    if (i < 0 || j < 0 || i >= mask_.cols || j >= mask_.rows) return Seen::Unseen;
    const cv::Point2d centre(i, j);
    if (camera_.radius(centre) <= camera_.parameters().blind_radius) return Seen::Footprint;
    if (!body_.empty() && body_.at<uchar>(j, i) != 0) return Seen::Footprint;
    if (!camera_.inMirror(centre)) return Seen::Unseen;
    return mask_.at<uchar>(j, i) != 0 ? Seen::Free : Seen::Obstacle;
  }

 private:
  const UnifiedCamera& camera_;
  const FloorPlane& floor_;
  RobotFrame frame_;
  cv::Mat mask_, body_;
};

// The distance from the origin along unit direction d to the edge of the
// rectangle [x0, x1] x [y0, y1] that contains the origin.
double exitDistance(const cv::Vec2d& d, double x0, double x1, double y0, double y1) {
  double t = std::numeric_limits<double>::infinity();
  if (d[0] > 1e-12) t = std::min(t, x1 / d[0]);
  if (d[0] < -1e-12) t = std::min(t, x0 / d[0]);
  if (d[1] > 1e-12) t = std::min(t, y1 / d[1]);
  if (d[1] < -1e-12) t = std::min(t, y0 / d[1]);
  return t;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", v == 0.0 ? 0.0 : v);  // no "-0"
  return buf;
}

// A YAML scalar for a file name: bare when it is plain, else double-quoted.
std::string yamlString(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '/';
  }) && s[0] != '-';
  if (plain) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string baseName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

cv::Point2d OccupancyGrid::cellCentre(int row, int col) const {
  return {origin.x + (col + 0.5) * resolution, origin.y + (row + 0.5) * resolution};
}

bool OccupancyGrid::cellOf(const cv::Point2d& xy, int& row, int& col) const {
  const double c = std::floor((xy.x - origin.x) / resolution), r = std::floor((xy.y - origin.y) / resolution);
  if (!(c >= 0 && r >= 0 && c < cells.cols && r < cells.rows)) return false;
  row = static_cast<int>(r);
  col = static_cast<int>(c);
  return true;
}

int OccupancyGrid::count(signed char value) const {
  int n = 0;
  for (int i = 0; i < cells.rows; ++i)
    for (int j = 0; j < cells.cols; ++j) n += cells.at<signed char>(i, j) == value;
  return n;
}

OccupancyGrid occupancyGrid(cv::InputArray free_mask, const UnifiedCamera& camera, const FloorPlane& floor,
                            const OccupancyOptions& options) {
  const double r = options.resolution;
  if (!(r > 0.0) || !std::isfinite(r))
    throw InvalidArgument("occupancy grid: the resolution must be > 0 m, not " + number(r));
  const cv::Size size = options.size;
  if (size.width < 1 || size.height < 1 || size.width > kMaxCellsPerSide || size.height > kMaxCellsPerSide)
    throw InvalidArgument("occupancy grid: the size must be 1 to " + std::to_string(kMaxCellsPerSide) +
                          " cells a side, not " + std::to_string(size.width) + "x" + std::to_string(size.height));
  if (options.footprint != OccupancyGrid::kFree && options.footprint != OccupancyGrid::kUnknown)
    throw InvalidArgument("occupancy grid: the footprint must be free (0) or unknown (-1)");
  if (!(floor.height > 0.0)) throw InvalidArgument("occupancy grid: the floor height must be > 0 m");
  // The gap between extracted free space and the footprint is no obstacle.
  const cv::Mat mask = detail::joinFootprint(checkedMask(free_mask, camera) != 0, camera.robotFootprint());
  const cv::Mat body = camera.parameters().body_mask;  // validated by the camera: CV_8U of its size, or empty

  OccupancyGrid grid;
  grid.resolution = r;
  grid.origin = {-size.width * r / 2.0, -size.height * r / 2.0};
  grid.cells.create(size, CV_8S);
  const double x0 = grid.origin.x, x1 = -x0, y0 = grid.origin.y, y1 = -y0;

  // Per cell: a ray saw free floor, a ray crossed the footprint, a ray met
  // the foot of an obstacle.
  cv::Mat seen = cv::Mat::zeros(size, CV_8U), footprint = cv::Mat::zeros(size, CV_8U),
          foot = cv::Mat::zeros(size, CV_8U);
  const auto mark = [&](cv::Mat& flags, double x, double y) {
    int row, col;
    if (grid.cellOf({x, y}, row, col)) flags.at<uchar>(row, col) = 1;
  };

  const FloorRays rays(camera, floor, mask, body);
  const double reach = std::min(std::hypot(x1, y1), floor.max_radius);
  // Rays at most half a cell apart where they leave the grid; samples at
  // most a quarter of a cell and about half a pixel apart along each ray.
  const int n_rays = std::max(720, static_cast<int>(std::ceil(2.0 * CV_PI * reach / (0.5 * r))));
  const double max_step = 0.25 * r, min_step = 1e-5;
  for (int k = 0; k < n_rays; ++k) {
    const double a = 2.0 * CV_PI * k / n_rays;
    const cv::Vec2d d(std::cos(a), std::sin(a));
    const double end = std::min(exitDistance(d, x0, x1, y0, y1), floor.max_radius);
    bool in_footprint = true;
    double rho = 0.0, step = max_step, prev_rho = 0.0;
    cv::Vec2d u, prev_u;
    bool have_prev = false;
    while (rho <= end) {
      const Seen s = rays.at(rho * d[0], rho * d[1], u);
      // Keep successive samples within about half a pixel of each other.
      if (have_prev && s != Seen::Unseen) {
        const double moved = cv::norm(u - prev_u);
        if (moved > 0.7 && step > min_step) {
          step *= 0.5;
          rho = prev_rho + step;
          continue;
        }
        if (moved < 0.3) step = std::min(max_step, step * 2.0);
      }
      bool stop = false;
      if (s == Seen::Footprint && !in_footprint) stop = true;  // the body hides the floor: unknown
      else if (s == Seen::Footprint) mark(footprint, rho * d[0], rho * d[1]);
      else if (s == Seen::Free) mark(seen, rho * d[0], rho * d[1]);
      else stop = true;
      if (s != Seen::Footprint) in_footprint = false;
      if (stop) {
        if (s == Seen::Obstacle) {
          // The foot: the first obstacle point after the last free one.
          double lo = have_prev ? prev_rho : 0.0, hi = rho;
          for (int it = 0; it < 8; ++it) {
            const double mid = 0.5 * (lo + hi);
            cv::Vec2d um;
            const Seen sm = rays.at(mid * d[0], mid * d[1], um);
            (sm == Seen::Free || sm == Seen::Footprint ? lo : hi) = mid;
          }
          mark(foot, hi * d[0], hi * d[1]);
        }
        break;
      }
      prev_rho = rho;
      prev_u = u;
      have_prev = true;
      rho += step;
    }
  }
  for (int i = 0; i < size.height; ++i)
    for (int j = 0; j < size.width; ++j)
      grid.cells.at<signed char>(i, j) = foot.at<uchar>(i, j)        ? OccupancyGrid::kOccupied
                                         : seen.at<uchar>(i, j)      ? OccupancyGrid::kFree
                                         : footprint.at<uchar>(i, j) ? options.footprint
                                                                     : OccupancyGrid::kUnknown;
  return grid;
}

std::string occupancyPgm(const OccupancyGrid& grid) {
  if (grid.cells.empty() || grid.cells.type() != CV_8S)
    throw InvalidArgument("occupancy grid: the cells must be a non-empty CV_8S matrix");
  std::string out = "P5\n# CREATOR: libcatageo " + number(grid.resolution) + " m/pix\n" +
                    std::to_string(grid.cells.cols) + " " + std::to_string(grid.cells.rows) + "\n255\n";
  const size_t header = out.size();
  out.resize(header + grid.cells.total());
  size_t k = header;
  for (int i = grid.cells.rows - 1; i >= 0; --i)  // the image's top row is the grid's last
    for (int j = 0; j < grid.cells.cols; ++j) {
      const signed char v = grid.cells.at<signed char>(i, j);
      out[k++] = static_cast<char>(v == OccupancyGrid::kFree ? 254 : v == OccupancyGrid::kOccupied ? 0 : 205);
    }
  return out;
}

std::string occupancyYaml(const OccupancyGrid& grid, const std::string& image) {
  return "image: " + yamlString(image) + "\nmode: trinary\nresolution: " + number(grid.resolution) +
         "\norigin: [" + number(grid.origin.x) + ", " + number(grid.origin.y) +
         ", 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
}

std::string occupancyImagePath(const std::string& yaml_path) {
  for (const char* ext : {".yaml", ".yml"}) {
    const std::string e(ext);
    if (yaml_path.size() > e.size() && yaml_path.compare(yaml_path.size() - e.size(), e.size(), e) == 0 &&
        yaml_path[yaml_path.size() - e.size() - 1] != '/')
      return yaml_path.substr(0, yaml_path.size() - e.size()) + ".pgm";
  }
  return yaml_path + ".pgm";
}

void writeOccupancyMap(const std::string& yaml_path, const OccupancyGrid& grid, bool overwrite) {
  if (yaml_path == "-")
    throw IoError(yaml_path, IoError::Operation::Write, "a map is two files (YAML and PGM): give a file name");
  const std::string pgm_path = occupancyImagePath(yaml_path);
  const std::string pgm = occupancyPgm(grid), yaml = occupancyYaml(grid, baseName(pgm_path));
  if (!overwrite)
    for (const std::string& p : {pgm_path, yaml_path})
      if (exists(p)) throw IoError(p, IoError::Operation::Write, "exists (use --overwrite to replace it)");
  const bool pgm_existed = exists(pgm_path);
  writeFileAtomically(pgm_path, pgm, overwrite);
  try {
    writeFileAtomically(yaml_path, yaml, overwrite);
  } catch (...) {
    if (!pgm_existed) ::unlink(pgm_path.c_str());  // no image without its YAML
    throw;
  }
}

}  // namespace catageo
