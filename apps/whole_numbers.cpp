#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <limits>
#include <string>

#include "apps/commands.hpp"

namespace mechsynth::apps {

namespace {

template <class T>
CLI::Validator wholeNumber() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const bool digits = !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
        if (!digits) return "'" + s + "' is not a whole number (digits only: no sign, point or exponent)";
        T v{};
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (r.ec != std::errc() || r.ptr != s.data() + s.size())
          return "'" + s + "' is larger than " + std::to_string(std::numeric_limits<T>::max());
        return {};
      },
      "", "whole number");
}

}  // namespace

void requireWholeNumbers(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (type.rfind("UINT", 0) == 0) o->check(wholeNumber<uint64_t>());
    else if (type.rfind("INT", 0) == 0) o->check(wholeNumber<int64_t>());
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) requireWholeNumbers(*sub);
}

}  // namespace mechsynth::apps
