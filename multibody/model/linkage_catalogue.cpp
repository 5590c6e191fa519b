#include "mechsynth/multibody/model/linkage_catalogue.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mechsynth::multibody {

std::string parallelogramChain(int n) {
  if (n < 1) throw std::invalid_argument("a chain needs at least one four-bar");
  const double c = std::cos(80.0 * M_PI / 180.0), s = std::sin(80.0 * M_PI / 180.0);
  auto d = [](int i) { return i % 2 == 0 ? 50 : 30; };  // where coupler i meets its rockers [mm]
  // rocker i carries the couplers i - 1 and i
  auto attachments = [&](int i) {
    std::set<int> a;
    if (i > 0) a.insert(d(i - 1));
    if (i < n) a.insert(d(i));
    return a;
  };
  std::ostringstream os;
  os.precision(17);
  os << "# " << n << " parallelogram four-bars in a chain (multibody::parallelogramChain)\n";
  os << "units length mm angle deg time s\n";
  for (int i = 0; i <= n; ++i) {
    os << "point G" << i << " = (" << 100 * i << ", 0)\n";
    for (int a : attachments(i)) os << "point P" << i << "_" << a << " = (" << 100 * i + a * c << ", " << a * s << ")\n";
  }
  for (int i = 0; i <= n; ++i) {
    os << "body rocker" << i << " G" << i;
    for (int a : attachments(i)) os << " P" << i << "_" << a;
    os << "\nrevolute G" << i << " ground rocker" << i << "\n";
  }
  for (int i = 0; i < n; ++i) {
    const std::string a = "P" + std::to_string(i) + "_" + std::to_string(d(i));
    const std::string b = "P" + std::to_string(i + 1) + "_" + std::to_string(d(i));
    os << "body coupler" << i << " " << a << " " << b << "\nrevolute " << a << " rocker" << i << " coupler" << i
       << "\nrevolute " << b << " coupler" << i << " rocker" << i + 1 << "\n";
  }
  os << "drive rocker0 angle = 20 * sin(360 * t)\nsimulate t = 0 .. 1 samples 101\n";
  os << "output P" << n << "_" << d(n - 1) << "\n";
  return os.str();
}

}  // namespace mechsynth::multibody
