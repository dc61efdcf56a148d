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

inline double scikitFmmMilliseconds() {
  const char* script =
      "python3 -c \"import time,numpy as np,skfmm\n"
      "phi=np.ones((600,800)); phi[300,500]=-1\n"
      "ts=[]\n"
      "for i in range(5):\n"
      "  t=time.perf_counter(); skfmm.distance(phi,order=1); ts.append(time.perf_counter()-t)\n"
      "print(sorted(ts)[2]*1e3)\" 2>/dev/null";
  FILE* p = popen(script, "r");
  if (!p) return NAN;
  double ms = NAN;
  if (std::fscanf(p, "%lf", &ms) != 1) ms = NAN;
  pclose(p);
  return ms;
}

}  // namespace catageo::bench
