// PNG output through stb_image_write (libstb).
#include <stb_image_write.h>

#include "persona/engine/engine.h"

namespace persona {

Result<void> write_png(const std::string& path, const RenderedImage& image) {
  if (image.width == 0 || image.height == 0 || image.rgba8.size() != std::size_t{image.width} * image.height * 4)
    return Error{ErrorCode::invalid_argument, "write_png: the image is empty or its size does not match", path};
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  if (!stbi_write_png(path.c_str(), w, h, 4, image.rgba8.data(), w * 4))
    return Error{ErrorCode::io, "could not write the PNG", path};
  return {};
}

}  // namespace persona
