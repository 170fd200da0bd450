// Point-cloud I/O. PCD and PLY go through PCL's readers and writers (the only translation unit that includes
// pcl/io), XYZ through our own parser and writer. PCL reports problems on its console and returns a code;
// we silence the console for the duration of a call, check every code and the decoded data ourselves, and
// throw FileError naming the path.
#include "dishload/geometry/cloud_io.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <system_error>
#include <vector>


#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "dishload/core/error.h"
#include "dishload/core/file_util.h"
#include "dishload/core/log.h"
#include "geometry/pcl_quiet.h"

namespace dishload {
namespace {

namespace fs = std::filesystem;

std::string Extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// PCL's console verbosity is process-wide; hold it at "always" (i.e. quiet) while one of our calls runs.
using internal::QuietPcl;

bool IsGoodPoint(const PointCloud& cloud, int i) {
  if (!cloud.points[i].allFinite()) return false;
  if (cloud.has_normals()) {
    const Eigen::Vector3d& n = cloud.normals[i];
    if (!n.allFinite() || n.squaredNorm() == 0.0) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------------
// PCD / PLY through PCLPointCloud2

// Reads one scalar field of point i as a double; the caller has checked the field's type and bounds.
double ReadScalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    case pcl::PCLPointField::INT8: return static_cast<std::int8_t>(*p);
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
    default: return std::nan("");
  }
}

int TypeSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32: return 4;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 0;
  }
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& blob, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (const pcl::PCLPointField& f : blob.fields) {
      if (f.name == name) return &f;
    }
  }
  return nullptr;
}

PointCloud FromBlob(const std::string& path, const pcl::PCLPointCloud2& blob) {
  const pcl::PCLPointField* fx = FindField(blob, {"x"});
  const pcl::PCLPointField* fy = FindField(blob, {"y"});
  const pcl::PCLPointField* fz = FindField(blob, {"z"});
  if (!fx || !fy || !fz) {
    std::string names;
    for (const auto& f : blob.fields) names += " " + f.name;
    throw FileError(path, "the cloud has no x, y and z fields (fields:" + names + ")");
  }
  const pcl::PCLPointField* nx = FindField(blob, {"normal_x", "nx"});
  const pcl::PCLPointField* ny = FindField(blob, {"normal_y", "ny"});
  const pcl::PCLPointField* nz = FindField(blob, {"normal_z", "nz"});
  const bool normals = nx && ny && nz;
  const std::uint64_t width = blob.width, height = blob.height;
  const std::uint64_t n = width * height;
  // Validate the layout so that no read can leave the buffer, whatever the file claimed.
  if (blob.point_step == 0 && n > 0) throw FileError(path, "corrupt cloud: zero point step");
  if (height > 0 && (static_cast<std::uint64_t>(blob.row_step) < width * blob.point_step ||
                     static_cast<std::uint64_t>(blob.row_step) * height > blob.data.size())) {
    std::ostringstream os;
    os << "truncated or corrupt: " << width << " x " << height << " points of " << blob.point_step
       << " bytes need " << width * height * blob.point_step << " bytes, the file gave " << blob.data.size();
    throw FileError(path, os.str());
  }
  for (const pcl::PCLPointField* f : {fx, fy, fz, nx, ny, nz}) {
    if (!f) continue;
    const int size = TypeSize(f->datatype);
    if (size == 0 || f->offset + static_cast<std::uint64_t>(size) > blob.point_step) {
      throw FileError(path, "corrupt field '" + f->name + "' (type " + std::to_string(f->datatype) + ", offset " +
                                std::to_string(f->offset) + ", point step " + std::to_string(blob.point_step) + ")");
    }
  }
  PointCloud cloud;
  cloud.points.resize(n);
  if (normals) cloud.normals.resize(n);
  std::size_t i = 0;
  for (std::uint64_t r = 0; r < height; ++r) {
    for (std::uint64_t c = 0; c < width; ++c, ++i) {
      const std::uint8_t* p = blob.data.data() + r * blob.row_step + c * blob.point_step;
      cloud.points[i] = {ReadScalar(p + fx->offset, fx->datatype), ReadScalar(p + fy->offset, fy->datatype),
                         ReadScalar(p + fz->offset, fz->datatype)};
      if (normals) {
        cloud.normals[i] = {ReadScalar(p + nx->offset, nx->datatype), ReadScalar(p + ny->offset, ny->datatype),
                            ReadScalar(p + nz->offset, nz->datatype)};
      }
    }
  }
  return cloud;
}

// The fields x y z [nx ny nz] as FLOAT32, packed; PLY gets the conventional "nx" names, PCD PCL's "normal_x".
pcl::PCLPointCloud2 ToBlob(const PointCloud& cloud, bool ply_names) {
  pcl::PCLPointCloud2 blob;
  const bool normals = cloud.has_normals();
  const char* names[6] = {"x", "y", "z", ply_names ? "nx" : "normal_x", ply_names ? "ny" : "normal_y",
                          ply_names ? "nz" : "normal_z"};
  const int num_fields = normals ? 6 : 3;
  for (int k = 0; k < num_fields; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    blob.fields.push_back(f);
  }
  blob.height = 1;
  blob.width = static_cast<std::uint32_t>(cloud.size());
  blob.point_step = static_cast<std::uint32_t>(4 * num_fields);
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = true;
  blob.is_bigendian = false;
  blob.data.resize(static_cast<std::size_t>(blob.row_step));
  std::uint8_t* out = blob.data.data();
  for (int i = 0; i < cloud.size(); ++i) {
    float v[6];
    for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(cloud.points[i][k]);
    if (normals) {
      for (int k = 0; k < 3; ++k) v[3 + k] = static_cast<float>(cloud.normals[i][k]);
    }
    std::memcpy(out, v, 4 * num_fields);
    out += 4 * num_fields;
  }
  return blob;
}

// PCL's PLY reader accepts a file whose body is shorter than its header promises (it fills or stops
// silently in some versions). Read the header ourselves and check the vertex count it declares.
std::uint64_t PlyDeclaredVertices(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) throw FileError(path, "not a PLY file (no 'ply' magic)");
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word, element;
    ls >> word;
    if (word == "end_header") break;
    if (word == "element") {
      std::uint64_t count = 0;
      ls >> element >> count;
      if (element == "vertex") return count;
    }
  }
  throw FileError(path, "PLY header has no vertex element");
}

// PCL's PCD reader trusts its header: on garbage it can crash (PCL 1.13 segfaults on a file without
// FIELDS). Parse and check the header ourselves first, including the size of a binary body.
void CheckPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading");
  std::vector<std::string> fields, sizes, types, counts;
  long long width = -1, height = -1, points = -1;
  std::string data, line;
  auto bad = [&](const std::string& why) { throw FileError(path, "not a valid PCD file: " + why); };
  int lines = 0;
  while (std::getline(in, line)) {
    if (++lines > 1000) bad("no DATA line in the first 1000 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key, word;
    ls >> key;
    std::vector<std::string> values;
    while (ls >> word) values.push_back(word);
    auto number = [&](long long* out) {
      if (values.size() != 1) bad("bad " + key + " line '" + line + "'");
      try {
        std::size_t used = 0;
        *out = std::stoll(values[0], &used);
        if (used != values[0].size() || *out < 0) bad("bad " + key + " value '" + values[0] + "'");
      } catch (const std::logic_error&) {
        bad("bad " + key + " value '" + values[0] + "'");
      }
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") fields = values;
    else if (key == "SIZE") sizes = values;
    else if (key == "TYPE") types = values;
    else if (key == "COUNT") counts = values;
    else if (key == "WIDTH") number(&width);
    else if (key == "HEIGHT") number(&height);
    else if (key == "POINTS") number(&points);
    else if (key == "DATA") {
      if (values.size() != 1) bad("bad DATA line '" + line + "'");
      data = values[0];
      break;
    } else {
      bad("unexpected header line '" + line.substr(0, 60) + "'");
    }
  }
  if (data.empty()) bad("no DATA line");
  if (data != "ascii" && data != "binary" && data != "binary_compressed") bad("unknown DATA kind '" + data + "'");
  if (fields.empty()) bad("no FIELDS");
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      (!counts.empty() && counts.size() != fields.size())) {
    bad("FIELDS, SIZE, TYPE and COUNT have different lengths (" + std::to_string(fields.size()) + ", " +
        std::to_string(sizes.size()) + ", " + std::to_string(types.size()) + ", " + std::to_string(counts.size()) + ")");
  }
  long long point_bytes = 0;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const std::string& size = sizes[k];
    const std::string& type = types[k];
    if (!(size == "1" || size == "2" || size == "4" || size == "8")) bad("field " + fields[k] + " has SIZE " + size);
    if (!(type == "F" || type == "I" || type == "U")) bad("field " + fields[k] + " has TYPE " + type);
    if (type == "F" && !(size == "4" || size == "8")) bad("float field " + fields[k] + " has SIZE " + size);
    long long count = 1;
    if (!counts.empty()) {
      try {
        count = std::stoll(counts[k]);
      } catch (const std::logic_error&) {
        count = -1;
      }
      if (count < 1 || count > 1000000) bad("field " + fields[k] + " has COUNT " + counts[k]);
    }
    point_bytes += count * std::stoll(size);
  }
  if (width < 0) bad("no WIDTH");
  if (height < 0) height = 1;
  if (points < 0) points = width * height;
  if (width * height != points) {
    bad("WIDTH x HEIGHT = " + std::to_string(width) + " x " + std::to_string(height) + " but POINTS " +
        std::to_string(points));
  }
  const auto body = static_cast<long long>(in.tellg());
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<long long>(in.tellg());
  if (data == "binary" && file_size - body < points * point_bytes) {
    throw FileError(path, "truncated PCD file: " + std::to_string(points) + " points of " + std::to_string(point_bytes) +
                              " bytes need " + std::to_string(points * point_bytes) + " bytes of data, the file has " +
                              std::to_string(file_size - body));
  }
  if (data == "binary_compressed") {
    std::uint32_t sizes_header[2] = {0, 0};
    in.clear();
    in.seekg(body);
    in.read(reinterpret_cast<char*>(sizes_header), sizeof sizes_header);
    if (!in || file_size - body - 8 < static_cast<long long>(sizes_header[0]) ||
        static_cast<long long>(sizes_header[1]) != points * point_bytes) {
      throw FileError(path, "truncated or corrupt compressed PCD body (compressed " + std::to_string(sizes_header[0]) +
                                " bytes, uncompressed " + std::to_string(sizes_header[1]) + ", file has " +
                                std::to_string(file_size - body) + " after the header)");
    }
  }
}

PointCloud LoadPcd(const std::string& path) {
  CheckPcdHeader(path);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  int rc;
  {
    QuietPcl quiet;
    pcl::PCLPointCloud2 header;
    int data_type = 0;
    unsigned int data_idx = 0;
    rc = reader.readHeader(path, header, origin, orientation, version, data_type, data_idx);
    if (rc < 0) throw FileError(path, "corrupt PCD header (PCL's reader returned " + std::to_string(rc) + ")");
    rc = reader.read(path, blob, origin, orientation, version);
    if (rc < 0) throw FileError(path, "corrupt or truncated PCD file (PCL's reader returned " + std::to_string(rc) + ")");
    if (static_cast<std::uint64_t>(blob.width) * blob.height !=
        static_cast<std::uint64_t>(header.width) * header.height) {
      throw FileError(path, "truncated PCD file: the header declares " + std::to_string(header.width * header.height) +
                                " points, the body has " + std::to_string(blob.width * blob.height));
    }
  }
  return FromBlob(path, blob);
}

PointCloud LoadPly(const std::string& path) {
  const std::uint64_t declared = PlyDeclaredVertices(path);
  pcl::PCLPointCloud2 blob;
  int rc;
  {
    QuietPcl quiet;
    pcl::PLYReader reader;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    rc = reader.read(path, blob, origin, orientation, version);
  }
  if (rc < 0) throw FileError(path, "corrupt or truncated PLY file (PCL's reader returned " + std::to_string(rc) + ")");
  const std::uint64_t got = static_cast<std::uint64_t>(blob.width) * blob.height;
  if (got != declared || blob.data.size() < got * blob.point_step) {
    throw FileError(path, "truncated PLY file: the header declares " + std::to_string(declared) + " vertices, read " +
                              std::to_string(got) + " with " + std::to_string(blob.data.size()) + " bytes");
  }
  return FromBlob(path, blob);
}

// ---------------------------------------------------------------------------------------------------------
// XYZ: "x y z" or "x y z nx ny nz" per line (whitespace or commas), '#' starts a comment.

PointCloud LoadXyz(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(path, "read error");
  PointCloud cloud;
  int columns = -1;
  int line_no = 0;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    ++line_no;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!eol) eol = end;
    const char* stop = static_cast<const char*>(std::memchr(p, '#', static_cast<std::size_t>(eol - p)));
    if (!stop) stop = eol;
    double v[6];
    int k = 0;
    const char* q = p;
    while (true) {
      while (q < stop && (*q == ' ' || *q == '\t' || *q == '\r' || *q == ',')) ++q;
      if (q >= stop) break;
      if (k == 6) throw FileError(path, "line " + std::to_string(line_no) + ": more than 6 values");
      if (*q == '+') ++q;  // from_chars does not take a leading '+'
      const auto [next, ec] = std::from_chars(q, stop, v[k]);
      if (ec != std::errc() && ec != std::errc::result_out_of_range) {
        throw FileError(path, "line " + std::to_string(line_no) + ": not a number: '" +
                                  std::string(q, static_cast<std::size_t>(std::min<std::ptrdiff_t>(stop - q, 40))) + "'");
      }
      if (ec == std::errc::result_out_of_range) v[k] = std::strtod(std::string(q, next).c_str(), nullptr);
      q = next;
      if (q < stop && !(*q == ' ' || *q == '\t' || *q == '\r' || *q == ',')) {
        throw FileError(path, "line " + std::to_string(line_no) + ": malformed number near '" +
                                  std::string(q, static_cast<std::size_t>(std::min<std::ptrdiff_t>(stop - q, 40))) + "'");
      }
      ++k;
    }
    p = eol + 1;
    if (k == 0) continue;
    if (k != 3 && k != 6) {
      throw FileError(path, "line " + std::to_string(line_no) + ": expected 3 (x y z) or 6 (x y z nx ny nz) values, got " +
                                std::to_string(k));
    }
    if (columns < 0) columns = k;
    if (k != columns) {
      throw FileError(path, "line " + std::to_string(line_no) + ": " + std::to_string(k) + " values where earlier lines had " +
                                std::to_string(columns));
    }
    cloud.points.emplace_back(v[0], v[1], v[2]);
    if (k == 6) cloud.normals.emplace_back(v[3], v[4], v[5]);
  }
  return cloud;
}

void AppendDouble(std::string* out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip representation
  (void)ec;
  out->append(buf, end);
}

std::string EncodeXyz(const PointCloud& cloud) {
  std::string text = cloud.has_normals() ? "# x y z nx ny nz\n" : "# x y z\n";
  text.reserve(static_cast<std::size_t>(cloud.size()) * (cloud.has_normals() ? 120 : 60));
  for (int i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) text.push_back(' ');
      AppendDouble(&text, cloud.points[i][k]);
    }
    if (cloud.has_normals()) {
      for (int k = 0; k < 3; ++k) {
        text.push_back(' ');
        AppendDouble(&text, cloud.normals[i][k]);
      }
    }
    text.push_back('\n');
  }
  return text;
}

}  // namespace

int HandleNonFinite(PointCloud* cloud, NonFinitePolicy policy) {
  DISHLOAD_THROW_UNLESS(cloud != nullptr, "HandleNonFinite: cloud is null");
  DISHLOAD_THROW_UNLESS(cloud->normals.empty() || cloud->normals.size() == cloud->points.size(),
                        "HandleNonFinite: the cloud has " << cloud->normals.size() << " normals for "
                                                          << cloud->points.size() << " points");
  const int n = cloud->size();
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (!IsGoodPoint(*cloud, i)) {
      if (policy == NonFinitePolicy::kReject) {
        std::ostringstream os;
        os << "point " << i << " of " << n << " is not finite (or has a non-finite or zero normal): p = "
           << cloud->points[i].transpose();
        if (cloud->has_normals()) os << ", n = " << cloud->normals[i].transpose();
        os << " (NonFinitePolicy::kReject)";
        throw InvalidInput(os.str());
      }
      continue;
    }
    if (kept != i) {
      cloud->points[kept] = cloud->points[i];
      if (cloud->has_normals()) cloud->normals[kept] = cloud->normals[i];
    }
    ++kept;
  }
  const int dropped = n - kept;
  if (dropped > 0) {
    const bool normals = cloud->has_normals();
    cloud->points.resize(kept);
    if (normals) cloud->normals.resize(kept);
    Warn("dropped " + std::to_string(dropped) + " of " + std::to_string(n) + " points with non-finite coordinates" +
         (normals ? " or normals" : ""));
  }
  return dropped;
}

PointCloud LoadPointCloud(const std::string& path, const CloudLoadOptions& options) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw FileError(path, "no such file");
  if (fs::is_directory(status)) throw FileError(path, "is a directory, not a point-cloud file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw FileError(path, "cannot open for reading (permissions?)");
    if (probe.peek() == std::ifstream::traits_type::eof()) throw FileError(path, "the file is empty (0 bytes)");
  }
  const std::string ext = Extension(path);
  PointCloud cloud;
  if (ext == ".pcd") {
    cloud = LoadPcd(path);
  } else if (ext == ".ply") {
    cloud = LoadPly(path);
  } else if (ext == ".xyz" || ext == ".txt") {
    cloud = LoadXyz(path);
  } else {
    throw FileError(path, "unknown point-cloud extension '" + ext + "' (expected .pcd, .ply or .xyz)");
  }
  const int n = cloud.size();
  try {
    HandleNonFinite(&cloud, options.non_finite);
  } catch (const InvalidInput& e) {
    throw FileError(path, e.what());
  }
  if (cloud.has_normals()) {
    for (Eigen::Vector3d& normal : cloud.normals) normal.normalize();  // float32 files store them to ~1e-7
  }
  if (cloud.empty() && !options.allow_empty) {
    throw FileError(path, n == 0 ? std::string("the cloud has no points")
                                 : "all " + std::to_string(n) + " points are non-finite; nothing is left");
  }
  return cloud;
}

void SavePointCloud(const std::string& path, const PointCloud& cloud) {
  if (!cloud.normals.empty() && cloud.normals.size() != cloud.points.size()) {
    throw FileError(path, "cannot save: the cloud has " + std::to_string(cloud.normals.size()) + " normals for " +
                              std::to_string(cloud.points.size()) + " points");
  }
  const std::string ext = Extension(path);
  if (ext != ".pcd" && ext != ".ply" && ext != ".xyz" && ext != ".txt") {
    throw FileError(path, "unknown point-cloud extension '" + ext + "' (expected .pcd, .ply or .xyz)");
  }
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw FileError(path, "the directory " + parent.string() + " does not exist");
  }
  if (ext == ".xyz" || ext == ".txt") {
    WriteFileAtomically(path, EncodeXyz(cloud));
    return;
  }
  const pcl::PCLPointCloud2 blob = ToBlob(cloud, ext == ".ply");
  WriteFileAtomically(path, [&](const std::string& tmp) {
    int rc;
    {
      QuietPcl quiet;
      if (ext == ".pcd") {
        pcl::PCDWriter writer;
        rc = writer.writeBinary(tmp, blob);
      } else if (cloud.empty()) {
        // PCL's PLY writer refuses an empty cloud; the header alone is a valid PLY file.
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << "ply\nformat binary_little_endian 1.0\nelement vertex 0\n";
        for (const auto& f : blob.fields) out << "property float " << f.name << "\n";
        out << "end_header\n";
        out.close();
        rc = out ? 0 : -1;
      } else {
        pcl::PLYWriter writer;
        rc = writer.writeBinary(tmp, blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), false);
      }
    }
    if (rc < 0) throw FileError(path, "PCL's writer failed on temporary file " + tmp + " (code " + std::to_string(rc) + ")");
  });
}

std::mutex& internal::QuietPcl::Mutex() {
  static std::mutex m;
  return m;
}

}  // namespace dishload
