// SPDX-License-Identifier: GPL-3.0-or-later
//
// Calibration files. Three formats are read, detected from their fields:
//
//  * catageo's own YAML (`model: unified`), readable by cv::FileStorage:
//      model: unified
//      image_width: 800
//      image_height: 600
//      xi: 0.88235294
//      fx: 197.647   fy: 197.647   cx: 399.5   cy: 299.5   skew: 0
//      distortion: [k1, k2, p1, p2]         # optional, zeros
//      blind_radius: 48   rim_radius: 287   # optional, px about (cx, cy)
//      floor_height: 0.70                   # optional, m
//      forward_angle: 0                     # optional, degrees (camera.hpp)
//      body_mask: robot_body.png            # optional: 8-bit, the image's size, non-zero = body;
//                                           # relative to the file's folder, or absolute
//  * OpenCV cv::omnidir calibration output (camera_matrix,
//    distortion_coefficients, xi, image_width, image_height);
//  * Kalibr camchain YAML (cam0: camera_model: omni, distortion_model:
//    radtan, intrinsics: [xi, fu, fv, pu, pv], distortion_coeffs,
//    resolution); a file with several cameras needs the camera named.
//
// YAML anchors, aliases and merge keys are followed (an alias that
// contains itself, or a document that expands beyond 100000 values, is
// refused); a key given twice is an error, in YAML and XML.
//
// Files are always written in catageo's own format.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>

#include <string>

namespace catageo {

enum class CalibrationFormat { Catageo, OpenCVOmnidir, Kalibr };

CATAGEO_EXPORT const char* toString(CalibrationFormat format);

/// Which camera of a calibration file to read.
struct CalibrationOptions {
  /// The camera of a Kalibr camchain ("cam0", "cam1", ...): needed when the
  /// file has several, refused for the other formats (one camera each).
  std::string camera;
};

/// Reads a calibration file in any supported format. Throws IoError when
/// the file cannot be read and DataError naming the file, the field and
/// what is wrong when it is malformed, or when its parameters make no
/// usable camera (an empty image domain, a sphere metric that is not
/// finite or degenerate there). Files over 1 MiB are refused unread.
CATAGEO_EXPORT UnifiedCamera readCalibration(const std::string& path,
                                             CalibrationFormat* format = nullptr);
CATAGEO_EXPORT UnifiedCamera readCalibration(const std::string& path, const CalibrationOptions& options,
                                             CalibrationFormat* format = nullptr);

/// The same from text; `source` names it in error messages. A relative
/// body_mask is read from the current directory.
CATAGEO_EXPORT UnifiedCamera parseCalibration(const std::string& text, const std::string& source,
                                              CalibrationFormat* format = nullptr);
CATAGEO_EXPORT UnifiedCamera parseCalibration(const std::string& text, const std::string& source,
                                              const CalibrationOptions& options,
                                              CalibrationFormat* format = nullptr);

/// The camera in catageo's own YAML format; body_mask is written as
/// body_mask_file (throws InvalidArgument for a body mask without one).
CATAGEO_EXPORT std::string formatCalibration(const UnifiedCamera& camera);

/// The mirror's circles as an image shows them: the rim (the mirror's outer
/// edge) and the central blind spot (the camera's own reflection), about
/// one centre. For calibrations that carry no radii (OpenCV omnidir,
/// Kalibr) and for checking a principal point.
struct MirrorFit {
  cv::Point2d centre;         ///< the rim's centre [px]
  double rim_radius = 0.0;    ///< [px]
  double blind_radius = 0.0;  ///< [px], 0 when no blind spot stands out
  double rim_support = 0.0;   ///< share of the rim's circumference with an edge on it, in [0, 1]
  double blind_contrast = 0.0;  ///< the blind spot's edge strength against the mean edge strength
};

/// Fits the rim circle (strong edges on a large circle, which may run off
/// the image) and the blind spot (the strongest circular edge about the
/// rim's centre within 45 % of its radius) of a catadioptric image.
/// Throws DataError when the image shows no circle it can trust.
CATAGEO_EXPORT MirrorFit fitMirror(cv::InputArray image);

/// Writes the camera in catageo's own format, atomically. The body mask is
/// referred to from the written file's folder: relative when it lies in
/// that folder or below, else by its absolute path.
CATAGEO_EXPORT void writeCalibration(const std::string& path, const UnifiedCamera& camera,
                                     bool overwrite = true);

}  // namespace catageo
