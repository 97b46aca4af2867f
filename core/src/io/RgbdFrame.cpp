// One RGB-D frame (colour PNG, 16-bit depth PNG, pinhole intrinsics) to an organized cloud.
// PNGs are read with libpng, its errors caught (a refusal, never a crash).

#include "peduncle/core/io/RgbdFrame.h"

#include <png.h>
#include <zlib.h>

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <new>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/FileBytes.h"
#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::core {

namespace {

constexpr int kMaxSide = 16384;
constexpr std::size_t kMaxPixels = std::size_t(1) << 26;  // 64 megapixels
constexpr std::uintmax_t kMaxIntrinsicsBytes = 1u << 20;

/// Pixels of a PNG in top-to-bottom rows.
struct Png {
  int width = 0, height = 0, components = 0;
  bool sixteenBit = false;
  std::vector<uint16_t> values;  ///< width * height * components
  uint16_t at(int u, int v, int c) const {
    return values[(std::size_t(v) * std::size_t(width) + std::size_t(u)) * std::size_t(components) +
                  std::size_t(c)];
  }
};

uint32_t bigEndian32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

/// Checks a whole PNG before libpng decodes it, for messages that say what is wrong (VTK's reader,
/// used before, crashed on a truncated or damaged file
/// (libpng's error has nowhere to return to). Signature, every chunk's length and CRC, an IHDR
/// libpng accepts, IEND, and an image stream that inflates to exactly the rows IHDR declares,
/// each with a valid filter byte. Returns an empty string or the reason.
std::string checkPng(const std::string& bytes, const char* what, ErrorKind& kind) {
  kind = ErrorKind::Format;
  const std::string png = std::string("the ") + what + " PNG ";
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  if (size < 8 || std::memcmp(data, signature, 8) != 0)
    return std::string("not a PNG image (the ") + what + " image must be a PNG)";
  std::size_t pos = 8;
  uint32_t width = 0, height = 0;
  int depth = 0, colourType = -1;
  bool sawEnd = false;
  std::string stream;
  for (int chunk = 0; !sawEnd; ++chunk) {
    if (size - pos < 12)
      return png + "is truncated (it ends before its IEND chunk)";
    const uint32_t length = bigEndian32(data + pos);
    if (length > 0x7fffffffu || length > size - pos - 12)
      return png + "is truncated or damaged (a chunk runs past the end of the file)";
    const unsigned char* type = data + pos + 4;
    const unsigned char* body = data + pos + 8;
    const uint32_t crc = bigEndian32(body + length);
    if (uint32_t(crc32(crc32(0L, Z_NULL, 0), type, length + 4)) != crc)
      return png + "is damaged (a chunk's checksum does not match)";
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (chunk == 0 && name != "IHDR")
      return png + "is damaged (it does not start with IHDR)";
    if (name == "IHDR") {
      if (length != 13 || chunk != 0)
        return png + "has a damaged IHDR";
      width = bigEndian32(body);
      height = bigEndian32(body + 4);
      depth = body[8];
      colourType = body[9];
      if (body[10] != 0 || body[11] != 0)
        return png + "has an unknown compression or filter method";
      if (body[12] != 0) {
        kind = ErrorKind::Unsupported;
        return png + "is interlaced; save it without interlacing";
      }
      const bool depthOk =
          colourType == 0   ? (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16)
          : colourType == 3 ? (depth == 1 || depth == 2 || depth == 4 || depth == 8)
          : (colourType == 2 || colourType == 4 || colourType == 6) ? (depth == 8 || depth == 16)
                                                                    : false;
      if (!depthOk)
        return png + "has an invalid bit depth or colour type";
      if (width == 0 || height == 0)
        return png + "has no pixels";
      if (width > uint32_t(kMaxSide) || height > uint32_t(kMaxSide) ||
          std::size_t(width) * std::size_t(height) > kMaxPixels) {
        kind = ErrorKind::Unsupported;
        return png + "is " + std::to_string(width) + "x" + std::to_string(height) +
               " pixels, more than the " + std::to_string(kMaxSide) +
               " per side and 64 megapixels a frame may have";
      }
    } else if (name == "IDAT") {
      stream.append(reinterpret_cast<const char*>(body), length);
    } else if (name == "IEND") {
      sawEnd = true;
    }
    pos += std::size_t(length) + 12;
  }
  const int channels = colourType == 2 ? 3 : colourType == 4 ? 2 : colourType == 6 ? 4 : 1;
  const std::size_t rowBytes = (std::size_t(width) * channels * depth + 7) / 8 + 1;
  std::vector<unsigned char> rows(rowBytes * height);
  z_stream z{};
  if (inflateInit(&z) != Z_OK)
    return png + "cannot be decompressed";
  z.next_in = reinterpret_cast<Bytef*>(stream.data());
  z.avail_in = static_cast<uInt>(stream.size());
  z.next_out = rows.data();
  z.avail_out = static_cast<uInt>(rows.size());
  const int status = inflate(&z, Z_FINISH);
  const std::size_t produced = z.total_out;
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != rows.size())
    return png + "is damaged or truncated (its image data does not hold the rows it declares)";
  for (std::size_t r = 0; r < height; ++r)
    if (rows[r * rowBytes] > 4)
      return png + "is damaged (a row has an unknown filter)";
  return {};
}

/// What libpng's callbacks share with decodePng: the bytes and, on an error, its message.
struct PngSource {
  const unsigned char* data = nullptr;
  std::size_t size = 0, pos = 0;
  char message[160] = {};
  std::jmp_buf jump;
};

extern "C" void pngError(png_structp png, png_const_charp message) {
  auto* source = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(source->message, sizeof(source->message), "%s", message ? message : "");
  std::longjmp(source->jump, 1);
}
extern "C" void pngWarning(png_structp, png_const_charp) {}
extern "C" void pngRead(png_structp png, png_bytep out, png_size_t count) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  if (count > source->size - source->pos)
    png_error(png, "the file ends inside a chunk");
  std::memcpy(out, source->data + source->pos, count);
  source->pos += count;
}

/// Decodes a PNG that checkPng passed into 8- or 16-bit values, top row first. An image gets
/// the transforms VTK's PNG reader applied (a palette to RGB, grey under 8 bits scaled to 8
/// bits, transparency to an alpha channel); a label mask (`ids`) keeps its values: a palette
/// index or a grey value under 8 bits is the class id, unscaled. libpng reports an error by a long
/// jump back here, so this function holds no object with a destructor between setjmp and libpng's
/// calls (only the two buffers, which live in the caller); VTK's reader crashed on the same errors.
/// `source` lives in the caller too: what the callbacks write into it before a long jump is
/// read after it. Returns an empty string or libpng's message.
std::string decodePng(PngSource& source, bool ids, int& width, int& height, int& channels,
                      int& depth, std::vector<unsigned char>& pixels,
                      std::vector<png_bytep>& rows) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &source, pngError, pngWarning);
  if (!png)
    return "libpng could not start";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "libpng could not start";
  }
  if (setjmp(source.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return source.message[0] ? source.message : "libpng refused it";
  }
  png_set_read_fn(png, &source, pngRead);
  png_set_user_limits(png, kMaxSide, kMaxSide);
  png_read_info(png, info);
  const int colourType = png_get_color_type(png, info);
  const int bits = png_get_bit_depth(png, info);
  if (ids) {
    if (bits < 8)
      png_set_packing(png);  // one byte per value, not scaled
  } else {
    if (colourType == PNG_COLOR_TYPE_PALETTE)
      png_set_palette_to_rgb(png);
    if (colourType == PNG_COLOR_TYPE_GRAY && bits < 8)
      png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS))
      png_set_tRNS_to_alpha(png);
  }
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  if (bits > 8)
    png_set_swap(png);  // PNG's 16-bit values are big-endian
#endif
  png_read_update_info(png, info);
  width = static_cast<int>(png_get_image_width(png, info));
  height = static_cast<int>(png_get_image_height(png, info));
  channels = png_get_channels(png, info);
  depth = png_get_bit_depth(png, info);
  const std::size_t rowBytes = png_get_rowbytes(png, info);
  if ((depth != 8 && depth != 16) ||
      rowBytes != std::size_t(width) * std::size_t(channels) * std::size_t(depth / 8)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "an unsupported pixel layout";
  }
  try {
    pixels.resize(rowBytes * static_cast<std::size_t>(height));
    rows.resize(static_cast<std::size_t>(height));
  } catch (const std::bad_alloc&) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "too large for the memory there is";
  }
  for (std::size_t r = 0; r < rows.size(); ++r)
    rows[r] = pixels.data() + r * rowBytes;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return {};
}

/// A colour or depth image (`ids` false) or a label mask of class ids (true).
Result<Png> readPng(const std::string& path, const char* what, bool ids = false) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    return Error{path, "no such file", ErrorKind::Io};
  if (!fs::is_regular_file(path, ec))
    return Error{path, std::string("is not a regular file, not a ") + what + " image",
                 ErrorKind::Io};
  const auto bytes = fs::file_size(path, ec);
  if (!ec && bytes > (std::uintmax_t(1) << 30))
    return Error{path, std::string("the ") + what + " image is larger than 1 GB",
                 ErrorKind::Unsupported};
  ErrorKind kind = ErrorKind::Format;
  const std::string file = detail::readFileBytes(path);
  if (auto reason = checkPng(file, what, kind); !reason.empty())
    return Error{path, reason, kind};
  int width = 0, height = 0, channels = 0, depth = 0;
  std::vector<unsigned char> pixels;
  std::vector<png_bytep> rows;
  PngSource source;
  source.data = reinterpret_cast<const unsigned char*>(file.data());
  source.size = file.size();
  if (auto reason = decodePng(source, ids, width, height, channels, depth, pixels, rows);
      !reason.empty())
    return Error{path, std::string("the ") + what + " PNG is damaged: " + reason,
                 ErrorKind::Format};
  if (channels < 1 || channels > 4 || (depth != 8 && depth != 16))
    return Error{path, std::string("the ") + what + " PNG has an unsupported channel layout",
                 ErrorKind::Unsupported};
  Png png;
  png.width = width;
  png.height = height;
  png.components = channels;
  png.sixteenBit = depth == 16;
  const std::size_t values = std::size_t(width) * std::size_t(height) * std::size_t(channels);
  png.values.resize(values);
  if (png.sixteenBit)
    std::memcpy(png.values.data(), pixels.data(), values * sizeof(uint16_t));
  else
    for (std::size_t i = 0; i < values; ++i)
      png.values[i] = pixels[i];
  return png;
}

std::string sizeOf(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

Result<PinholeIntrinsics> readIntrinsics(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    return Error{path, "no such file", ErrorKind::Io};
  if (!fs::is_regular_file(path, ec))
    return Error{path, "is not a regular file, not intrinsics", ErrorKind::Io};
  const auto bytes = fs::file_size(path, ec);
  if (!ec && bytes > kMaxIntrinsicsBytes)
    return Error{path, "the intrinsics file is larger than 1 MB; not pinhole intrinsics",
                 ErrorKind::Format};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(detail::readFileBytes(path));
  } catch (const std::exception& e) {
    return Error{path, std::string("the intrinsics are not valid JSON (") + e.what() + ")",
                 ErrorKind::Format};
  }
  if (!j.is_object())
    return Error{path, "the intrinsics must be a JSON object with fx fy cx cy width height",
                 ErrorKind::Format};
  PinholeIntrinsics k;
  auto number = [&](const char* key, double& out) -> std::string {
    if (!j.contains(key))
      return std::string("missing key '") + key + "' (intrinsics need fx fy cx cy width height)";
    if (!j[key].is_number() || !std::isfinite(j[key].get<double>()))
      return std::string("'") + key + "' is not a finite number";
    out = j[key].get<double>();
    return {};
  };
  double w = 0, h = 0;
  for (auto [key, out] : {std::pair<const char*, double*>{"width", &w}, {"height", &h}})
    if (auto reason = number(key, *out); !reason.empty())
      return Error{path, reason, ErrorKind::Format};
  if (j.contains("intrinsic_matrix")) {  // Open3D's PinholeCameraIntrinsic, column-major
    const auto& m = j["intrinsic_matrix"];
    if (!m.is_array() || m.size() != 9)
      return Error{path, "'intrinsic_matrix' must hold 9 numbers", ErrorKind::Format};
    for (const auto& v : m)
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        return Error{path, "'intrinsic_matrix' holds a value that is not a finite number",
                     ErrorKind::Format};
    k.fx = m[0].get<double>();
    k.fy = m[4].get<double>();
    k.cx = m[6].get<double>();
    k.cy = m[7].get<double>();
  } else {
    for (auto [key, out] : {std::pair<const char*, double*>{"fx", &k.fx},
                            {"fy", &k.fy},
                            {"cx", &k.cx},
                            {"cy", &k.cy}})
      if (auto reason = number(key, *out); !reason.empty())
        return Error{path, reason, ErrorKind::Format};
  }
  if (!(w >= 1 && w <= kMaxSide && h >= 1 && h <= kMaxSide) || w != std::floor(w) ||
      h != std::floor(h))
    return Error{
        path,
        "width and height must be whole numbers of pixels from 1 to " + std::to_string(kMaxSide),
        ErrorKind::Invalid};
  k.width = static_cast<int>(w);
  k.height = static_cast<int>(h);
  if (!(k.fx > 0 && k.fy > 0))
    return Error{path, "fx and fy must be positive focal lengths in pixels", ErrorKind::Invalid};
  return k;
}

Result<RgbdFrame> readRgbdFrame(const std::string& colourPng, const std::string& depthPng,
                                const PinholeIntrinsics& k, const RgbdOptions& options) {
  if (!(options.depthScale > 0 && std::isfinite(options.depthScale) && options.depthScale <= 1))
    return Error{depthPng,
                 "depth scale " + std::to_string(options.depthScale) +
                     " is not metres per depth unit above 0 and at most 1",
                 ErrorKind::Invalid};
  auto colour = readPng(colourPng, "colour");
  if (!colour.ok())
    return colour.error();
  auto depth = readPng(depthPng, "depth");
  if (!depth.ok())
    return depth.error();
  const Png& c = colour.value();
  const Png& d = depth.value();
  if (c.sixteenBit)
    return Error{colourPng, "the colour PNG is 16-bit; expected 8 bits per channel",
                 ErrorKind::Unsupported};
  if (!d.sixteenBit)
    return Error{depthPng,
                 "the depth PNG is 8-bit; a depth image holds 16-bit distances (for example "
                 "millimetres)",
                 ErrorKind::Format};
  if (d.components != 1)
    return Error{
        depthPng,
        "the depth PNG has " + std::to_string(d.components) + " channels; a depth image has one",
        ErrorKind::Format};
  if (c.width != d.width || c.height != d.height)
    return Error{depthPng,
                 "the depth image is " + sizeOf(d.width, d.height) + " but the colour image is " +
                     sizeOf(c.width, c.height) +
                     " (registered depth is assumed: both on the colour camera's pixel grid)",
                 ErrorKind::Invalid};
  if (k.width != d.width || k.height != d.height)
    return Error{depthPng,
                 "the images are " + sizeOf(d.width, d.height) + " but the intrinsics are for " +
                     sizeOf(k.width, k.height),
                 ErrorKind::Invalid};
  Result<Png> mask = Error{};
  if (!options.labelsPath.empty()) {
    mask = readPng(options.labelsPath, "label mask", true);
    if (!mask.ok())
      return mask.error();
    const Png& m = mask.value();
    if (m.components != 1)
      return Error{options.labelsPath,
                   "the label mask has " + std::to_string(m.components) +
                       " channels; a mask holds one class id per pixel",
                   ErrorKind::Format};
    if (m.width != d.width || m.height != d.height)
      return Error{options.labelsPath,
                   "the label mask is " + sizeOf(m.width, m.height) + " but the images are " +
                       sizeOf(d.width, d.height),
                   ErrorKind::Invalid};
  }

  RgbdFrame f;
  f.width = d.width;
  f.height = d.height;
  const std::size_t n = std::size_t(f.width) * std::size_t(f.height);
  f.positions.resize(n);
  f.colours.resize(n);
  f.labels.assign(n, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const std::size_t i = std::size_t(v) * std::size_t(f.width) + std::size_t(u);
      const uint16_t raw = d.at(u, v, 0);
      if (raw == 0) {
        f.positions[i] = Eigen::Vector3f(nan, nan, nan);
        ++f.missing;
      } else {
        const double z = double(raw) * options.depthScale;
        f.positions[i] =
            Eigen::Vector3f(static_cast<float>((u - k.cx) * z / k.fx),
                            static_cast<float>((v - k.cy) * z / k.fy), static_cast<float>(z));
      }
      if (c.components >= 3)
        f.colours[i] = {static_cast<uint8_t>(c.at(u, v, 0)), static_cast<uint8_t>(c.at(u, v, 1)),
                        static_cast<uint8_t>(c.at(u, v, 2))};
      else {
        const auto g = static_cast<uint8_t>(c.at(u, v, 0));
        f.colours[i] = {g, g, g};
      }
      if (mask.ok())
        f.labels[i] = mask.value().at(u, v, 0);
    }
  return f;
}

LabeledCloud RgbdFrame::toCloud() const {
  LabeledCloud cloud;
  cloud.reserve(positions.size() - missing);
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (positions[i].allFinite())
      cloud.addPoint(positions[i], colours[i], labels[i]);
  SensorPose pose;
  pose.present = true;
  cloud.setSensorPose(pose);
  return cloud;
}

Status writeRgbdFramePcd(const std::string& path, const RgbdFrame& f) {
  return writeFileAtomically(path, [&](std::ostream& out) -> std::string {
    out << "# .PCD v0.7 - Point Cloud Data file format\n"
        << "# an RGB-D frame in its camera's frame (x right, y down, z forward, metres), "
           "written by Peduncle Studio\n"
        << "VERSION 0.7\nFIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F U U\n"
        << "COUNT 1 1 1 1 1\nWIDTH " << f.width << "\nHEIGHT " << f.height
        << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << std::size_t(f.width) * std::size_t(f.height)
        << "\nDATA binary\n";
    std::vector<char> record(20);
    for (std::size_t i = 0; i < f.positions.size(); ++i) {
      const auto& p = f.positions[i];
      const uint32_t rgb = (uint32_t(f.colours[i][0]) << 16) | (uint32_t(f.colours[i][1]) << 8) |
                           uint32_t(f.colours[i][2]);
      std::memcpy(record.data(), p.data(), 12);
      std::memcpy(record.data() + 12, &rgb, 4);
      std::memcpy(record.data() + 16, &f.labels[i], 4);
      out.write(record.data(), static_cast<std::streamsize>(record.size()));
    }
    return out ? std::string() : std::string("write failed");
  });
}

}  // namespace peduncle::core
