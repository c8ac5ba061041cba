#include "app/FigureData.h"

#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <limits>

#include "app/RunCommand.h"
#include "control/DiscretePrimitive.h"

namespace crawlsim {

int writeDiscreteFigureData(const std::string& path, double gamma, double duration, double step) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::cerr << "crawlsim: cannot write " << path << "\n";
    return kExitBadInput;
  }
  auto goalAt = [](double t) { return (t >= 2 && t < 4) ? 0.1 : ((t >= 4 && t < 8) ? -0.2 : 0.0); };
  DiscretePrimitive d;
  std::fputs("t,u,v,g\n", f);
  const long n = std::lround(duration / step);
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * step;
    d.setGoal(goalAt(t));
    std::fputs(fmt::format("{:.4f},{:.8f},{:.8f},{:.2f}\n", t, d.getState().u, d.getState().v, d.getGoal()).c_str(), f);
    d.step(step, gamma, std::numeric_limits<double>::infinity());
  }
  std::fclose(f);
  return kExitOk;
}

}  // namespace crawlsim
