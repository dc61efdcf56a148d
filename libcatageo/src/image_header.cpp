// SPDX-License-Identifier: GPL-3.0-or-later
#include "image_header.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>

namespace catageo::detail {
namespace {

unsigned byte(const std::string& b, size_t i) { return static_cast<unsigned char>(b[i]); }
unsigned long be16(const std::string& b, size_t i) { return (byte(b, i) << 8) | byte(b, i + 1); }
unsigned long be32(const std::string& b, size_t i) { return (be16(b, i) << 16) | be16(b, i + 2); }
unsigned long le16(const std::string& b, size_t i) { return byte(b, i) | (byte(b, i + 1) << 8); }
unsigned long le32(const std::string& b, size_t i) { return le16(b, i) | (le16(b, i + 2) << 16); }
unsigned long le24(const std::string& b, size_t i) { return le16(b, i) | (static_cast<unsigned long>(byte(b, i + 2)) << 16); }

using Status = HeaderStatus;

Status pngSize(const std::string& b, unsigned long& w, unsigned long& h) {
  if (b.size() < 24) return Status::NeedMore;
  if (b.compare(12, 4, "IHDR") != 0) return Status::Malformed;
  w = be32(b, 16);
  h = be32(b, 20);
  return Status::Size;
}

// The first start-of-frame marker's size, walking the markers as libjpeg
// does: TEM and RSTn stand alone (no length), 0xFF may be repeated as fill.
Status jpegSize(const std::string& b, unsigned long& w, unsigned long& h) {
  size_t i = 2;
  while (true) {
    if (i + 1 >= b.size()) return Status::NeedMore;
    if (byte(b, i) != 0xFF) return Status::Malformed;
    const unsigned m = byte(b, i + 1);
    if (m == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {  // TEM, RST0-7: no length
      i += 2;
      continue;
    }
    if (m == 0x00 || m == 0xD8 || m == 0xD9 || m == 0xDA) return Status::Malformed;  // no frame header first
    if (i + 3 >= b.size()) return Status::NeedMore;
    const unsigned long len = be16(b, i + 2);
    if (len < 2) return Status::Malformed;
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
      if (len < 8) return Status::Malformed;
      if (i + 8 >= b.size()) return Status::NeedMore;
      h = be16(b, i + 5);
      w = be16(b, i + 7);
      return Status::Size;
    }
    i += 2 + len;
  }
}

Status bmpSize(const std::string& b, unsigned long& w, unsigned long& h) {
  if (b.size() < 26) return Status::NeedMore;
  const unsigned long header = le32(b, 14);
  if (header == 12) {  // OS/2 core header: 16-bit sizes
    w = le16(b, 18);
    h = le16(b, 20);
    return Status::Size;
  }
  // Heights are negative for top-down bitmaps.
  const int64_t sw = static_cast<int32_t>(static_cast<uint32_t>(le32(b, 18)));
  const int64_t sh = static_cast<int32_t>(static_cast<uint32_t>(le32(b, 22)));
  w = static_cast<unsigned long>(sw < 0 ? -sw : sw);
  h = static_cast<unsigned long>(sh < 0 ? -sh : sh);
  return Status::Size;
}

// PNM (P1-P6): magic, then width and height as decimal numbers separated by
// whitespace and comments. PAM (P7): WIDTH and HEIGHT lines before ENDHDR.
Status pnmNumber(const std::string& b, size_t& i, unsigned long& v) {
  while (i < b.size()) {
    if (b[i] == '#') {
      while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
    } else if (std::isspace(static_cast<unsigned char>(b[i]))) {
      ++i;
    } else {
      break;
    }
  }
  if (i >= b.size()) return Status::NeedMore;
  if (!std::isdigit(static_cast<unsigned char>(b[i]))) return Status::Malformed;
  v = 0;
  for (int digits = 0; i < b.size() && std::isdigit(static_cast<unsigned char>(b[i])); ++i, ++digits) {
    if (digits >= 12) return Status::Malformed;
    v = v * 10 + static_cast<unsigned long>(b[i] - '0');
  }
  return i < b.size() ? Status::Size : Status::NeedMore;  // the number may go on
}

Status pamSize(const std::string& b, unsigned long& w, unsigned long& h) {
  bool hw = false, hh = false;
  size_t i = 2;
  while (true) {
    while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
    size_t end = i;
    while (end < b.size() && !std::isspace(static_cast<unsigned char>(b[end]))) ++end;
    if (end >= b.size()) return Status::NeedMore;
    const std::string key = b.substr(i, end - i);
    i = end;
    if (key == "ENDHDR") return hw && hh ? Status::Size : Status::Malformed;
    if (key == "WIDTH" || key == "HEIGHT") {
      const Status s = pnmNumber(b, i, key == "WIDTH" ? w : h);
      if (s != Status::Size) return s;
      (key == "WIDTH" ? hw : hh) = true;
    } else {
      while (i < b.size() && b[i] != '\n') ++i;  // another field or a comment
    }
  }
}

Status pnmSize(const std::string& b, unsigned long& w, unsigned long& h) {
  if (b[1] == '7') return pamSize(b, w, h);
  size_t i = 2;
  const Status s = pnmNumber(b, i, w);
  return s == Status::Size ? pnmNumber(b, i, h) : s;
}

// Classic TIFF: the first directory's ImageWidth (256) and ImageLength
// (257), each given exactly once (libtiff keeps the first of duplicates).
Status tiffSize(const std::string& b, unsigned long& w, unsigned long& h) {
  if (b.size() < 8) return Status::NeedMore;
  const bool le = b[0] == 'I';
  auto u16 = [&](size_t i) { return le ? le16(b, i) : be16(b, i); };
  auto u32 = [&](size_t i) { return le ? le32(b, i) : be32(b, i); };
  const unsigned long ifd = u32(4);
  if (ifd < 8) return Status::Malformed;
  if (ifd + 2 > b.size()) return Status::NeedMore;
  const unsigned long n = u16(ifd);
  if (ifd + 2 + 12 * n > b.size()) return Status::NeedMore;
  bool hw = false, hh = false;
  for (unsigned long k = 0; k < n; ++k) {
    const size_t e = ifd + 2 + 12 * k;
    const unsigned long tag = u16(e), type = u16(e + 2), count = u32(e + 4);
    if (tag != 256 && tag != 257) continue;
    bool& seen = tag == 256 ? hw : hh;
    if (seen || count != 1) return Status::Malformed;
    unsigned long v;
    if (type == 3) v = u16(e + 8);       // SHORT
    else if (type == 4) v = u32(e + 8);  // LONG
    else return Status::Malformed;
    (tag == 256 ? w : h) = v;
    seen = true;
  }
  return hw && hh ? Status::Size : Status::Malformed;
}

Status webpSize(const std::string& b, unsigned long& w, unsigned long& h) {
  if (b.size() < 30) return Status::NeedMore;
  if (b.compare(12, 4, "VP8 ") == 0) {  // lossy: a key frame's start code, then 14-bit sizes
    if (byte(b, 23) != 0x9D || byte(b, 24) != 0x01 || byte(b, 25) != 0x2A) return Status::Malformed;
    w = le16(b, 26) & 0x3FFF;
    h = le16(b, 28) & 0x3FFF;
    return Status::Size;
  }
  if (b.compare(12, 4, "VP8L") == 0) {  // lossless: signature, then 14 bits each, minus one
    if (byte(b, 20) != 0x2F) return Status::Malformed;
    const unsigned long bits = le32(b, 21);
    w = (bits & 0x3FFF) + 1;
    h = ((bits >> 14) & 0x3FFF) + 1;
    return Status::Size;
  }
  if (b.compare(12, 4, "VP8X") == 0) {  // extended: 24-bit canvas sizes, minus one
    w = le24(b, 24) + 1;
    h = le24(b, 27) + 1;
    return Status::Size;
  }
  return Status::Malformed;
}

}  // namespace

ImageFormat sniffFormat(const std::string& b) {
  if (b.size() >= 8 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) return ImageFormat::Png;
  if (b.size() >= 3 && byte(b, 0) == 0xFF && byte(b, 1) == 0xD8 && byte(b, 2) == 0xFF) return ImageFormat::Jpeg;
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return ImageFormat::Bmp;
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '7' &&
      std::isspace(static_cast<unsigned char>(b[2])))
    return ImageFormat::Pnm;
  if (b.size() >= 4 && (b.compare(0, 4, std::string("II*\0", 4)) == 0 || b.compare(0, 4, std::string("MM\0*", 4)) == 0))
    return ImageFormat::Tiff;
  if (b.size() >= 12 && b.compare(0, 4, "RIFF") == 0 && b.compare(8, 4, "WEBP") == 0) return ImageFormat::WebP;
  return ImageFormat::Unknown;
}

const char* formatName(ImageFormat f) {
  switch (f) {
    case ImageFormat::Png: return "PNG";
    case ImageFormat::Jpeg: return "JPEG";
    case ImageFormat::Bmp: return "BMP";
    case ImageFormat::Pnm: return "PNM";
    case ImageFormat::Tiff: return "TIFF";
    case ImageFormat::WebP: return "WebP";
    case ImageFormat::Unknown: break;
  }
  return "unknown";
}

HeaderStatus declaredSize(const std::string& b, ImageFormat f, unsigned long& w, unsigned long& h) {
  switch (f) {
    case ImageFormat::Png: return pngSize(b, w, h);
    case ImageFormat::Jpeg: return jpegSize(b, w, h);
    case ImageFormat::Bmp: return bmpSize(b, w, h);
    case ImageFormat::Pnm: return pnmSize(b, w, h);
    case ImageFormat::Tiff: return tiffSize(b, w, h);
    case ImageFormat::WebP: return webpSize(b, w, h);
    case ImageFormat::Unknown: break;
  }
  return HeaderStatus::Malformed;
}

size_t headerSearchBytes(ImageFormat f, size_t max_bytes) {
  return f == ImageFormat::Tiff ? max_bytes : std::min<size_t>(max_bytes, size_t{16} << 20);
}

}  // namespace catageo::detail
