#include "levelset/base/view.h"

#include "levelset/base/error.h"

#include <charconv>
#include <cmath>
#include <string>

namespace levelset {
namespace {

bool parse_double(std::string_view s, double& out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}

} // namespace

View parse_view(std::string_view text) {
  if (text == "front") return {0, 0};
  if (text == "back") return {180, 0};
  if (text == "left") return {-90, 0};
  if (text == "right") return {90, 0};
  if (text == "top") return {0, 90};
  if (text == "bottom") return {0, -90};
  const auto comma = text.find(',');
  View v;
  if (comma == std::string_view::npos || !parse_double(text.substr(0, comma), v.azimuth_deg) ||
      !parse_double(text.substr(comma + 1), v.elevation_deg))
    throw usage_error("view '" + std::string(text) +
                      "': expected front|back|left|right|top|bottom or AZIMUTH,ELEVATION in degrees");
  if (std::abs(v.elevation_deg) > 90.0) throw usage_error("view elevation must be within -90..90 degrees");
  return v;
}

std::pair<int, int> parse_size(std::string_view text) {
  const auto x = text.find_first_of("xX");
  int w = 0, h = 0;
  auto parse_int = [](std::string_view s, int& out) {
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size() && !s.empty();
  };
  if (x == std::string_view::npos || !parse_int(text.substr(0, x), w) || !parse_int(text.substr(x + 1), h) ||
      w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw usage_error("size '" + std::string(text) + "': expected WxH with 1..16384 pixels, e.g. 800x600");
  return {w, h};
}

} // namespace levelset
