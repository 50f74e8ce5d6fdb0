// The library's version (issue 13): shellik/version.h, shellik::version(),
// shk_version(), and the writer field every baked asset carries.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "baked_bar.h"
#include "shellik/asset.h"
#include "shellik/content/shapes.h"
#include "shellik/shellik_c.h"
#include "shellik/version.h"

namespace shellik {
namespace {

TEST(Version, LibraryAndHeadersAgree) {
  EXPECT_STREQ(version(), SHELLIK_VERSION_STRING);
  char expected[32];
  std::snprintf(expected, sizeof expected, "%d.%d.%d", SHELLIK_VERSION_MAJOR, SHELLIK_VERSION_MINOR,
                SHELLIK_VERSION_PATCH);
  EXPECT_STREQ(version(), expected);
  EXPECT_EQ(shk_version(), static_cast<std::uint32_t>(SHELLIK_VERSION));
  EXPECT_EQ(SHELLIK_VERSION, SHELLIK_VERSION_MAJOR * 10000 + SHELLIK_VERSION_MINOR * 100 + SHELLIK_VERSION_PATCH);
  EXPECT_STREQ(shk_version_string(), version());
}

TEST(Version, TheBakerWritesItIntoTheAsset) {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, {}, testing::bar_description(bar, /*frozen_bottom=*/false), &bytes).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  EXPECT_EQ(std::string(asset.writer()), std::string("shellik ") + SHELLIK_VERSION_STRING);
}

}  // namespace
}  // namespace shellik
