// SPDX-License-Identifier: GPL-3.0-or-later
//
// Free space against the exact labels of the ray-traced scene sets
// (data/scenes/sets.json): IoU and precision over the mirror per scene,
// for the paper's colour metric and for the library's default, with the
// time of each extraction. Makes the tables of docs/freespace.md.
//
//   build/bench/catageo_freespace_tables [--set tuning|evaluation|all] [--method paper|default|both]
//                                        [--first-pass-scale S]   (the default's; 1 = one resolution)
//                                        [--option NAME=VALUE]... (the default's FreeSpaceOptions, to tune on
//                                                                  the tuning set: competing_limit, ...)
#include <catageo/calibration.hpp>
#include <catageo/freespace.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

using namespace catageo;

namespace {

const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";

struct Score {
  double iou = 0.0, precision = 0.0, recall = 0.0, ms = 0.0;
  FreeSpace fs;
};

Score score(const UnifiedCamera& cam, const cv::Mat& image, const cv::Mat& label, const FreeSpaceOptions& o) {
  Score s;
  double best = 1e9;
  for (int i = 0; i < 3; ++i) {  // the fastest of three: the machine is shared
    s.fs = extractFreeSpace(image, cam, o);
    best = std::min(best, s.fs.seconds);
  }
  s.ms = 1e3 * best;
  const cv::Mat domain = cam.domainMask();
  const cv::Mat free = (s.fs.mask != 0) & domain, truth = (label != 0) & domain;
  const double inter = cv::countNonZero(free & truth), uni = cv::countNonZero(free | truth);
  const double n_free = cv::countNonZero(free), n_truth = cv::countNonZero(truth);
  s.iou = uni > 0 ? inter / uni : 1.0;
  s.precision = n_free > 0 ? inter / n_free : 1.0;
  s.recall = n_truth > 0 ? inter / n_truth : 1.0;
  return s;
}

// NAME=VALUE of one numeric FreeSpaceOptions field.
void setOption(FreeSpaceOptions& o, const std::string& assignment) {
  const std::map<std::string, double*> reals = {
      {"intensity_weight", &o.intensity_weight},       {"appearance_weight", &o.appearance_weight},
      {"appearance_scale", &o.appearance_scale},       {"texture_damping", &o.texture_damping},
      {"non_floor_likelihood", &o.non_floor_likelihood}, {"non_floor_appearance", &o.non_floor_appearance},
      {"competing_limit", &o.competing_limit},         {"working_scale", &o.working_scale},
      {"first_pass_scale", &o.first_pass_scale},       {"max_distance", &o.max_distance}};
  const std::map<std::string, int*> ints = {{"median_size", &o.median_size}, {"margin", &o.margin},
                                            {"morphology_radius", &o.morphology_radius}};
  const size_t eq = assignment.find('=');
  const std::string name = assignment.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : assignment.substr(eq + 1);
  if (const auto r = reals.find(name); r != reals.end() && !value.empty()) {
    *r->second = std::stod(value);
  } else if (const auto n = ints.find(name); n != ints.end() && !value.empty()) {
    *n->second = std::stoi(value);
  } else {
    std::cerr << "--option: expected NAME=VALUE with NAME one of";
    for (const auto& [k, v] : reals) std::cerr << " " << k;
    for (const auto& [k, v] : ints) std::cerr << " " << k;
    std::cerr << "\n";
    std::exit(2);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string set = "all", method = "both";
  FreeSpaceOptions defaults;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--set") set = argv[i + 1];
    else if (a == "--method") method = argv[i + 1];
    else if (a == "--first-pass-scale") defaults.first_pass_scale = std::atof(argv[i + 1]);
    else if (a == "--option") setOption(defaults, argv[i + 1]);
  }
  std::ifstream in(kScenes + "sets.json");
  const nlohmann::json sets = nlohmann::json::parse(in);
  std::vector<std::pair<std::string, FreeSpaceOptions>> methods;
  FreeSpaceOptions paper;
  paper.colour_metric = ColourMetric::Paper;
  if (method == "paper" || method == "both") methods.emplace_back("paper", paper);
  if (method == "default" || method == "both") methods.emplace_back("default", defaults);
  std::cout << "| scene | set |";
  for (const auto& m : methods) std::cout << " " << m.first << " IoU | precision | ms |";
  std::cout << " threshold (default) |\n|---|---|";
  for (size_t i = 0; i < methods.size(); ++i) std::cout << "---|---|---|";
  std::cout << "---|\n";
  std::vector<double> mean_iou(methods.size(), 0.0), min_prec(methods.size(), 1.0);
  int count = 0;
  struct PerSet {
    std::vector<double> iou, prec;
    int n = 0;
  };
  std::map<std::string, PerSet> per_set;
  for (const auto& scene : sets["scenes"]) {
    if (set != "all" && scene["set"] != set) continue;
    UnifiedCamera cam = readCalibration(kScenes + scene["calibration"].get<std::string>());
    if (scene.contains("body") && scene["body"].is_string()) {
      CameraParameters p = cam.parameters();
      p.body_mask = cv::imread(kScenes + scene["body"].get<std::string>(), cv::IMREAD_GRAYSCALE);
      cam = UnifiedCamera(p);
    }
    const cv::Mat image = cv::imread(kScenes + scene["image"].get<std::string>(), cv::IMREAD_UNCHANGED);
    const cv::Mat label = cv::imread(kScenes + scene["label"].get<std::string>(), cv::IMREAD_GRAYSCALE) > 127;
    std::cout << "| " << scene["name"].get<std::string>() << " | " << scene["set"].get<std::string>() << " |";
    std::string last;
    for (size_t k = 0; k < methods.size(); ++k) {
      const Score s = score(cam, image, label, methods[k].second);
      char buf[128];
      std::snprintf(buf, sizeof buf, " %.3f | %.3f | %.0f |", s.iou, s.precision, s.ms);
      std::cout << buf;
      mean_iou[k] += s.iou;
      min_prec[k] = std::min(min_prec[k], s.precision);
      PerSet& ps = per_set[scene["set"].get<std::string>()];
      ps.iou.resize(methods.size(), 0.0);
      ps.prec.resize(methods.size(), 1.0);
      ps.iou[k] += s.iou;
      ps.prec[k] = std::min(ps.prec[k], s.precision);
      std::snprintf(buf, sizeof buf, " %s %.3g (confidence %.2f) |", toString(s.fs.threshold_method), s.fs.threshold,
                    s.fs.confidence);
      last = buf;
    }
    std::cout << last << "\n";
    ++count;
    ++per_set[scene["set"].get<std::string>()].n;
  }
  for (size_t k = 0; k < methods.size(); ++k)
    std::printf("\n%s: mean IoU %.3f, lowest precision %.3f over %d scenes", methods[k].first.c_str(),
                mean_iou[k] / std::max(count, 1), min_prec[k], count);
  for (const auto& [name, ps] : per_set)
    for (size_t k = 0; k < methods.size(); ++k)
      std::printf("\n%s, %s set: mean IoU %.3f, lowest precision %.3f over %d scenes", methods[k].first.c_str(),
                  name.c_str(), ps.iou[k] / std::max(ps.n, 1), ps.prec[k], ps.n);
  std::printf("\n");
  return 0;
}
