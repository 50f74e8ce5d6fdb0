// The C interface, driven from C (c_api_scenario.c) on a baked bar.
#include <gtest/gtest.h>

#include "shellik/baker/bake.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"

extern "C" int shk_test_c_api_scenario(const void* bytes, size_t size);

namespace shellik {
namespace {

TEST(CApi, DrivesABakedBarFromC) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d;
  d.levels = {150};
  d.handles = {{"top", content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), 3.99), "", 1, "", false}};
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, {}, d, &bytes).ok());
  EXPECT_EQ(shk_test_c_api_scenario(bytes.data(), bytes.size()), 0);
}

}  // namespace
}  // namespace shellik
