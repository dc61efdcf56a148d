// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include "limits.hpp"

#include <pugixml.hpp>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <iterator>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <vector>

namespace catageo {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// A parsed calibration document: the same small tree whether it came from
// YAML (yaml-cpp: OpenCV's YAML reader cannot read Kalibr's block lists)
// or from OpenCV XML (pugixml).
struct Value {
  enum class Kind { None, Integer, Real, String, Seq, Map } kind = Kind::None;
  double number = 0.0;
  std::string text;
  std::vector<Value> items;
  std::vector<std::pair<std::string, Value>> fields;
  int line = 0;  // 1-based; 0 = unknown

  const Value* find(const std::string& key) const {
    for (const auto& [k, v] : fields)
      if (k == key) return &v;
    return nullptr;
  }
  bool isNumber() const { return kind == Kind::Integer || kind == Kind::Real; }
};

const char* typeName(const Value& v) {
  switch (v.kind) {
    case Value::Kind::None: return "nothing";
    case Value::Kind::Integer: return "an integer";
    case Value::Kind::Real: return "a number";
    case Value::Kind::String: return "a string";
    case Value::Kind::Seq: return "a list";
    case Value::Kind::Map: return "a mapping";
  }
  return "an unknown value";
}

// A YAML plain scalar as a number where it reads as one (YAML 1.1/1.2 core
// schema, including .nan and .inf), else as a string.
Value scalarValue(const std::string& s, bool quoted) {
  Value v;
  v.kind = Value::Kind::String;
  v.text = s;
  if (quoted) return v;
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") {
    v.kind = Value::Kind::None;
    return v;
  }
  std::string t = s;
  double sign = 1.0;
  if (t[0] == '+' || t[0] == '-') {
    sign = t[0] == '-' ? -1.0 : 1.0;
    t = t.substr(1);
  }
  if (t == ".nan" || t == ".NaN" || t == ".NAN" || t == ".Nan") {
    v.kind = Value::Kind::Real;
    v.number = std::numeric_limits<double>::quiet_NaN();
    return v;
  }
  if (t == ".inf" || t == ".Inf" || t == ".INF") {
    v.kind = Value::Kind::Real;
    v.number = sign * std::numeric_limits<double>::infinity();
    return v;
  }
  if (t.empty() || !(std::isdigit(static_cast<unsigned char>(t[0])) || t[0] == '.')) return v;
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') return v;
  v.number = d;
  v.kind = s.find_first_of(".eE") == std::string::npos ? Value::Kind::Integer : Value::Kind::Real;
  return v;
}

Value fromYaml(const YAML::Node& n) {
  Value v;
  v.line = n.Mark().line + 1;
  switch (n.Type()) {
    case YAML::NodeType::Scalar: {
      const int line = v.line;
      v = scalarValue(n.Scalar(), n.Tag() == "!");
      v.line = line;
      break;
    }
    case YAML::NodeType::Sequence:
      v.kind = Value::Kind::Seq;
      for (const auto& item : n) v.items.push_back(fromYaml(item));
      break;
    case YAML::NodeType::Map:
      v.kind = Value::Kind::Map;
      for (const auto& kv : n) v.fields.emplace_back(kv.first.as<std::string>(), fromYaml(kv.second));
      break;
    default: break;
  }
  return v;
}

// 1-based line of a byte offset in text.
int lineAt(const std::string& text, ptrdiff_t offset) {
  const auto end = text.begin() + std::clamp<ptrdiff_t>(offset, 0, static_cast<ptrdiff_t>(text.size()));
  return 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
}

// OpenCV XML, read with pugixml into the same tree as YAML: an element with
// element children is a mapping (a list when they are all <_>), one with
// text a scalar, or a list of scalars when the text has several words.
Value fromXml(const pugi::xml_node& n, const std::string& text, const std::string& source, int depth = 0) {
  if (depth > 64) throw DataError(source, "", "nested more than 64 elements deep (line " +
                                                  std::to_string(lineAt(text, n.offset_debug())) + ")");
  Value v;
  v.line = lineAt(text, n.offset_debug());
  std::vector<pugi::xml_node> children;
  for (const pugi::xml_node c : n.children())
    if (c.type() == pugi::node_element) children.push_back(c);
  if (!children.empty()) {
    const bool list = std::all_of(children.begin(), children.end(),
                                  [](const pugi::xml_node& c) { return std::string(c.name()) == "_"; });
    v.kind = list ? Value::Kind::Seq : Value::Kind::Map;
    for (const pugi::xml_node& c : children) {
      if (list)
        v.items.push_back(fromXml(c, text, source, depth + 1));
      else
        v.fields.emplace_back(c.name(), fromXml(c, text, source, depth + 1));
    }
    return v;
  }
  std::string content = n.child_value();
  const size_t first = content.find_first_not_of(" \t\r\n"), last = content.find_last_not_of(" \t\r\n");
  content = first == std::string::npos ? "" : content.substr(first, last - first + 1);
  const int line = v.line;
  if (content.size() >= 2 && content.front() == '"' && content.back() == '"') {
    v = scalarValue(content.substr(1, content.size() - 2), true);
  } else {
    std::istringstream words(content);
    std::vector<std::string> w{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    if (w.size() <= 1) {
      v = scalarValue(w.empty() ? "" : w[0], false);
    } else {
      v.kind = Value::Kind::Seq;
      for (const std::string& word : w) {
        v.items.push_back(scalarValue(word, false));
        v.items.back().line = line;
      }
    }
  }
  v.line = line;
  return v;
}

// Messages quote parsers, which may quote the file: keep them printable.
std::string printable(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) c = '?';
  return s;
}

Value parseDocument(const std::string& text, const std::string& source) {
  const size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) throw DataError(source, "", "empty calibration file");
  for (const char c : text)
    if (c == '\0' || (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r' && c != '\n'))
      throw DataError(source, "", "a binary file, not a calibration (YAML or OpenCV XML text)");
  if (text[start] == '<') {
    // cv::omnidir calibrations are often saved as OpenCV XML. pugixml, not
    // cv::FileStorage, reads it: OpenCV 4.6's XML parser dereferences null
    // on some malformed files (found by fuzz_calibration).
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size());
    if (!parsed)
      throw DataError(source, "", "not a valid OpenCV XML file: line " + std::to_string(lineAt(text, parsed.offset)) +
                                      ": " + parsed.description());
    const pugi::xml_node root = doc.document_element();
    if (std::string(root.name()) != "opencv_storage")
      throw DataError(source, "", "not an OpenCV XML file: the root element is <" + printable(root.name()) +
                                      ">, not <opencv_storage>");
    return fromXml(root, text, source);
  }
  // OpenCV writes a non-standard "%YAML:1.0" directive line: drop it.
  std::string yaml = text;
  if (text.compare(start, 6, "%YAML:") == 0) {
    const size_t eol = text.find('\n', start);
    yaml = eol == std::string::npos ? "" : text.substr(eol + 1);
  }
  try {
    return fromYaml(YAML::Load(yaml));
  } catch (const YAML::DeepRecursion& e) {
    throw DataError(source, "", "not a valid YAML file: line " + std::to_string(e.mark.line + 1) +
                                    ": nested more than " + std::to_string(e.depth() - 1) + " levels deep");
  } catch (const YAML::Exception& e) {
    throw DataError(source, "", "not a valid YAML file: line " + std::to_string(e.mark.line + 1) +
                                    ": " + printable(e.msg));
  }
}

// Reads fields of one mapping, with errors naming source, field and line.
class FieldReader {
 public:
  FieldReader(std::string source, const Value& node, std::string prefix = "")
      : source_(std::move(source)), node_(node), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    const Value* v = node_.find(field);
    const std::string where = v && v->line > 0 ? " (line " + std::to_string(v->line) + ")" : "";
    throw DataError(source_, prefix_ + field, problem + where);
  }

  bool has(const char* field) const {
    const Value* v = node_.find(field);
    return v && v->kind != Value::Kind::None;
  }

  double number(const char* field) const { return toNumber(get(field), field); }
  double number(const char* field, double fallback) const {
    return has(field) ? number(field) : fallback;
  }
  int positiveInt(const char* field) const {
    const Value& v = get(field);
    if (v.kind != Value::Kind::Integer)
      fail(field, std::string("must be a positive integer, got ") + typeName(v));
    if (!(v.number >= 1.0 && v.number <= 1e9))
      fail(field, "must be a positive integer (got " + num(v.number) + ")");
    return static_cast<int>(v.number);
  }
  std::string text(const char* field) const {
    const Value& v = get(field);
    if (v.kind != Value::Kind::String) fail(field, std::string("must be a string, got ") + typeName(v));
    return v.text;
  }
  // A flat list of numbers, or an !!opencv-matrix (rows, cols, dt, data).
  std::vector<double> numbers(const char* field, size_t min_count, size_t max_count) const {
    const Value& v = get(field);
    std::vector<double> out;
    const Value* list = &v;
    if (v.kind == Value::Kind::Map) {
      const Value* rows = v.find("rows");
      const Value* cols = v.find("cols");
      list = v.find("data");
      if (!rows || !cols || !list || !rows->isNumber() || !cols->isNumber() ||
          list->kind != Value::Kind::Seq)
        fail(field, "not a valid matrix (expected rows, cols and data)");
      if (rows->number * cols->number != static_cast<double>(list->items.size()))
        fail(field, "not a valid matrix: rows x cols differs from the number of data");
    }
    if (list->kind == Value::Kind::Seq) {
      for (const Value& e : list->items) {
        if (!e.isNumber())
          fail(field, std::string("must be a list of numbers, got ") + typeName(e) + " in it");
        out.push_back(e.number);
      }
    } else if (list->isNumber()) {
      out.push_back(list->number);
    } else {
      fail(field, std::string("must be a list of numbers, got ") + typeName(*list));
    }
    if (out.size() < min_count || out.size() > max_count) {
      const std::string want = min_count == max_count
                                   ? std::to_string(min_count)
                                   : std::to_string(min_count) + " to " + std::to_string(max_count);
      fail(field, "must have " + want + " numbers (got " + std::to_string(out.size()) + ")");
    }
    for (double x : out)
      if (!std::isfinite(x)) fail(field, "must be finite (got " + num(x) + ")");
    return out;
  }

 private:
  const Value& get(const char* field) const {
    const Value* v = node_.find(field);
    if (!v || v->kind == Value::Kind::None) fail(field, "missing");
    return *v;
  }
  double toNumber(const Value& v, const char* field) const {
    double x = 0;
    if (v.isNumber()) {
      x = v.number;
    } else if (v.kind == Value::Kind::Map || v.kind == Value::Kind::Seq) {
      x = numbers(field, 1, 1)[0];  // a 1x1 matrix or a one-element list
    } else {
      fail(field, std::string("must be a number, got ") + typeName(v));
    }
    if (!std::isfinite(x)) fail(field, "must be finite (got " + num(x) + ")");
    return x;
  }

  std::string source_;
  const Value& node_;
  std::string prefix_;
};

void checkIntrinsics(const FieldReader& r, const CameraParameters& p) {
  if (p.xi < 0.0) r.fail("xi", "must be >= 0 (got " + num(p.xi) + ")");
  if (!(p.fx > 0.0)) r.fail("fx", "singular camera matrix: fx must be > 0 (got " + num(p.fx) + ")");
  if (!(p.fy > 0.0)) r.fail("fy", "singular camera matrix: fy must be > 0 (got " + num(p.fy) + ")");
}

CameraParameters readCatageo(const FieldReader& r) {
  const std::string model = r.text("model");
  if (model != "unified") r.fail("model", "must be 'unified' (got '" + model + "')");
  CameraParameters p;
  p.image_size = cv::Size(r.positiveInt("image_width"), r.positiveInt("image_height"));
  p.xi = r.number("xi");
  p.fx = r.number("fx");
  p.fy = r.number("fy");
  p.cx = r.number("cx");
  p.cy = r.number("cy");
  p.skew = r.number("skew", 0.0);
  if (r.has("distortion")) {
    const auto d = r.numbers("distortion", 4, 4);
    p.distortion = cv::Vec4d(d[0], d[1], d[2], d[3]);
  }
  p.blind_radius = r.number("blind_radius", 0.0);
  p.rim_radius = r.number("rim_radius", 0.0);
  p.floor_height = r.number("floor_height", 0.0);
  checkIntrinsics(r, p);
  if (p.blind_radius < 0.0) r.fail("blind_radius", "must be >= 0 (got " + num(p.blind_radius) + ")");
  if (p.rim_radius < 0.0) r.fail("rim_radius", "must be >= 0 (got " + num(p.rim_radius) + ")");
  if (p.rim_radius > 0.0 && p.blind_radius >= p.rim_radius)
    r.fail("blind_radius", "must be smaller than rim_radius (" + num(p.blind_radius) +
                               " >= " + num(p.rim_radius) + ")");
  if (p.floor_height < 0.0) r.fail("floor_height", "must be >= 0 m (got " + num(p.floor_height) + ")");
  return p;
}

CameraParameters readOpenCVOmnidir(const FieldReader& r) {
  CameraParameters p;
  // OpenCV's omni_calibration sample does not save the image size.
  if (!r.has("image_width") || !r.has("image_height"))
    r.fail(r.has("image_width") ? "image_height" : "image_width",
           "missing: cv::omnidir calibrations need image_width and image_height added "
           "(OpenCV's omni_calibration sample does not save them)");
  p.image_size = cv::Size(r.positiveInt("image_width"), r.positiveInt("image_height"));
  const auto K = r.numbers("camera_matrix", 9, 9);
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0)
    r.fail("camera_matrix", "must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]");
  p.fx = K[0];
  p.skew = K[1];
  p.cx = K[2];
  p.fy = K[4];
  p.cy = K[5];
  if (r.has("distortion_coefficients")) {
    const auto d = r.numbers("distortion_coefficients", 4, 4);
    p.distortion = cv::Vec4d(d[0], d[1], d[2], d[3]);
  }
  p.xi = r.number("xi");
  if (!(p.fx > 0.0) || !(p.fy > 0.0))
    r.fail("camera_matrix", "singular camera matrix: fx and fy must be > 0 (got " + num(p.fx) +
                                ", " + num(p.fy) + ")");
  if (p.xi < 0.0) r.fail("xi", "must be >= 0 (got " + num(p.xi) + ")");
  return p;
}

CameraParameters readKalibr(const FieldReader& r) {
  const std::string model = r.text("camera_model");
  if (model != "omni")
    r.fail("camera_model", "only the 'omni' model is the unified sphere model (got '" + model + "')");
  CameraParameters p;
  const auto in = r.numbers("intrinsics", 5, 5);
  p.xi = in[0];
  p.fx = in[1];
  p.fy = in[2];
  p.cx = in[3];
  p.cy = in[4];
  const auto res = r.numbers("resolution", 2, 2);
  if (!(res[0] >= 1 && res[1] >= 1 && res[0] <= 1e9 && res[1] <= 1e9) || res[0] != std::floor(res[0]) ||
      res[1] != std::floor(res[1]))
    r.fail("resolution", "must be two positive integers");
  p.image_size = cv::Size(static_cast<int>(res[0]), static_cast<int>(res[1]));
  const std::string dist = r.has("distortion_model") ? r.text("distortion_model") : "none";
  if (dist == "radtan") {
    const auto d = r.numbers("distortion_coeffs", 4, 4);
    p.distortion = cv::Vec4d(d[0], d[1], d[2], d[3]);
  } else if (dist != "none") {
    r.fail("distortion_model", "only 'radtan' (or 'none') goes with 'omni' (got '" + dist + "')");
  }
  if (p.xi < 0.0) r.fail("intrinsics", "xi must be >= 0 (got " + num(p.xi) + ")");
  if (!(p.fx > 0.0) || !(p.fy > 0.0))
    r.fail("intrinsics", "singular camera matrix: fu and fv must be > 0");
  return p;
}

}  // namespace

const char* toString(CalibrationFormat format) {
  switch (format) {
    case CalibrationFormat::Catageo: return "catageo";
    case CalibrationFormat::OpenCVOmnidir: return "opencv-omnidir";
    case CalibrationFormat::Kalibr: return "kalibr";
  }
  return "unknown";
}

UnifiedCamera parseCalibration(const std::string& text, const std::string& source,
                               CalibrationFormat* format) {
  const Value root = parseDocument(text, source);
  if (root.kind != Value::Kind::Map)
    throw DataError(source, "", "not a mapping of calibration fields");

  CameraParameters p;
  CalibrationFormat found;
  if (root.find("model")) {
    found = CalibrationFormat::Catageo;
    p = readCatageo(FieldReader(source, root));
  } else if (root.find("camera_matrix") || root.find("xi")) {
    found = CalibrationFormat::OpenCVOmnidir;
    p = readOpenCVOmnidir(FieldReader(source, root));
  } else {
    // Kalibr: the first camera (cam0, cam1, ...) that has a camera_model.
    const Value* cam = nullptr;
    std::string name;
    for (const auto& [key, v] : root.fields)
      if (v.kind == Value::Kind::Map && v.find("camera_model")) {
        cam = &v;
        name = key;
        break;
      }
    if (!cam)
      throw DataError(source, "", "unknown calibration format: expected catageo's own "
                                  "('model: unified'), OpenCV omnidir ('camera_matrix', 'xi') "
                                  "or Kalibr ('cam0: camera_model: omni')");
    found = CalibrationFormat::Kalibr;
    p = readKalibr(FieldReader(source, *cam, name + "."));
  }
  if (format) *format = found;
  // The image the calibration describes must be one readImage would read.
  const long long pixels = static_cast<long long>(p.image_size.width) * p.image_size.height;
  if (pixels > maxImagePixels())
    detail::throwOverPixelLimit(source, "the image size " + std::to_string(p.image_size.width) + "x" +
                                            std::to_string(p.image_size.height) + " is");
  try {
    return UnifiedCamera(p);
  } catch (const InvalidArgument& e) {
    throw DataError(source, "", e.what());
  }
}

UnifiedCamera readCalibration(const std::string& path, CalibrationFormat* format) {
  return parseCalibration(readFile(path), path, format);
}

std::string formatCalibration(const UnifiedCamera& camera) {
  const CameraParameters& p = camera.parameters();
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment("libcatageo calibration: unified sphere model (docs/algorithm.md section 1)");
  fs << "model" << "unified";
  fs << "mirror" << toString(camera.mirrorType());
  fs << "image_width" << p.image_size.width << "image_height" << p.image_size.height;
  fs << "xi" << p.xi << "fx" << p.fx << "fy" << p.fy << "cx" << p.cx << "cy" << p.cy
     << "skew" << p.skew;
  fs << "distortion" << "[" << p.distortion[0] << p.distortion[1] << p.distortion[2]
     << p.distortion[3] << "]";
  fs << "blind_radius" << p.blind_radius << "rim_radius" << p.rim_radius;
  fs << "floor_height" << p.floor_height;
  return fs.releaseAndGetString();
}

void writeCalibration(const std::string& path, const UnifiedCamera& camera, bool overwrite) {
  writeFileAtomically(path, formatCalibration(camera), overwrite);
}

}  // namespace catageo
