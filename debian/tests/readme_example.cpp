// The example of README.md, "Use from C++": the autopkgtest compiles it.
#include <catageo/calibration.hpp>
#include <catageo/freespace.hpp>
#include <catageo/planning.hpp>
#include <opencv2/imgcodecs.hpp>

#include <iostream>

int main() {
  try {
    const auto camera = catageo::readCalibration("robot.yaml");
    const auto free = catageo::extractFreeSpace(cv::imread("frame.png"), camera);
    const auto path = catageo::planPath(free.mask, camera, {558.8, 190.9}, {213.0, 276.2});
    return path.min_clearance_m > 0.2 ? 0 : 1;   // metres on the floor
  } catch (const catageo::Error& e) {   // a bad file, no path: says which and why
    std::cerr << e.what() << "\n";
    return 2;
  }
}
