// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include "limits.hpp"
#include "text.hpp"

#include <pugixml.hpp>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <iterator>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <vector>

namespace catageo {
namespace {

using detail::num;

// Calibrations are small: what a document may hold.
constexpr size_t kMaxCalibrationBytes = size_t{1} << 20;
constexpr size_t kMaxDepth = 64;       // nested mappings and lists
constexpr size_t kMaxValues = 100000;  // values, aliases expanded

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

[[noreturn]] void throwTwice(const std::string& source, const std::string& field, int first, int second) {
  throw DataError(source, field, "given twice (lines " + std::to_string(first) + " and " + std::to_string(second) + ")");
}

// yaml-cpp's tree into Values. Aliases share nodes, so the tree may be a
// graph: a node that contains itself is refused, and so is one that
// expands to more than kMaxValues values (an alias bomb), before either
// takes the stack or the memory.
class YamlReader {
 public:
  explicit YamlReader(const std::string& source) : source_(source) {}

  Value read(const YAML::Node& n, const std::string& field = "") {
    const int line = n.Mark().line + 1;
    for (const YAML::Node& a : ancestors_)
      if (a.is(n))
        throw DataError(source_, "", "an alias refers to a node that contains it (line " + std::to_string(line) + ")");
    if (++values_ > kMaxValues)
      throw DataError(source_, "", "expands to more than " + std::to_string(kMaxValues) +
                                       " values (aliases included): not a calibration");
    if (ancestors_.size() >= kMaxDepth)
      throw DataError(source_, "", "nested more than " + std::to_string(kMaxDepth) + " levels deep (line " +
                                       std::to_string(line) + ")");
    Value v;
    switch (n.Type()) {
      case YAML::NodeType::Scalar:
        // Quoted scalars and !!str are strings; plain ones may be numbers.
        v = scalarValue(n.Scalar(), n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str");
        break;
      case YAML::NodeType::Sequence:
        ancestors_.push_back(n);
        v.kind = Value::Kind::Seq;
        for (const auto& item : n) v.items.push_back(read(item, field));
        ancestors_.pop_back();
        break;
      case YAML::NodeType::Map:
        ancestors_.push_back(n);
        v.kind = Value::Kind::Map;
        readMap(n, field, v);
        ancestors_.pop_back();
        break;
      default: break;
    }
    v.line = line;
    return v;
  }

 private:
  // Keys given twice are an error. Merge keys ("<<: *base", YAML 1.1) add
  // the fields of the mapping (or mappings, the first first) that the
  // mapping does not give itself.
  void readMap(const YAML::Node& n, const std::string& field, Value& v) {
    std::vector<Value> merged;
    for (const auto& kv : n) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar())
        throw DataError(source_, field, "a key that is not a name (line " + std::to_string(line) + ")");
      const std::string key = kv.first.Scalar();
      if (key == "<<" && kv.first.Tag() != "!") {
        const Value m = read(kv.second, field);
        if (m.kind == Value::Kind::Map) {
          merged.push_back(m);
        } else if (m.kind == Value::Kind::Seq &&
                   std::all_of(m.items.begin(), m.items.end(), [](const Value& i) { return i.kind == Value::Kind::Map; })) {
          merged.insert(merged.end(), m.items.begin(), m.items.end());
        } else {
          throw DataError(source_, field, "a merge key ('<<') needs a mapping or a list of mappings (line " +
                                              std::to_string(line) + ")");
        }
        continue;
      }
      const std::string path = field.empty() ? key : field + "." + key;
      if (const Value* before = v.find(key)) throwTwice(source_, path, before->line, line);
      v.fields.emplace_back(key, read(kv.second, path));
      v.fields.back().second.line = line;
    }
    for (const Value& m : merged)
      for (const auto& [key, value] : m.fields)
        if (!v.find(key)) v.fields.emplace_back(key, value);
  }

  const std::string& source_;
  std::vector<YAML::Node> ancestors_;
  size_t values_ = 0;
};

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
      if (list) {
        v.items.push_back(fromXml(c, text, source, depth + 1));
      } else {
        if (const Value* before = v.find(c.name()))
          throwTwice(source, c.name(), before->line, lineAt(text, c.offset_debug()));
        v.fields.emplace_back(c.name(), fromXml(c, text, source, depth + 1));
      }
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
    return YamlReader(source).read(YAML::Load(yaml));
  } catch (const YAML::DeepRecursion& e) {
    throw DataError(source, "", "nested more than " + std::to_string(kMaxDepth) + " levels deep (line " +
                                    std::to_string(e.mark.line + 1) + ")");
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

// The body mask named by the calibration's body_mask key: relative to
// `base` (the calibration file's folder; "" = the current directory) or
// absolute, an 8-bit image of the camera image's size. Any failure names
// the calibration and the key.
void readBodyMask(const FieldReader& r, const std::string& base, CameraParameters& p) {
  const std::string name = r.text("body_mask");
  if (name.empty()) r.fail("body_mask", "must name an image file (got an empty string)");
  const std::filesystem::path file(name);
  std::string resolved = file.is_absolute() || base.empty() ? name : (std::filesystem::path(base) / file).string();
  if (resolved == "-") resolved = "./-";  // a file named "-", never stdin
  try {
    p.body_mask = readMask(resolved, p.image_size);
  } catch (const Error& e) {
    r.fail("body_mask", std::string("the body mask cannot be used: ") + e.what());
  }
  p.body_mask_file = resolved;
}

CameraParameters readCatageo(const FieldReader& r, const std::string& base) {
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
  p.forward_angle = r.number("forward_angle", 0.0);
  checkIntrinsics(r, p);
  if (p.blind_radius < 0.0) r.fail("blind_radius", "must be >= 0 (got " + num(p.blind_radius) + ")");
  if (p.rim_radius < 0.0) r.fail("rim_radius", "must be >= 0 (got " + num(p.rim_radius) + ")");
  if (p.rim_radius > 0.0 && p.blind_radius >= p.rim_radius)
    r.fail("blind_radius", "must be smaller than rim_radius (" + num(p.blind_radius) +
                               " >= " + num(p.rim_radius) + ")");
  if (p.floor_height < 0.0) r.fail("floor_height", "must be >= 0 m (got " + num(p.floor_height) + ")");
  if (r.has("body_mask")) readBodyMask(r, base, p);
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

// The cameras of a Kalibr camchain (cam0, cam1, ...: mappings with a
// camera_model), and the one to read: the one named, or the only one.
std::pair<std::string, const Value*> kalibrCamera(const Value& root, const std::string& source, const std::string& wanted) {
  std::vector<std::pair<std::string, const Value*>> cams;
  for (const auto& [key, v] : root.fields)
    if (v.kind == Value::Kind::Map && v.find("camera_model")) cams.emplace_back(key, &v);
  if (cams.empty())
    throw DataError(source, "", "unknown calibration format: expected catageo's own "
                                "('model: unified'), OpenCV omnidir ('camera_matrix', 'xi') "
                                "or Kalibr ('cam0: camera_model: omni')");
  std::string list;
  for (const auto& c : cams) list += (list.empty() ? "" : ", ") + printable(c.first);
  if (wanted.empty()) {
    if (cams.size() == 1) return cams[0];
    throw DataError(source, "", "a Kalibr file with " + std::to_string(cams.size()) + " cameras (" + list +
                                    "): name the one to read (--camera on the command line)");
  }
  for (const auto& c : cams)
    if (c.first == wanted) return c;
  throw DataError(source, "", "no camera '" + printable(wanted) + "' in this Kalibr file (it has " + list + ")");
}

// Where each parameter is in a format's file, for messages.
struct FieldNames {
  std::string xi, fx, fy, cx, cy, skew, width, height, blind, rim, distortion;
};

FieldNames catageoNames() {
  return {"xi", "fx", "fy", "cx", "cy", "skew", "image_width", "image_height", "blind_radius", "rim_radius",
          "distortion"};
}

FieldNames omnidirNames() {
  return {"xi", "camera_matrix", "camera_matrix", "camera_matrix", "camera_matrix", "camera_matrix",
          "image_width", "image_height", "", "", "distortion_coefficients"};
}

FieldNames kalibrNames(const std::string& cam) {
  const std::string in = cam + "intrinsics", res = cam + "resolution";
  return {in, in, in, in, in, "", res, res, "", "", cam + "distortion_coeffs"};
}

// Parameters that every reader accepts one by one but that together make
// no usable camera: refused here, naming the field to fix, rather than
// later as "every source lies where the metric is undefined" or "the grid
// mesh has no triangle". In order: the image, the principal point, xi, the
// pixel's angle at the principal point, then the domain and the sphere
// metric sampled over the annulus.
void checkUsable(const UnifiedCamera& cam, const std::string& source, const FieldNames& f) {
  const CameraParameters& p = cam.parameters();
  auto fail = [&](const std::string& field, const std::string& problem) { throw DataError(source, field, problem); };
  const int w = p.image_size.width, h = p.image_size.height;
  const std::string size = std::to_string(w) + "x" + std::to_string(h);
  if (w < 2 || h < 2) fail(w < 2 ? f.width : f.height, "must be at least 2 pixels (the image is " + size + ")");
  const bool cx_in = p.cx >= 0.0 && p.cx <= w - 1.0, cy_in = p.cy >= 0.0 && p.cy <= h - 1.0;
  if (!cx_in || !cy_in)
    fail(cx_in ? f.cy : f.cx, "the principal point (" + num(p.cx) + ", " + num(p.cy) + ") is outside the " + size +
                                  " image: the mirror is seen about it");
  if (p.xi > 1.0) {
    // The model lifts normalised points within 1 / sqrt(xi^2 - 1) of the axis.
    const double reach = std::min(p.fx, p.fy) / std::sqrt(p.xi * p.xi - 1.0);
    if (!(reach > p.blind_radius + 1.0))
      fail(f.xi, "xi = " + num(p.xi) + " lifts only the pixels within " + num(reach) +
                     " px of the principal point" + (p.blind_radius > 0.0 ? ", inside the blind spot" : ""));
  }
  // A pixel at the principal point: the columns of ds/du, in radians.
  cv::Vec3d s;
  cv::Matx32d J;
  cam.lift(cv::Vec2d(p.cx, p.cy), s, &J);
  const double ax = std::hypot(J(0, 0), J(1, 0), J(2, 0)), ay = std::hypot(J(0, 1), J(1, 1), J(2, 1));
  auto sane = [](double a) { return a >= 1e-9 && a <= 1.0; };
  const std::string range = " rad (a camera's pixels span 1e-9 to 1 rad)";
  if (!sane(ax))
    fail(f.fx, "a pixel at the principal point spans " + num(ax) + range + " along x with fx = " + num(p.fx));
  if (!sane(ay)) {
    const bool skewed = std::abs(p.skew) > p.fy;
    fail(skewed ? f.skew : f.fy, "a pixel at the principal point spans " + num(ay) + range + " along y with " +
                                     (skewed ? "skew = " + num(p.skew) : "fy = " + num(p.fy)));
  }
  // The domain and the sphere metric, sampled on circles between the blind
  // spot and the rim: a 2x2 block of pixels in the domain (one triangle of
  // the pixel grid) somewhere, a finite positive-definite metric at most
  // samples.
  const double blind = p.blind_radius, rim = cam.effectiveRimRadius();
  int blocks = 0, samples = 0, good = 0;
  for (int k = 0; k < 16; ++k) {
    const double r = blind + (rim - blind) * (k + 0.5) / 16.0;
    for (int a = 0; a < 64; ++a) {
      const double t = 2.0 * CV_PI * a / 64.0;
      const double x = p.cx + r * std::cos(t), y = p.cy + r * std::sin(t);
      if (!(x >= 0.0 && y >= 0.0 && x <= w - 2.0 && y <= h - 2.0)) continue;
      const double x0 = std::floor(x), y0 = std::floor(y);
      const bool block = cam.inMirror({x0, y0}) && cam.inMirror({x0 + 1, y0}) && cam.inMirror({x0, y0 + 1}) &&
                         cam.inMirror({x0 + 1, y0 + 1});
      if (!block) continue;
      ++blocks;
      ++samples;
      if (!cam.lift(cv::Vec2d(x, y), s, &J)) continue;
      const cv::Matx22d G = J.t() * J;
      const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
      if (std::isfinite(G(0, 0)) && std::isfinite(G(1, 1)) && std::isfinite(G(0, 1)) && det > 0.0) ++good;
    }
  }
  const std::string distortion = "k1 k2 p1 p2 = " + num(p.distortion[0]) + " " + num(p.distortion[1]) + " " +
                                 num(p.distortion[2]) + " " + num(p.distortion[3]);
  if (blocks == 0) {
    if (rim <= blind + 1.0)
      fail(p.rim_radius > 0.0 ? f.rim : f.blind,
           "the image domain is empty: the blind spot (" + num(blind) + " px) leaves nothing inside the rim (" +
               num(rim) + " px" + (p.rim_radius > 0.0 ? "" : ", the largest circle about the principal point in the image") +
               ")");
    fail(cam.hasDistortion() ? f.distortion : "",
         "the image domain is empty: no pixel between the blind spot and the rim lifts to the sphere" +
             (cam.hasDistortion() ? " (the distortion " + distortion + " cannot be inverted there)" : std::string()));
  }
  if (2 * good < samples)
    fail(cam.hasDistortion() ? f.distortion : "",
         "the sphere metric is not finite and positive over most of the image domain" +
             (cam.hasDistortion() ? " (distortion " + distortion + ")" : std::string()));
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

UnifiedCamera parseCalibration(const std::string& text, const std::string& source, CalibrationFormat* format) {
  return parseCalibration(text, source, CalibrationOptions{}, format);
}

namespace {

// parseCalibration, with the folder that relative paths in the file (the
// body mask) are relative to: the file's own, or "" (the current directory)
// for text.
UnifiedCamera parseIn(const std::string& text, const std::string& source, const CalibrationOptions& options,
                      CalibrationFormat* format, const std::string& base) {
  const Value root = parseDocument(text, source);
  if (root.kind != Value::Kind::Map)
    throw DataError(source, "", "not a mapping of calibration fields");

  CameraParameters p;
  CalibrationFormat found;
  FieldNames names;
  if (root.find("model")) {
    found = CalibrationFormat::Catageo;
    p = readCatageo(FieldReader(source, root), base);
    names = catageoNames();
  } else if (root.find("camera_matrix") || root.find("xi")) {
    found = CalibrationFormat::OpenCVOmnidir;
    p = readOpenCVOmnidir(FieldReader(source, root));
    names = omnidirNames();
  } else {
    found = CalibrationFormat::Kalibr;
    const auto [name, cam] = kalibrCamera(root, source, options.camera);
    p = readKalibr(FieldReader(source, *cam, name + "."));
    names = kalibrNames(name + ".");
  }
  if (found != CalibrationFormat::Kalibr && !options.camera.empty())
    throw DataError(source, "", "camera '" + printable(options.camera) + "' was asked for, but a " + toString(found) +
                                    " calibration describes one camera, unnamed");
  if (format) *format = found;
  // The image the calibration describes must be one readImage would read.
  const long long pixels = static_cast<long long>(p.image_size.width) * p.image_size.height;
  if (pixels > maxImagePixels())
    detail::throwOverPixelLimit(source, "the image size " + std::to_string(p.image_size.width) + "x" +
                                            std::to_string(p.image_size.height) + " is");
  try {
    const UnifiedCamera camera(p);
    checkUsable(camera, source, names);
    return camera;
  } catch (const InvalidArgument& e) {
    throw DataError(source, "", e.what());
  }
}

// The camera in catageo's YAML, its body mask referred to as `body_mask_file`.
std::string formatWith(const UnifiedCamera& camera, const std::string& body_mask_file) {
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
  fs << "forward_angle" << p.forward_angle;
  if (!p.body_mask.empty()) {
    if (body_mask_file.empty())
      throw InvalidArgument("formatCalibration: the camera has a body mask but no body_mask_file to refer to it by "
                            "(save the mask and set body_mask_file)");
    fs << "body_mask" << body_mask_file;
  }
  return fs.releaseAndGetString();
}

}  // namespace

UnifiedCamera parseCalibration(const std::string& text, const std::string& source, const CalibrationOptions& options,
                               CalibrationFormat* format) {
  return parseIn(text, source, options, format, "");
}

UnifiedCamera readCalibration(const std::string& path, CalibrationFormat* format) {
  return readCalibration(path, CalibrationOptions{}, format);
}

UnifiedCamera readCalibration(const std::string& path, const CalibrationOptions& options, CalibrationFormat* format) {
  return parseIn(detail::readBounded(path, kMaxCalibrationBytes, "a calibration file is never that large"), path,
                 options, format, std::filesystem::path(path).parent_path().string());
}

std::string formatCalibration(const UnifiedCamera& camera) {
  return formatWith(camera, camera.parameters().body_mask_file);
}

void writeCalibration(const std::string& path, const UnifiedCamera& camera, bool overwrite) {
  // The body mask as a path from the written file's folder: relative when
  // the mask is in that folder or below it, else absolute.
  std::string mask = camera.parameters().body_mask_file;
  if (!mask.empty()) {
    namespace fs = std::filesystem;
    const fs::path file = fs::absolute(mask).lexically_normal();
    const fs::path dir = fs::absolute(path).lexically_normal().parent_path();
    const fs::path relative = file.lexically_relative(dir);
    const bool below = !relative.empty() && *relative.begin() != "..";
    mask = below ? relative.string() : file.string();
  }
  writeFileAtomically(path, formatWith(camera, mask), overwrite);
}

}  // namespace catageo
