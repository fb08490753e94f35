// The views and image sizes the renderers take: named views, AZ,EL, WxH, and what is refused.
#include "levelset/base/view.h"

#include "levelset/base/error.h"

#include <gtest/gtest.h>

using namespace levelset;

TEST(View, ViewsAndSizesParse) {
  EXPECT_EQ(parse_view("left").azimuth_deg, -90);
  EXPECT_EQ(parse_view("top").elevation_deg, 90);
  const View v = parse_view("30,-15.5");
  EXPECT_EQ(v.azimuth_deg, 30);
  EXPECT_EQ(v.elevation_deg, -15.5);
  EXPECT_THROW((void)parse_view("sideways"), levelset::Error);
  EXPECT_THROW((void)parse_view("10,100"), levelset::Error);
  EXPECT_EQ(parse_size("640x480"), std::make_pair(640, 480));
  EXPECT_THROW((void)parse_size("640"), levelset::Error);
  EXPECT_THROW((void)parse_size("0x10"), levelset::Error);
  EXPECT_THROW((void)parse_size("10x-1"), levelset::Error);
}
