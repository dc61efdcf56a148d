// SPDX-License-Identifier: GPL-3.0-or-later
//
// The corpus of malformed calibrations in data/bad, with the field and the
// words their message must name. The library test and the CLI test both
// walk it; a test checks the table lists every file of the folder.
#pragma once

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

namespace catageo::test {

struct BadCalibration {
  const char* file;
  const char* field;  // "" when the problem is the whole file
  const char* words;
};

// Test names show the file, not the struct's bytes.
inline void PrintTo(const BadCalibration& c, std::ostream* os) { *os << c.file; }

inline const std::vector<BadCalibration>& badCalibrations() {
  static const std::vector<BadCalibration> all = {
      {"missing_fy.yaml", "fy", "missing"},
      {"nan_xi.yaml", "xi", "finite"},
      {"inf_fx.yaml", "fx", "finite"},
      {"negative_xi.yaml", "xi", ">= 0"},
      {"singular_k.yaml", "fx", "singular"},
      {"string_xi.yaml", "xi", "must be a number, got a string"},
      {"float_width.yaml", "image_width", "integer"},
      {"blind_larger_than_rim.yaml", "blind_radius", "smaller than rim_radius"},
      {"negative_rim.yaml", "rim_radius", ">= 0"},
      {"short_distortion.yaml", "distortion", "must have 4 numbers"},
      {"wrong_model.yaml", "model", "unified"},
      {"unknown_format.yaml", "", "unknown calibration format"},
      {"empty.yaml", "", "empty"},
      {"not_yaml.yaml", "", "not a valid YAML"},
      {"yaml_too_deep.yaml", "", "nested more than 64 levels deep"},
      {"binary.yaml", "", "a binary file"},
      {"truncated.xml", "", "not a valid OpenCV XML file: line 3: Start-end tags mismatch"},
      {"omnidir_no_matrix.xml", "camera_matrix", "missing"},
      // Crashed OpenCV 4.6's XML parser (found by fuzz_calibration).
      {"xml_broken_declaration.xml", "", "not a valid OpenCV XML file: line 1"},
      {"xml_wrong_root.xml", "", "the root element is <calibration>, not <opencv_storage>"},
      {"xml_too_deep.xml", "", "nested more than 64 elements deep"},
      {"kalibr_negative_xi.yaml", "cam0.intrinsics", "xi must be >= 0"},
      {"kalibr_pinhole.yaml", "cam0.camera_model", "omni"},
      {"omnidir_no_size.yaml", "image_height", "missing"},
      {"kalibr_huge_resolution.yaml", "cam0.resolution", "must be two positive integers"},
      {"huge_image.yaml", "", "100000x100000 is over the limit of 67108864 pixels; set CATAGEO_MAX_PIXELS"},
      // YAML aliases: a cycle (overflowed the stack) and a bomb (9^9 values).
      {"yaml_alias_cycle.yaml", "", "an alias refers to a node that contains it (line 1)"},
      {"yaml_alias_bomb.yaml", "", "expands to more than 100000 values (aliases included)"},
      {"yaml_duplicate_key.yaml", "fx", "given twice (lines 5 and 9)"},
      {"xml_duplicate_key.xml", "xi", "given twice (lines 5 and 9)"},
      // Parameters every reader accepts but no camera has.
      {"fx_huge.yaml", "fx", "a pixel at the principal point spans"},
      {"fx_denormal.yaml", "fx", "a pixel at the principal point spans"},
      {"skew_huge.yaml", "skew", "a pixel at the principal point spans"},
      {"cx_outside_image.yaml", "cx", "the principal point (1000000, 299.5) is outside the 800x600 image"},
      {"xi_huge.yaml", "xi", "lifts only the pixels within"},
      {"image_one_row.yaml", "image_height", "must be at least 2 pixels (the image is 100000x1)"},
      {"distortion_folds.yaml", "distortion", "the image domain is empty"},
  };
  return all;
}

inline std::string badCalibrationName(const ::testing::TestParamInfo<BadCalibration>& info) {
  std::string n = info.param.file;
  for (char& c : n)
    if (c == '.') c = '_';
  return n;
}

}  // namespace catageo::test
