// The C interface, driven from C (c_api_scenario.c) on a baked bar.
#include <gtest/gtest.h>

#include "baked_bar.h"
#include "shellik/content/shapes.h"

extern "C" int shk_test_c_api_scenario(const void* bytes, size_t size);
extern "C" int shk_test_c_api_refusals(const void* bytes, size_t size);
extern "C" int shk_test_c_api_dynamics(const void* bytes, size_t size);
extern "C" int shk_test_c_api_regions(const void* bytes, size_t size);

namespace shellik {
namespace {

TEST(CApi, DrivesABakedBarFromC) {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, {}, testing::bar_description(bar, /*frozen_bottom=*/false), &bytes).ok());
  EXPECT_EQ(shk_test_c_api_scenario(bytes.data(), bytes.size()), 0);
}

// Refusals leave the next frame bit-identical to a twin's; soft targets and
// the frame's quality signal from C (c_api_refusals.c). The bar gets a hard
// "middle" handle beside its "top", which the scenario makes soft.
TEST(CApi, RefusedCallsChangeNothingAndSoftTargetsWork) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription description = testing::bar_description(bar, /*frozen_bottom=*/false);
  baker::HandleSpec middle;
  middle.name = "middle";
  middle.vertices = {static_cast<std::int32_t>(bar.rest.size() / 2)};
  description.handles.push_back(middle);
  std::vector<std::byte> bytes;
  const Status s = baker::bake(bar, {}, description, &bytes);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(shk_test_c_api_refusals(bytes.data(), bytes.size()), 0);
}

// The dynamic mode from C (c_api_dynamics.c): off is the quasi-static frame,
// refusals change nothing, velocities and teleports, the crowd calls.
TEST(CApi, TheDynamicModeFromC) {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, {}, testing::bar_description(bar, /*frozen_bottom=*/true), &bytes).ok());
  EXPECT_EQ(shk_test_c_api_dynamics(bytes.data(), bytes.size()), 0);
}

// Regions from C (c_api_regions.c): the count and each region's weights.
TEST(CApi, RegionWeightsFromC) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription description = testing::bar_description(bar, /*frozen_bottom=*/true);
  description.regions = 6;
  std::vector<std::byte> bytes;
  const Status s = baker::bake(bar, {}, description, &bytes);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(shk_test_c_api_regions(bytes.data(), bytes.size()), 0);
}

}  // namespace
}  // namespace shellik
