#pragma once
// The OSMesa drawer: a Scene -> an Image, off screen (Debian's libosmesa6, llvmpipe). Spheres
// are point-sprite impostors with per-fragment depth and normal (big ones: icospheres), meshes
// flat-shaded with two-sided light, lines for edges and cables; then the legend and caption
// on the CPU.
#include <string>

#include "render/image.hpp"
#include "render/scene.hpp"

namespace scree::render {

/// Render a scene. Throws scree::Error("cannot create an OSMesa context ...") when there is
/// no context for this size.
Image draw(const Scene& s);
/// Build and draw in one go, writing the PNG (the snapshot path).
void snapshot(const Scene& s, const std::string& png_path);

/// For tests: make the next context creations fail as if OSMesa had refused.
void simulate_context_failure(bool on);
/// The largest image side OSMesa accepts here.
int max_image_size();

}  // namespace scree::render
