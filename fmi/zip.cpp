#include "fjr/fmi/zip.hpp"

#include <zlib.h>

#include <array>
#include <sstream>
#include <stdexcept>

namespace fjr::fmi {

namespace {

constexpr std::uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50;
constexpr std::uint16_t kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01

void put16(std::string& o, std::uint32_t v) {
  o += static_cast<char>(v & 0xff);
  o += static_cast<char>((v >> 8) & 0xff);
}
void put32(std::string& o, std::uint32_t v) {
  put16(o, v & 0xffff);
  put16(o, v >> 16);
}
std::uint32_t get16(const std::string& b, std::size_t p) {
  if (p + 2 > b.size()) throw std::runtime_error("truncated zip file");
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[p])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[p + 1])) << 8;
}
std::uint32_t get32(const std::string& b, std::size_t p) {
  return get16(b, p) | get16(b, p + 2) << 16;
}

const std::array<std::uint32_t, 256>& crc_table() {
  static const std::array<std::uint32_t, 256> t = [] {
    std::array<std::uint32_t, 256> r{};
    for (std::uint32_t n = 0; n < 256; ++n) {  // the reflected polynomial 0xEDB88320
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      r[n] = c;
    }
    return r;
  }();
  return t;
}

// Local and central headers share this run of fields (version needed .. extra length).
void common_fields(std::string& o, const ZipEntry& e, std::uint32_t crc) {
  put16(o, 20);  // version needed: 2.0
  put16(o, 0);   // flags
  put16(o, 0);   // method: stored
  put16(o, 0);   // time 00:00
  put16(o, kDosDate);
  put32(o, crc);
  put32(o, static_cast<std::uint32_t>(e.data.size()));
  put32(o, static_cast<std::uint32_t>(e.data.size()));
  put16(o, static_cast<std::uint32_t>(e.name.size()));
  put16(o, 0);  // extra field length
}

std::string inflate_raw(const std::string& in, std::size_t out_size) {
  std::string out(out_size, '\0');
  z_stream z{};
  if (inflateInit2(&z, -15) != Z_OK) throw std::runtime_error("zlib inflateInit2 failed");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int r = inflate(&z, Z_FINISH);
  inflateEnd(&z);
  if (r != Z_STREAM_END || z.total_out != out_size)
    throw std::runtime_error("a deflated entry does not inflate to its size");
  return out;
}

void check_name(const std::string& name) {
  if (name.empty() || name[0] == '/' || name.find('\\') != std::string::npos)
    throw std::runtime_error("zip entry name '" + name + "' is not a relative path");
  std::istringstream parts(name);
  for (std::string p; std::getline(parts, p, '/');)
    if (p == "..") throw std::runtime_error("zip entry name '" + name + "' leaves its folder");
}

}  // namespace

std::uint32_t crc32(const std::string& data) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : data) c = crc_table()[(c ^ b) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::string zip_bytes(const std::vector<ZipEntry>& entries) {
  std::string out, central;
  for (const ZipEntry& e : entries) {
    const std::uint32_t crc = crc32(e.data), offset = static_cast<std::uint32_t>(out.size());
    put32(out, kLocalSig);
    common_fields(out, e, crc);
    out += e.name;
    out += e.data;
    put32(central, kCentralSig);
    put16(central, 3 << 8 | 20);  // made by: unix, 2.0
    common_fields(central, e, crc);
    put16(central, 0);  // comment length
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, (e.executable ? 0100755u : 0100644u) << 16);
    put32(central, offset);
    central += e.name;
  }
  const std::uint32_t cd_offset = static_cast<std::uint32_t>(out.size());
  out += central;
  put32(out, kEndSig);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint32_t>(entries.size()));
  put16(out, static_cast<std::uint32_t>(entries.size()));
  put32(out, static_cast<std::uint32_t>(central.size()));
  put32(out, cd_offset);
  put16(out, 0);  // comment length
  return out;
}

std::vector<ZipEntry> unzip_bytes(const std::string& b) {
  if (b.size() < 22) throw std::runtime_error("not a zip file (too short)");
  std::size_t end = b.size() - 22;  // the end record, before a comment of up to 64 KiB
  while (get32(b, end) != kEndSig) {
    if (end == 0 || b.size() - end > 22 + 65535) throw std::runtime_error("not a zip file");
    --end;
  }
  const std::uint32_t n = get16(b, end + 10);
  std::size_t p = get32(b, end + 16);
  std::vector<ZipEntry> out;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (get32(b, p) != kCentralSig) throw std::runtime_error("bad zip central directory");
    const std::uint32_t method = get16(b, p + 10), crc = get32(b, p + 16);
    const std::uint32_t csize = get32(b, p + 20), usize = get32(b, p + 24);
    const std::uint32_t nlen = get16(b, p + 28), xlen = get16(b, p + 30), clen = get16(b, p + 32);
    const std::uint32_t local = get32(b, p + 42);
    if (p + 46 + nlen > b.size()) throw std::runtime_error("truncated zip file");
    ZipEntry e;
    e.name = b.substr(p + 46, nlen);
    e.executable = (get32(b, p + 38) >> 16) & 0111;
    p += 46 + nlen + xlen + clen;
    if (!e.name.empty() && e.name.back() == '/') continue;  // a folder
    check_name(e.name);
    if (get32(b, local) != kLocalSig) throw std::runtime_error("bad zip local header");
    const std::size_t data = local + 30 + get16(b, local + 26) + get16(b, local + 28);
    if (data + csize > b.size()) throw std::runtime_error("truncated zip file");
    const std::string raw = b.substr(data, csize);
    if (method == 0)
      e.data = raw;
    else if (method == 8)
      e.data = inflate_raw(raw, usize);
    else
      throw std::runtime_error("zip entry '" + e.name + "' uses compression method " +
                               std::to_string(method) + " (only stored and deflate are read)");
    if (crc32(e.data) != crc)
      throw std::runtime_error("CRC mismatch in zip entry '" + e.name + "'");
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace fjr::fmi
