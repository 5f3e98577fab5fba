#pragma once
// PNG files for goal images and pictures (OpenCV stays inside the .cpp).
#include <filesystem>

#include "qnav/types/image.hpp"

namespace qnav {

// Reads an 8-bit colour image as RGB; throws Error naming the file if it cannot be read.
ImageRGB read_image_rgb(const std::filesystem::path& file);
// Writes RGB as PNG (creating folders); throws Error naming the file on failure.
void write_png(const std::filesystem::path& file, const ImageRGB& image);

}  // namespace qnav
