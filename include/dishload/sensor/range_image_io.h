#pragma once
/// @file
/// Writing range scans: the depth image as a 16-bit greyscale PNG in millimetres or as a float PFM, and the
/// organised cloud as PCD. Every file is written atomically (WriteFileAtomically): a failure never leaves
/// a half-written file. Errors are FileError naming the path, or InvalidInput for unwritable data.

#include <cstdint>
#include <string>
#include <vector>

#include "dishload/sensor/range_sensor.h"

namespace dishload {

/// A PNG file (colour type 0, bit depth 16, no interlace, filter 0 on every row) holding `width` x
/// `height` big-endian samples, row-major. Our own encoder: the zlib stream uses stored (uncompressed)
/// deflate blocks with its Adler-32, each chunk its CRC-32; no library. Throws InvalidInput unless
/// samples.size() == width * height and both are >= 1.
std::string EncodePng16(int width, int height, const std::vector<std::uint16_t>& samples);

/// An 8-bit RGB PNG (colour type 2, bit depth 8) of `width` x `height` pixels, row-major, 3 bytes (r, g, b)
/// per pixel; the same stored-deflate encoder (for plots). Throws InvalidInput unless rgb.size() ==
/// 3 * width * height and both are >= 1.
std::string EncodePngRgb8(int width, int height, const std::vector<std::uint8_t>& rgb);

/// Depths in millimetres rounded to nearest, 0 for no return (NaN; a depth below 0.5 mm also gives 0, which
/// no preset can measure). Throws InvalidInput naming the pixel
/// if a depth is negative or rounds above 65535 mm.
std::vector<std::uint16_t> DepthToMillimetres(const RangeScan& scan);

/// Writes EncodePng16(DepthToMillimetres(scan)). Throws FileError / InvalidInput.
void SaveDepthPng(const std::string& path, const RangeScan& scan);

/// Writes the depths as a greyscale PFM ("Pf", scale -1: little-endian float32, rows bottom to top as the
/// format requires); no return is NaN. Throws FileError.
void SaveDepthPfm(const std::string& path, const RangeScan& scan);

/// Writes scan.cloud_W as an organised binary PCD (FIELDS x y z, float32, WIDTH width, HEIGHT height,
/// VIEWPOINT the sensor pose X_WS), NaN points kept. LoadPointCloud with NonFinitePolicy::kDrop reads the
/// returned points back. Throws FileError.
void SaveOrganizedPcd(const std::string& path, const RangeScan& scan);

}  // namespace dishload
