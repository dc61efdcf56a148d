// SPDX-License-Identifier: GPL-3.0-or-later
//
// Views of a catadioptric image, as maps that go straight into cv::remap,
// for images, masks, float maps and paths: the bird's-eye view of the
// floor, the panoramic unwrapping of the mirror ring, and the views a user
// expects of an omnidirectional camera (docs/views.md): a virtual pinhole
// (perspective), a cylindrical and a longitude-latitude panorama.
//
// Bird's-eye geometry: output pixel (i, j) shows the floor point
//   ((i - (W-1)/2) / s, (j - (H-1)/2) / s, floor_height)
// of the sphere frame (s pixels per metre), so that a map lines up with it.
//
// Perspective, cylindrical and longitude-latitude views are set in the
// robot frame (camera.hpp): azimuth psi counter-clockwise from the robot's
// forward x about its up axis z, elevation e above the floor's plane. The
// maps are the library's own; tests check them against cv::omnidir's
// initUndistortRectifyMap (the library does not link opencv_ccalib, which
// would pull OpenCV's contrib modules, Qt and Tesseract into every program
// that uses it). Unlike omnidir's maps they are -1 where the camera does
// not see the direction (blind spot, beyond the rim).
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace catageo {

/// The remap maps (CV_32F, -1 where the camera does not see that floor point)
/// of a bird's-eye view of `size` at `scale` pixels per metre.
CATAGEO_EXPORT void birdseyeMaps(const UnifiedCamera& camera, const FloorPlane& floor, cv::Size size,
                                 double scale, cv::OutputArray map_x, cv::OutputArray map_y);

/// Maps of a panorama of `size`: columns are the azimuth atan2(y, x) from 0
/// to 2 pi, rows go linearly in elevation from the rim (top) to the blind
/// spot (bottom).
CATAGEO_EXPORT void panoramaMaps(const UnifiedCamera& camera, cv::Size size, cv::OutputArray map_x,
                                 cv::OutputArray map_y);

/// Applies maps to an image, mask or float map: nearest neighbour for 8-bit
/// single-channel masks, bilinear otherwise; 0 (or NaN for float maps)
/// where the camera sees nothing.
CATAGEO_EXPORT cv::Mat remapView(cv::InputArray image, cv::InputArray map_x, cv::InputArray map_y);

/// The bird's-eye pixel of a floor point of the sphere frame.
CATAGEO_EXPORT cv::Point2d floorToBirdseye(const cv::Vec3d& floor_point, const FloorPlane& floor,
                                           cv::Size size, double scale);

/// A path in image pixels drawn in the bird's-eye view (points that are not
/// on the floor are dropped).
CATAGEO_EXPORT std::vector<cv::Point2d> pathToBirdseye(const std::vector<cv::Point2d>& pixels,
                                                       const UnifiedCamera& camera, const FloorPlane& floor,
                                                       cv::Size size, double scale);

/// A path in image pixels drawn in the panorama of `size`, point for point:
/// a path that crosses the seam (azimuth 0 = 2 pi, the view's left and
/// right edges) jumps across the width; pathToPanoramaPieces splits it.
CATAGEO_EXPORT std::vector<cv::Point2d> pathToPanorama(const std::vector<cv::Point2d>& pixels,
                                                       const UnifiedCamera& camera, cv::Size size);

/// A path drawn in a view, in pieces to draw one polyline each.
using ViewPath = std::vector<std::vector<cv::Point2d>>;

/// pathToPanorama split where the path crosses the seam: the piece before
/// ends on one edge and the piece after starts on the other, at the
/// elevation interpolated at the seam, so no piece runs across the width.
/// Pixels that do not lift split the path too.
CATAGEO_EXPORT ViewPath pathToPanoramaPieces(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera,
                                             cv::Size size);

/// The projections of views set in the robot frame.
enum class ViewProjection {
  /// A virtual pinhole: focal length f = (W/2) / tan(fov/2), principal point
  /// ((W-1)/2, (H-1)/2), square pixels; its optical axis at azimuth yaw and
  /// elevation pitch, its image x to the right of the axis, y down (the
  /// robot's up is up in the view for |pitch| < 90).
  Perspective,
  /// Columns linear in azimuth, rows linear in tan(elevation): the
  /// unrolled unit cylinder about the robot's up axis.
  Cylindrical,
  /// Columns linear in azimuth, rows linear in elevation (equirectangular).
  LonLat
};

CATAGEO_EXPORT const char* toString(ViewProjection projection);

/// A view set in the robot frame.
///
/// Cylindrical and lon-lat columns: column i (centre) looks at azimuth
///   psi(i) = yaw + fov/2 - (i + 1/2) fov / W,
/// so the view's centre is at yaw, its left edge at yaw + fov/2 (the
/// robot's left on the left, as a person sees it); with fov = 360 the seam
/// (the left and right edges) is behind yaw. Rows: row j (centre) looks at
///   e(j) = e_top - (j + 1/2) (e_top - e_bottom) / H          (lon-lat),
///   tan e(j) = tan e_top - (j + 1/2) (tan e_top - tan e_bottom) / H  (cylindrical).
struct ViewOptions {
  ViewProjection projection = ViewProjection::Perspective;
  cv::Size size{640, 480};  ///< output size [px]
  double yaw = 0.0;         ///< azimuth of the view's centre [deg], counter-clockwise from forward
  double pitch = 0.0;       ///< perspective: elevation of the optical axis [deg], in [-90, 90]
  /// Horizontal field of view [deg]: in (0, 170] for perspective, (0, 360]
  /// for cylindrical and lon-lat.
  double fov = 90.0;
  /// Cylindrical and lon-lat: the elevations [deg] of the top and bottom
  /// edges, top > bottom, within (-90, 90) for cylindrical. Both 0 (the
  /// default) = the mirror's: from the rim (top) to the blind spot's edge
  /// (bottom), clamped to [-80, 80] for cylindrical.
  double elevation_top = 0.0, elevation_bottom = 0.0;
};

/// The remap maps (CV_32F, -1 where the camera does not see that
/// direction) of a view. Throws InvalidArgument for bad options.
CATAGEO_EXPORT void viewMaps(const UnifiedCamera& camera, const ViewOptions& view, cv::OutputArray map_x,
                             cv::OutputArray map_y);

/// The view pixel (x, y) of direction d of the robot frame (any non-zero
/// length). False where the view has no pixel for it: behind a perspective
/// view's camera (pixels outside the frame are returned, for clipping).
/// For cylindrical and lon-lat views the azimuth is taken within 180 deg of
/// yaw, and elevations beyond +-90 deg (cylindrical: beyond +-89.9 deg)
/// have no pixel.
CATAGEO_EXPORT bool directionToView(const UnifiedCamera& camera, const ViewOptions& view, const cv::Vec3d& d,
                                    cv::Point2d& pixel);

/// The unit direction of the robot frame seen at view pixel (x, y) (any
/// real coordinates; for cylindrical and lon-lat the azimuth is not wrapped).
CATAGEO_EXPORT cv::Vec3d viewToDirection(const UnifiedCamera& camera, const ViewOptions& view,
                                         const cv::Point2d& pixel);

/// A path in image pixels drawn in a view, in pieces: split where a point
/// has no pixel in the view (behind a perspective camera, or it does not
/// lift) and where the path crosses the seam behind yaw (as in
/// pathToPanoramaPieces), so no piece runs across the view.
CATAGEO_EXPORT ViewPath pathToView(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera,
                                   const ViewOptions& view);

}  // namespace catageo
