// The C interface, driven from C (c_api_scenario.c) on a baked bar.
#include <gtest/gtest.h>

#include "baked_bar.h"
#include "shellik/content/shapes.h"

extern "C" int shk_test_c_api_scenario(const void* bytes, size_t size);

namespace shellik {
namespace {

TEST(CApi, DrivesABakedBarFromC) {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, {}, testing::bar_description(bar, /*frozen_bottom=*/false), &bytes).ok());
  EXPECT_EQ(shk_test_c_api_scenario(bytes.data(), bytes.size()), 0);
}

}  // namespace
}  // namespace shellik
