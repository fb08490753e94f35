#pragma once
/// @file view.h
/// @brief The views and image sizes every renderer takes, as the options spell them (the CLI's
/// `--view` / `--size` and the viewer's): "front" looks along -Z (from +Z), "back" along +Z,
/// "left" from -X, "right" from +X, "top" from +Y, "bottom" from -Y; "AZ,EL" (degrees)
/// rotates the front view by azimuth AZ about +Y and then elevation EL towards +Y.

#include <string_view>
#include <utility>

namespace levelset {

struct View {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
};

/// Parses front|back|left|right|top|bottom|AZ,EL. @throw Error (Usage)
[[nodiscard]] View parse_view(std::string_view text);

/// Parses "WxH" (e.g. "800x600") with 1..16384 pixels a side. @throw Error (Usage)
[[nodiscard]] std::pair<int, int> parse_size(std::string_view text);

} // namespace levelset
