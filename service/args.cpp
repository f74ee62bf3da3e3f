#include <cmath>
#include <cstdio>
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
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    throw std::invalid_argument(option + " must be a number in " + range + " (got '" + text + "')");
  }
  return v;
}

long long parse_count(const std::string& option, const std::string& text, long long lo,
                      long long hi) {
  const double v = parse_number(option, text, static_cast<double>(lo), static_cast<double>(hi));
  if (std::floor(v) != v) {
    throw std::invalid_argument(option + " must be a whole number (got '" + text + "')");
  }
  return static_cast<long long>(v);
}

}  // namespace wetbase::service
