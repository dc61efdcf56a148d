// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 1 of the method: the unified sphere model of a central catadioptric
// camera (Geyer–Daniilidis, Barreto, Mei), with the parametrisation of
// OpenCV's cv::omnidir, Kalibr's `omni` and CamOdoCal's `MEI` models.
//
//   project:  s = X / |X|,  m = (sx, sy) / (sz + xi),  m_d = distort(m),
//             u = K m_d,     K = [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]
//   lift:     m = undistort(K^-1 u),  r2 = |m|^2,
//             a = (xi + sqrt(1 + (1 - xi^2) r2)) / (1 + r2),
//             s = (a x, a y, a - xi)
//
// Frames: X and s are in the sphere frame of the single effective viewpoint;
// its +z axis lifts from the principal point (for a camera looking up at its
// mirror, +z points down to the floor). Pixel centres are at integer
// coordinates, as in OpenCV.
#pragma once

#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace catageo {

/// Shape of the mirror (or its absence) of a central catadioptric camera.
/// None: xi > 1, which no central mirror gives; the unified model then
/// describes a lens (a fisheye, roughly), not a mirror.
enum class MirrorType { Planar, Parabolic, Hyperbolic, Elliptic, None };

CATAGEO_EXPORT const char* toString(MirrorType type);

/// A conic mirror: focal distance d (between the two foci; unused for a
/// parabola) and latus rectum 4p, both in metres.
struct MirrorGeometry {
  MirrorType type = MirrorType::Hyperbolic;
  double focal_distance = 0.0;  ///< d [m]
  double latus_rectum = 0.0;    ///< 4p [m]
};

/// The sphere model's xi and the second parameter psi of a mirror
/// (Barreto–Araújo table; docs/algorithm.md section 1).
struct MirrorParameters {
  double xi = 0.0;
  double psi = 1.0;
};

/// xi and psi of a mirror. Throws InvalidArgument for a degenerate conic.
CATAGEO_EXPORT MirrorParameters mirrorParameters(const MirrorGeometry& mirror);

/// All parameters of a unified-model camera and its image domain.
struct CameraParameters {
  cv::Size image_size;  ///< width x height [px]
  double xi = 0.0;      ///< mirror parameter, >= 0
  double fx = 1.0, fy = 1.0;  ///< generalised focal lengths [px]
  double cx = 0.0, cy = 0.0;  ///< principal point [px]
  double skew = 0.0;          ///< K(0,1) [px]
  cv::Vec4d distortion{0.0, 0.0, 0.0, 0.0};  ///< radial-tangential k1 k2 p1 p2
  double blind_radius = 0.0;  ///< central blind spot, px about (cx, cy); 0 = none
  double rim_radius = 0.0;    ///< mirror rim, px about (cx, cy); 0 = the whole image
  double floor_height = 0.0;  ///< viewpoint above the floor plane z = h [m]; 0 = unknown
  /// The robot's forward (the robot frame's x), in degrees counter-clockwise
  /// from the top of the image as it is displayed; 0 = the top of the image.
  double forward_angle = 0.0;
  /// The robot's or camera's own body as seen in the image (chassis, mast,
  /// cables, struts): CV_8U of image_size, non-zero = body; empty = none.
  /// Never free space; with the blind spot, the robot's footprint.
  cv::Mat body_mask;
  /// Where body_mask was read from: the calibration's body_mask key
  /// resolved from the calibration file's folder (from the current
  /// directory for a calibration parsed from text), or as given when
  /// absolute. formatCalibration writes it as it is, writeCalibration as a
  /// path from the written file's folder.
  std::string body_mask_file;
};

/// A calibrated central catadioptric camera. Immutable and cheap to copy;
/// safe to share between threads.
class CATAGEO_EXPORT UnifiedCamera {
 public:
  /// Validates the parameters; throws InvalidArgument naming the bad one,
  /// and SizeLimitError for an image of more than maxImagePixels() pixels.
  explicit UnifiedCamera(const CameraParameters& params);
  // Copies only (a move is a copy): a camera is never left empty.
  UnifiedCamera(const UnifiedCamera&) = default;
  UnifiedCamera& operator=(const UnifiedCamera&) = default;

  /// A camera built from its mirror: `lens_scale` is the lens focal length in
  /// pixels for a pinhole at the outer focus (hyperbolic, elliptic, planar),
  /// giving fx = fy = f (psi - xi), or the orthographic scale in pixels per
  /// metre for a parabolic mirror, giving fx = fy = 2 p s.
  static UnifiedCamera fromMirror(const MirrorGeometry& mirror, double lens_scale,
                                  cv::Size image_size, cv::Point2d principal_point,
                                  double blind_radius = 0.0, double rim_radius = 0.0);

  /// A camera in the paper's notation: projection centre N = (0, 0, n) and
  /// image plane z = v of the unit sphere's frame, so xi = -n and normalised
  /// coordinates are scaled by (v - n), which goes into the focal lengths.
  static UnifiedCamera fromPaperNotation(double n, double v, double fx, double fy,
                                         cv::Point2d principal_point, cv::Size image_size);

  const CameraParameters& parameters() const noexcept { return p_; }
  double xi() const noexcept { return p_.xi; }
  cv::Size imageSize() const noexcept { return p_.image_size; }
  cv::Point2d principalPoint() const noexcept { return {p_.cx, p_.cy}; }
  cv::Matx33d cameraMatrix() const;
  bool hasDistortion() const noexcept;

  /// The mirror family implied by xi: 0 planar, 1 parabolic, between them
  /// hyperbolic (an ellipse has the same xi range and cannot be told
  /// apart), above 1 None (no central mirror has such an xi).
  MirrorType mirrorType() const noexcept;

  /// Projects a point X (any non-zero length) to pixel u. Returns false, and
  /// leaves u untouched, when X is not in the part of the sphere the model
  /// sees once (sz > -min(xi, 1/xi); sz > 0 for xi = 0). du_dX: optional
  /// 2x3 Jacobian of u with respect to X.
  bool project(const cv::Vec3d& X, cv::Vec2d& u, cv::Matx23d* du_dX = nullptr) const;

  /// Lifts pixel u to the unit sphere. Returns false where the model has no
  /// preimage (1 + (1 - xi^2) r2 < 0) or the distortion cannot be inverted.
  /// ds_du: optional 3x2 Jacobian of s with respect to u.
  bool lift(const cv::Vec2d& u, cv::Vec3d& s, cv::Matx32d* ds_du = nullptr) const;

  /// Normalised (undistorted) coordinates m of pixel u, and optionally dm/du.
  bool pixelToNormalised(const cv::Vec2d& u, cv::Vec2d& m, cv::Matx22d* dm_du = nullptr) const;

  /// Batch projection: X is N x 3 (or N x 1 with 3 channels, or a
  /// std::vector<cv::Point3d/3f>), of depth CV_32F or CV_64F. uv receives
  /// N x 1 CV_64FC2; valid (optional) N x 1 CV_8U, 255 where projected,
  /// and uv is NaN there otherwise.
  void projectPoints(cv::InputArray X, cv::OutputArray uv,
                     cv::OutputArray valid = cv::noArray()) const;
  /// Batch lift: uv is N x 2 or N x 1 two-channel; s receives N x 1 CV_64FC3.
  void liftPoints(cv::InputArray uv, cv::OutputArray s,
                  cv::OutputArray valid = cv::noArray()) const;

  // --- Image domain ------------------------------------------------------

  /// Distance of u from the principal point [px].
  double radius(const cv::Point2d& u) const noexcept;
  /// Inside the image, outside the blind spot, inside the rim, and liftable.
  bool inMirror(const cv::Point2d& u) const;
  /// Rim radius, or the radius of the largest circle about the principal
  /// point inside the image when the calibration gives none.
  double effectiveRimRadius() const noexcept;
  /// Radius [px] of the image of the horizon (sz = 0) along the +x axis, or
  /// +inf where it is not in the image plane (xi = 0).
  double horizonRadius() const;
  /// The image domain as an 8-bit mask (255 = inMirror).
  cv::Mat domainMask() const;
  /// The robot's footprint in the image: the blind spot and the body mask
  /// (CV_8U, 255 = footprint), within the image.
  cv::Mat footprintMask() const;
  bool hasBodyMask() const noexcept { return !p_.body_mask.empty(); }
  /// The radius [px] about the principal point out to which the footprint
  /// covers at least a quarter of each circle: the robot's chassis, not the
  /// struts or cables that run on to the rim. The blind radius without a
  /// body mask.
  double footprintCoreRadius() const;
  /// The robot's own place on the floor, as planning sees it: the blind
  /// spot and the body mask within footprintCoreRadius() (CV_8U, 255).
  cv::Mat robotFootprint() const;

 private:
  void distort(const cv::Vec2d& m, cv::Vec2d& md, cv::Matx22d* dmd_dm) const;
  bool undistort(const cv::Vec2d& md, cv::Vec2d& m) const;

  CameraParameters p_;
  // The masks above, made once on first use and shared by the camera's
  // copies: they depend on the parameters alone, which never change.
  struct Masks;
  std::shared_ptr<Masks> masks_;
};

/// The floor: the plane n . X = h of the sphere frame (by default z = h, the
/// floor seen at the image centre), and the largest floor radius about the
/// foot of the viewpoint that the floor metric and views consider (the
/// floor metric blows up at the horizon).
struct CATAGEO_EXPORT FloorPlane {
  cv::Vec3d normal{0.0, 0.0, 1.0};  ///< unit normal, towards the floor
  double height = 0.0;              ///< h [m], > 0
  double max_radius = 10.0;         ///< [m]

  /// The camera's floor: its floor_height (throws DataError, field
  /// floor_height, when the calibration has none).
  static FloorPlane of(const UnifiedCamera& camera, double max_radius = 10.0);
};

/// The floor point X = h s / (n . s) seen at pixel u, and optionally dX/du.
/// False above the horizon, beyond max_radius, or where u does not lift.
CATAGEO_EXPORT bool floorPoint(const UnifiedCamera& camera, const FloorPlane& floor,
                               const cv::Vec2d& u, cv::Vec3d& X,
                               cv::Matx32d* dX_du = nullptr);

/// The robot frame, in which every floor output is given (docs/planning.md):
/// origin on the floor below the viewpoint, z up (against the floor's
/// normal), x forward (toward the top of the image, turned by the
/// calibration's forward_angle), y to the robot's left (toward the image's
/// left); metres. The image shows the floor as seen from above, not
/// mirrored. A rigid transform of the sphere frame:
///   X_robot = robot_R_sphere (X_sphere - origin).
struct CATAGEO_EXPORT RobotFrame {
  cv::Matx33d robot_R_sphere = cv::Matx33d::eye();  ///< rows: the robot's axes in the sphere frame
  cv::Vec3d origin{0.0, 0.0, 0.0};                 ///< the foot of the viewpoint, sphere frame [m]

  /// The robot frame of a camera over its floor.
  static RobotFrame of(const UnifiedCamera& camera, const FloorPlane& floor);
  cv::Vec3d toRobot(const cv::Vec3d& X_sphere) const { return robot_R_sphere * (X_sphere - origin); }
  cv::Vec3d toSphere(const cv::Vec3d& X_robot) const { return robot_R_sphere.t() * X_robot + origin; }
};

/// The floor point (x, y) of the robot frame [m] seen at pixel u; false
/// where floorPoint() is.
CATAGEO_EXPORT bool pixelToRobot(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Vec2d& u,
                                 cv::Vec2d& xy);

/// The pixel of the robot itself: where the floor point below the viewpoint
/// (the robot frame's origin) is seen, inside the blind spot. Plans start
/// there to start from the robot.
CATAGEO_EXPORT cv::Point2d robotPixel(const UnifiedCamera& camera, const FloorPlane& floor = FloorPlane{});

/// The pixel where floor point (x, y) of the robot frame is seen; false
/// where the camera does not see it (beyond the horizon or behind).
CATAGEO_EXPORT bool robotToPixel(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Vec2d& xy,
                                 cv::Vec2d& u);

}  // namespace catageo
