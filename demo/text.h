// A tiny built-in 5x7 bitmap font for the window's on-screen text: each lit
// pixel becomes a quad (two triangles) in clip space, drawn by the renderer's
// overlay pipeline. Letters are shown upper case; unknown characters as blanks.
#pragma once

#include <string_view>
#include <vector>

#include <vulkan/vulkan.h>

#include <Eigen/Core>

#include "renderer.h"

namespace shellik::demo {

// Appends `text` with its top-left corner at pixel (x, y), each font pixel
// `scale` screen pixels wide, for a target of `extent` pixels.
void add_text(std::string_view text, float x, float y, float scale, const Eigen::Vector3f& color, VkExtent2D extent,
              std::vector<LineVertex>* triangles);

}  // namespace shellik::demo
