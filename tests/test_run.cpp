// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo run on batches and videos: only the outputs asked for, failed
// frames reported while the others go on, one folder per input, outputs
// checked before the work, frames in parallel giving the serial outputs.
#include "cli_fixture.hpp"

#include <catageo/io.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <set>

using namespace catageo;

namespace {

const std::string kArgs = " --calib " + kSmallCamera + kSmallStartGoal;
const std::string kBadImages = CATAGEO_TEST_DATA "/bad_images/";

// The small image cut short: a PNG that libpng cannot finish.
void writeTruncated(const std::string& file) {
  const std::string png = readFile(kSmallImage);
  writeFileAtomically(file, png.substr(0, png.size() / 2));
}

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

nlohmann::json reportOf(const fs::path& dir) { return nlohmann::json::parse(readFile((dir / "report.json").string())); }

// A frame's report without what varies from run to run.
nlohmann::json withoutTimes(nlohmann::json r) {
  r.erase("seconds");
  for (const char* k : {"riemannian", "euclidean"})
    if (r.contains(k)) r[k].erase("seconds");
  return r;
}

}  // namespace

TEST_F(Cli, RunWritesOnlyTheOutputsAskedFor) {
  Outcome r = run("run " + kSmallImage + kArgs + " --outdir rep --outputs report -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(path("rep")), std::set<std::string>{"report.json"});
  const nlohmann::json rep = reportOf(path("rep"));
  const nlohmann::json& frame = rep["frames"][0];
  std::set<std::string> stages;
  for (const auto& [k, v] : frame["seconds"].items()) {
    stages.insert(k);
    EXPECT_GE(v.get<double>(), 0.0) << k;
  }
  EXPECT_EQ(stages,
            (std::set<std::string>{"decode", "freespace", "mesh", "plan_riemannian", "plan_euclidean", "write", "total"}))
      << "no pictures were made";
  EXPECT_GT(rep["frames_per_second"].get<double>(), 0.0);
  EXPECT_EQ(rep["outputs"], nlohmann::json::array({"report"}));
  EXPECT_TRUE(frame["comparison"]["riemannian_keeps_more_clearance"].get<bool>());

  r = run("run " + kSmallImage + kArgs + " --outdir pv --outputs paths,views -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(path("pv")), (std::set<std::string>{"path_riemannian.json", "path_euclidean.json", "path_riemannian.csv",
                                                         "path_euclidean.csv", "birdseye.png", "birdseye_clearance.png",
                                                         "panorama.png"}));
  r = run("run " + kSmallImage + kArgs + " --outdir m --outputs maps -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(path("m")),
            (std::set<std::string>{"mask.png", "colour_distance.tiff", "clearance_riemannian.tiff", "clearance_euclidean.tiff",
                                   "potential_riemannian.tiff", "potential_euclidean.tiff"}));
  r = run("run " + kSmallImage + kArgs + " --outdir x --outputs report,movies");
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("--outputs: 'movies' is not one of report,paths,maps,pictures,views"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("x")));
}

TEST_F(Cli, RunGoesOnPastAFailedFrameAndReportsIt) {
  fs::create_directories(path("in"));
  fs::copy_file(kSmallImage, path("in/a.png"));
  writeTruncated(path("in/b.png"));
  fs::copy_file(kSmallImage, path("in/c.png"));
  const Outcome r = run("run in" + kArgs + " --outdir out --outputs report,paths -q");
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_EQ(r.err, "catageo run: in/b.png: not an image OpenCV can decode (or truncated)\n");
  const nlohmann::json rep = reportOf(path("out"));
  ASSERT_EQ(rep["frames"].size(), 3u);
  EXPECT_EQ(rep["frames_failed"], 1);
  EXPECT_EQ(rep["frames"][1]["input"], "in/b.png");
  EXPECT_EQ(rep["frames"][1]["exit_code"], 65);
  EXPECT_TRUE(rep["frames"][1].contains("error"));
  for (int i : {0, 2}) EXPECT_TRUE(rep["frames"][i].contains("comparison")) << i;
  EXPECT_TRUE(fs::exists(path("out/c/path_riemannian.json"))) << "the frame after the failure ran";
  EXPECT_TRUE(fs::exists(path("out/c/report.json")));
  EXPECT_FALSE(fs::exists(path("out/b")));
}

TEST_F(Cli, InputsWithTheSameStemGetTheirOwnFolders) {
  fs::create_directories(path("a"));
  fs::create_directories(path("b"));
  const cv::Mat img = cv::imread(kSmallImage);
  for (const char* f : {"a/x.png", "b/x.png", "frame.png", "frame.jpg", "x_png.png"}) ASSERT_TRUE(cv::imwrite(path(f), img));
  const Outcome r = run("run a/x.png b/x.png frame.png frame.jpg x_png.png" + kArgs + " --outdir out --outputs report -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rep = reportOf(path("out"));
  std::vector<std::string> folders;
  for (const auto& f : rep["frames"]) folders.push_back(f["outdir"]);
  EXPECT_EQ(folders, (std::vector<std::string>{"x_png_2", "x_png_3", "frame_png", "frame_jpg", "x_png"}));
  for (const std::string& f : folders) EXPECT_TRUE(fs::exists(path("out/" + f + "/report.json"))) << f;
}

TEST_F(Cli, ExistingOutputsAreRefusedBeforeTheWork) {
  ASSERT_EQ(run("run " + kSmallImage + kArgs + " --outdir out -q").code, 0);
  const std::string before = readFile(path("out/report.json"));
  // The input now is broken: had the frame been read, that would be the error.
  writeTruncated(path("hall.png"));
  const Outcome r = run("run hall.png" + kArgs + " --outdir out");
  EXPECT_EQ(r.code, 73) << r.err;
  EXPECT_EQ(r.err, "catageo run: out/report.json: exists (use --overwrite to replace it)\n");
  EXPECT_EQ(readFile(path("out/report.json")), before);
  // A video's frame folders too.
  fs::create_directories(path("vid/frame_00000"));
  const Outcome v = run("run " + kSamples + "/scenes/none.avi" + kArgs + " --outdir vid");
  EXPECT_EQ(v.code, 66) << v.err;  // a missing input first
  std::ofstream(path("clip.avi")) << "x";
  const Outcome w = run("run clip.avi" + kArgs + " --outdir vid --outputs paths");
  EXPECT_EQ(w.code, 73) << w.err;
  EXPECT_NE(w.err.find("vid/frame_00000: exists"), std::string::npos) << w.err;
}

TEST_F(Cli, AnOutdirThatCannotBeAFolderExitsWith73) {
  std::ofstream(path("file")) << "x";
  for (const char* dir : {"file", "file/sub"}) {
    const Outcome r = run("run " + kSmallImage + kArgs + " --outdir " + dir);
    EXPECT_EQ(r.code, 73) << dir << ": " << r.err;
    EXPECT_NE(r.err.find(std::string("catageo run: ") + dir + ": cannot create the folder"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
}

TEST_F(Cli, CorruptVideoFramesAreReportedAndTheOthersRun) {
  const cv::Mat frame = cv::imread(kSmallImage);
  {
    cv::VideoWriter video(path("in.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, frame.size());
    ASSERT_TRUE(video.isOpened());
    for (int i = 0; i < 6; ++i) video.write(frame);
  }
  // Break the headers of the third frame (its JPEG markers up to the scan).
  std::string bytes = readFile(path("in.avi"));
  size_t at = 0;
  for (int k = 0; k < 3; ++k) at = bytes.find("\xFF\xD8\xFF", at + 2);
  ASSERT_NE(at, std::string::npos);
  const size_t scan = bytes.find("\xFF\xDA", at);
  ASSERT_NE(scan, std::string::npos);
  for (size_t i = at + 2; i < scan + 200; ++i) bytes[i] = static_cast<char>(bytes[i] * 31 + 17);
  writeFileAtomically(path("bad.avi"), bytes);
  const Outcome r = run("run bad.avi" + kArgs + " --outdir out --outputs report -q");
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_EQ(r.err.find("[mjpeg"), std::string::npos) << "no decoder chatter: " << r.err;
  const nlohmann::json rep = reportOf(path("out"));
  const nlohmann::json& v = rep["videos"][0];
  EXPECT_EQ(v["frames_declared"], 6);
  EXPECT_GE(v["frames_undecodable"].get<int>() + v["frames_missing"].get<int>(), 1) << v;
  EXPECT_GE(v["frames_decoded"].get<int>(), 2) << v;
  size_t ok = 0, failed = 0;
  for (const auto& f : rep["frames"]) (f.contains("error") ? failed : ok) += 1;
  EXPECT_EQ(ok, v["frames_decoded"].get<size_t>());
  EXPECT_EQ(failed, v["frames_undecodable"].get<size_t>());
  // Each problem is said once on stderr.
  EXPECT_EQ(static_cast<size_t>(std::count(r.err.begin(), r.err.end(), '\n')),
            failed + (v["frames_missing"].get<int>() > 0 ? 1 : 0))
      << r.err;
}

TEST_F(Cli, ATextFileNamedAviGetsOneMessage) {
  std::ofstream(path("text.avi")) << "hello, I am text\n";
  const Outcome r = run("run text.avi" + kArgs + " --outdir out -q");
  EXPECT_EQ(r.code, 65);
  EXPECT_EQ(r.err, "catageo run: text.avi: neither an image nor a video OpenCV can open\n");
}

TEST_F(Cli, FoldersAreScannedByWhatTheFilesAre) {
  fs::create_directories(path("in"));
  const cv::Mat img = cv::imread(kSmallImage), grey = cv::imread(kSmallImage, cv::IMREAD_GRAYSCALE);
  ASSERT_TRUE(cv::imwrite(path("in/a.pgm"), grey));
  ASSERT_TRUE(cv::imwrite(path("in/b.webp"), img, {cv::IMWRITE_WEBP_QUALITY, 101}));
  ASSERT_TRUE(cv::imwrite(path("in/c.pnm"), img));
  fs::copy_file(kSmallImage, path("in/d"));  // no extension: a PNG all the same
  ASSERT_TRUE(cv::imwrite(path("in/.hidden.png"), img));
  std::ofstream(path("in/notes.txt")) << "not an image";
  const Outcome r = run("run in" + kArgs + " --outdir out --outputs report -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rep = reportOf(path("out"));
  std::vector<std::string> inputs;
  for (const auto& f : rep["frames"]) inputs.push_back(f["input"]);
  EXPECT_EQ(inputs, (std::vector<std::string>{"in/a.pgm", "in/b.webp", "in/c.pnm", "in/d"}));
}

TEST_F(Cli, FramesInParallelGiveTheSerialOutputs) {
  fs::create_directories(path("in"));
  const std::string corpus = std::string(CATAGEO_TEST_DATA) + "/../fuzz/corpus/run_image/";
  for (const char* f : {"hall.png", "hall.jpg", "hall.bmp", "hall.webp"}) fs::copy_file(corpus + f, path(std::string("in/") + f));
  writeTruncated(path("in/hall_truncated.png"));
  const Outcome one = run("run in" + kArgs + " --outdir one --outputs report,paths,maps -q");
  const Outcome three = run("run in" + kArgs + " --outdir three --outputs report,paths,maps --threads 3 -q");
  EXPECT_EQ(one.code, 65);
  EXPECT_EQ(three.code, 65);
  EXPECT_EQ(one.err, three.err);
  const nlohmann::json a = reportOf(path("one")), b = reportOf(path("three"));
  ASSERT_EQ(a["frames"].size(), 5u);
  ASSERT_EQ(b["frames"].size(), 5u);
  EXPECT_EQ(b["threads"], 3);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(withoutTimes(a["frames"][i]), withoutTimes(b["frames"][i])) << i;
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(path("one"))) {
    if (!e.is_regular_file() || e.path().filename() == "report.json") continue;
    const fs::path rel = fs::relative(e.path(), path("one")), other = fs::path(path("three")) / rel;
    ASSERT_TRUE(fs::exists(other)) << rel;
    ++files;
    if (rel.extension() == ".json") {  // the paths; their seconds vary
      nlohmann::json x = nlohmann::json::parse(readFile(e.path().string())), y = nlohmann::json::parse(readFile(other.string()));
      x.erase("seconds"), y.erase("seconds");
      EXPECT_TRUE(x == y) << rel;
    } else {  // the maps, bit for bit
      EXPECT_TRUE(readFile(e.path().string()) == readFile(other.string())) << rel;
    }
  }
  EXPECT_EQ(files, 4u * 10u);  // 6 maps, 2 paths' JSON and CSV
}

TEST_F(Cli, TheProgressBarShowsFramesPerSecond) {
  // On a terminal only: script(1) gives the run one.
  const std::string cmd = kBinary + " run " + kSmallImage + " " + kSmallImage + kArgs + " --outdir out --outputs report";
  const int status = std::system(("cd '" + dir_.string() + "' && script -qec \"" + cmd + "\" /dev/null >tty.txt 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << slurp(path("tty.txt"));
  const std::string tty = slurp(path("tty.txt"));
  EXPECT_NE(tty.find("2/2, "), std::string::npos) << tty;
  EXPECT_NE(tty.find(" frames/s"), std::string::npos) << tty;
  EXPECT_EQ(run("run " + kSmallImage + " " + kSmallImage + kArgs + " --outdir out2 --outputs report").err.find("\r"),
            std::string::npos)
      << "no bar off a terminal";
}

TEST_F(Cli, ANavigatorKeptFromFrameToFrameGivesEachFrameItsOwnResult) {
  // The same image before and after another: its outputs are those of a
  // run of it alone, bit for bit (the state kept across frames is the
  // camera's, not the frames').
  fs::create_directories(path("in"));
  const std::string corpus = std::string(CATAGEO_TEST_DATA) + "/../fuzz/corpus/run_image/";
  fs::copy_file(kSmallImage, path("in/a.png"));
  fs::copy_file(corpus + "hall.jpg", path("in/b.jpg"));
  fs::copy_file(kSmallImage, path("in/c.png"));
  ASSERT_EQ(run("run in" + kArgs + " --outdir many --outputs report,paths,maps -q").code, 0);
  ASSERT_EQ(run("run " + kSmallImage + kArgs + " --outdir alone --outputs report,paths,maps -q").code, 0);
  EXPECT_FALSE(readFile(path("many/a/mask.png")) == readFile(path("many/b/mask.png"))) << "the frames differ";
  for (const char* frame : {"a", "c"}) {
    for (const std::string f : {"mask.png", "colour_distance.tiff", "clearance_riemannian.tiff", "potential_euclidean.tiff",
                                "path_riemannian.csv"})
      EXPECT_TRUE(readFile(path("many/") + frame + "/" + f) == readFile(path("alone/" + f))) << frame << " " << f;
    nlohmann::json x = nlohmann::json::parse(readFile(path("many/") + frame + "/path_riemannian.json"));
    nlohmann::json y = nlohmann::json::parse(readFile(path("alone/path_riemannian.json")));
    x.erase("seconds"), y.erase("seconds");
    EXPECT_TRUE(x == y) << frame;
    nlohmann::json r = reportOf(path("many"))["frames"][frame[0] == 'a' ? 0 : 2];
    nlohmann::json s = reportOf(path("alone"))["frames"][0];
    for (nlohmann::json* e : {&r, &s}) e->erase("input"), e->erase("outdir");
    EXPECT_EQ(withoutTimes(r), withoutTimes(s)) << frame;
  }
}
