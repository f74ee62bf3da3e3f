#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "service/commands.hpp"

namespace wetbase::service {

bool Args::flag(const std::string& name) {
  for (std::size_t k = 0; k < args_.size(); ++k) {
    if (!used_[k] && args_[k] == name) {
      used_[k] = true;
      return true;
    }
  }
  return false;
}

bool Args::value(const std::string& name, std::string& out) {
  for (std::size_t k = 0; k < args_.size(); ++k) {
    if (!used_[k] && args_[k] == name) {
      if (k + 1 >= args_.size())
        throw std::invalid_argument(name + " needs a value");
      used_[k] = used_[k + 1] = true;
      out = args_[k + 1];
      return true;
    }
  }
  return false;
}

std::vector<std::string> Args::positional() const {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < args_.size(); ++k) {
    if (used_[k])
      continue;
    if (args_[k].size() > 1 && args_[k][0] == '-') {
      throw std::invalid_argument("unknown option " + args_[k]);
    }
    out.push_back(args_[k]);
  }
  return out;
}

double parse_number(const std::string& option, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    throw std::invalid_argument(option + " must be a number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "] (got '" + text + "')");
  }
  return v;
}

}  // namespace wetbase::service
