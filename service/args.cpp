#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "service/commands.hpp"
#include "service/scene_json.hpp"
#include "sim_core/virtual_tests/procedures.hpp"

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

namespace {

// What the user gave: a number as typed ("got 3", "got nan"), anything else quoted.
std::string given(const std::string& text, bool is_number) {
  return is_number ? "(got " + text + ")" : "(got '" + text + "')";
}

// "a number in [0, 2]", "a number >= 0", "a finite number".
std::string number_range(double lo, double hi) {
  char range[96];
  if (std::isinf(lo) && std::isinf(hi))
    return "a finite number";
  if (std::isinf(hi))
    std::snprintf(range, sizeof range, "a number >= %g", lo);
  else if (std::isinf(lo))
    std::snprintf(range, sizeof range, "a number <= %g", hi);
  else
    std::snprintf(range, sizeof range, "a number in [%g, %g]", lo, hi);
  return range;
}

// text as a number; false when it is not one (empty, trailing characters).
bool read_number(const std::string& text, double& v) {
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0';
}

}  // namespace

double parse_number(const std::string& option, const std::string& text, double lo, double hi) {
  double v = 0.0;
  const bool is_number = read_number(text, v);
  if (!is_number || !std::isfinite(v) || v < lo || v > hi)
    throw InputError(option, "must be " + number_range(lo, hi) + " " + given(text, is_number));
  return v;
}

double parse_number(const std::string& option, const std::string& text) {
  return parse_number(option, text, -std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::infinity());
}

long long parse_count(const std::string& option, const std::string& text, long long lo,
                      long long hi) {
  double v = 0.0;
  const bool is_number = read_number(text, v);
  if (!is_number || !std::isfinite(v) || v < static_cast<double>(lo) ||
      v > static_cast<double>(hi) || std::floor(v) != v) {
    throw InputError(option, "must be a whole number in [" + std::to_string(lo) + ", " +
                                 std::to_string(hi) + "] " + given(text, is_number));
  }
  return static_cast<long long>(v);
}

void check_preset_option(const std::string& text) {
  if (!sim::parse_preset(text))
    throw InputError("--preset", "must be quick, standard or report (got '" + text + "')");
}

int input_error(const char* command, const std::exception& e, bool json_out, const char* usage) {
  const auto* field_error = dynamic_cast<const InputError*>(&e);
  const std::string field = field_error ? field_error->field() : "(arguments)";
  // An InputError's what() is "FIELD: MESSAGE".
  const std::string message = field_error ? e.what() + field.size() + 2 : e.what();
  if (json_out) {
    std::printf("%s\n",
                nlohmann::json{{"error", {{"field", field}, {"message", message}}}}.dump().c_str());
  }
  std::fprintf(stderr, "wetbase %s: %s\n%s", command, e.what(), usage ? usage : "");
  return 2;
}

}  // namespace wetbase::service
