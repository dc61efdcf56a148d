// SPDX-License-Identifier: GPL-3.0-or-later
//
// The yardstick of the speed targets: one isotropic, first-order,
// 4-neighbour scikit-fmm solve of an 800x600 grid from a point, timed in
// the same run as what is measured (median of 5), through the Python that
// is on PATH. NaN when scikit-fmm is not installed.
#pragma once

#include <cmath>
#include <cstdio>

namespace catageo::bench {

/// One solve's median time: wall clock, and the CPU time of the thread that
/// ran it (which a shared machine's other load inflates far less).
struct ReferenceTime {
  double wall_ms = NAN, cpu_ms = NAN;
};

inline ReferenceTime scikitFmm() {
  const char* script =
      "python3 -c \"import time,numpy as np,skfmm\n"
      "phi=np.ones((600,800)); phi[300,500]=-1\n"
      "ts=[]; cs=[]\n"
      "for i in range(5):\n"
      "  t=time.perf_counter(); c=time.thread_time(); skfmm.distance(phi,order=1)\n"
      "  cs.append(time.thread_time()-c); ts.append(time.perf_counter()-t)\n"
      "print(sorted(ts)[2]*1e3, sorted(cs)[2]*1e3)\" 2>/dev/null";
  ReferenceTime r;
  FILE* p = popen(script, "r");
  if (!p) return r;
  if (std::fscanf(p, "%lf %lf", &r.wall_ms, &r.cpu_ms) != 2) r = ReferenceTime{};
  pclose(p);
  return r;
}

inline double scikitFmmMilliseconds() { return scikitFmm().wall_ms; }

}  // namespace catageo::bench
