// Depth PNG (own stored-deflate encoder), PFM and organised PCD writers.
#include "dishload/sensor/range_image_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

#include <Eigen/Geometry>

#include "dishload/core/error.h"
#include "dishload/core/file_util.h"

namespace dishload {

namespace {

// CRC-32 of PNG (ISO 3309, polynomial 0xEDB88320 reflected), table built once.
std::uint32_t Crc32(const std::string& data, std::size_t begin, std::size_t end) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = begin; i < end; ++i) c = table[(c ^ static_cast<unsigned char>(data[i])) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Adler-32 of the zlib stream (RFC 1950).
std::uint32_t Adler32(const std::string& data) {
  std::uint32_t a = 1, b = 0;
  for (const char ch : data) {
    a = (a + static_cast<unsigned char>(ch)) % 65521u;
    b = (b + a) % 65521u;
  }
  return (b << 16) | a;
}

void PutBE32(std::string* out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<char>((v >> s) & 0xFFu));
}

void PutChunk(std::string* png, const char* type, const std::string& data) {
  PutBE32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = png->size();
  png->append(type, 4);
  png->append(data);
  PutBE32(png, Crc32(*png, start, png->size()));
}

// A PNG of raw scanlines (each already starting with its filter byte 0): zlib stream with stored deflate
// blocks (CMF 0x78 = deflate, 32K window; FLG 0x01: check bits, 0x7801 % 31 == 0), its Adler-32, one IDAT.
std::string EncodePngScanlines(int width, int height, int bit_depth, int colour_type, const std::string& raw) {
  std::string z;
  z.push_back(static_cast<char>(0x78));
  z.push_back(static_cast<char>(0x01));
  std::size_t pos = 0;
  do {
    const std::size_t len = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + len == raw.size();
    z.push_back(static_cast<char>(last ? 1 : 0));  // BFINAL, BTYPE = 00
    z.push_back(static_cast<char>(len & 0xFFu));
    z.push_back(static_cast<char>(len >> 8));
    z.push_back(static_cast<char>(~len & 0xFFu));
    z.push_back(static_cast<char>((~len >> 8) & 0xFFu));
    z.append(raw, pos, len);
    pos += len;
  } while (pos < raw.size());
  PutBE32(&z, Adler32(raw));

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  PutBE32(&ihdr, static_cast<std::uint32_t>(width));
  PutBE32(&ihdr, static_cast<std::uint32_t>(height));
  ihdr.push_back(static_cast<char>(bit_depth));
  ihdr.push_back(static_cast<char>(colour_type));
  ihdr.push_back(0);     // compression
  ihdr.push_back(0);     // filter method
  ihdr.push_back(0);     // no interlace
  PutChunk(&png, "IHDR", ihdr);
  PutChunk(&png, "IDAT", z);
  PutChunk(&png, "IEND", "");
  return png;
}

}  // namespace

std::string EncodePng16(int width, int height, const std::vector<std::uint16_t>& samples) {
  DISHLOAD_THROW_UNLESS(width >= 1 && height >= 1, "PNG size must be at least 1 x 1, got " << width << " x " << height);
  DISHLOAD_THROW_UNLESS(samples.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                        "PNG needs " << width << " x " << height << " samples, got " << samples.size());
  // Raw scanlines: filter byte 0, then big-endian samples.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(height) * (1 + 2 * static_cast<std::size_t>(width)));
  for (int v = 0; v < height; ++v) {
    raw.push_back('\0');
    for (int u = 0; u < width; ++u) {
      const std::uint16_t s = samples[static_cast<std::size_t>(v) * width + u];
      raw.push_back(static_cast<char>(s >> 8));
      raw.push_back(static_cast<char>(s & 0xFFu));
    }
  }
  return EncodePngScanlines(width, height, 16, 0, raw);
}

std::string EncodePngRgb8(int width, int height, const std::vector<std::uint8_t>& rgb) {
  DISHLOAD_THROW_UNLESS(width >= 1 && height >= 1, "PNG size must be at least 1 x 1, got " << width << " x " << height);
  const std::size_t row = 3 * static_cast<std::size_t>(width);
  DISHLOAD_THROW_UNLESS(rgb.size() == row * static_cast<std::size_t>(height),
                        "RGB PNG needs 3 x " << width << " x " << height << " bytes, got " << rgb.size());
  std::string raw;
  raw.reserve(static_cast<std::size_t>(height) * (1 + row));
  for (int v = 0; v < height; ++v) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(rgb.data()) + static_cast<std::size_t>(v) * row, row);
  }
  return EncodePngScanlines(width, height, 8, 2, raw);
}

std::vector<std::uint16_t> DepthToMillimetres(const RangeScan& scan) {
  std::vector<std::uint16_t> mm(scan.depth.size(), 0);
  for (std::size_t i = 0; i < scan.depth.size(); ++i) {
    const double z = scan.depth[i];
    if (std::isnan(z)) continue;
    const double r = std::round(z * 1000.0);
    DISHLOAD_THROW_UNLESS(r >= 0 && r <= 65535, "depth " << z << " m at pixel (" << i % scan.width << ", "
                                                          << i / scan.width << ") does not fit a 16-bit millimetre PNG");
    mm[i] = static_cast<std::uint16_t>(r);
  }
  return mm;
}

void SaveDepthPng(const std::string& path, const RangeScan& scan) {
  WriteFileAtomically(path, EncodePng16(scan.width, scan.height, DepthToMillimetres(scan)));
}

void SaveDepthPfm(const std::string& path, const RangeScan& scan) {
  std::string out = "Pf\n" + std::to_string(scan.width) + " " + std::to_string(scan.height) + "\n-1.0\n";
  out.reserve(out.size() + 4 * scan.depth.size());
  for (int v = scan.height - 1; v >= 0; --v) {
    for (int u = 0; u < scan.width; ++u) {
      const float f = static_cast<float>(scan.depth_at(u, v));
      unsigned char b[4];
      std::uint32_t bits = 0;
      std::memcpy(&bits, &f, 4);
      for (int k = 0; k < 4; ++k) b[k] = static_cast<unsigned char>((bits >> (8 * k)) & 0xFFu);  // little-endian
      out.append(reinterpret_cast<const char*>(b), 4);
    }
  }
  WriteFileAtomically(path, out);
}

void SaveOrganizedPcd(const std::string& path, const RangeScan& scan) {
  const Eigen::Quaterniond q(scan.X_WS.linear());
  const Eigen::Vector3d t = scan.X_WS.translation();
  std::ostringstream h;
  h.precision(17);
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
       "COUNT 1 1 1\nWIDTH "
    << scan.width << "\nHEIGHT " << scan.height << "\nVIEWPOINT " << t.x() << ' ' << t.y() << ' ' << t.z() << ' '
    << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << "\nPOINTS " << scan.cloud_W.points.size()
    << "\nDATA binary\n";
  std::string out = h.str();
  out.reserve(out.size() + 12 * scan.cloud_W.points.size());
  for (const Eigen::Vector3d& p : scan.cloud_W.points) {
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(p[k]);
      std::uint32_t bits = 0;
      std::memcpy(&bits, &f, 4);
      for (int s = 0; s < 4; ++s) out.push_back(static_cast<char>((bits >> (8 * s)) & 0xFFu));
    }
  }
  WriteFileAtomically(path, out);
}

}  // namespace dishload
