#pragma once
// `crawlsim figure-data discrete`: the data of the paper's Fig. 5 (the discrete primitive
// alone, g = 0.1 on [2, 4] s, -0.2 on [4, 8] s, 0 elsewhere), from the same code the
// controller runs.
#include <string>

namespace crawlsim {

int writeDiscreteFigureData(const std::string& path, double gamma, double duration, double step);

}  // namespace crawlsim
