#pragma once
// The .fmu container: a zip file. The writer stores its entries uncompressed (method 0, with
// CRC-32 and fixed 1980-01-01 timestamps, so equal inputs give equal bytes); the reader takes
// stored and deflated (method 8, through zlib) entries, as other tools write them.
#include <cstdint>
#include <string>
#include <vector>

namespace fjr::fmi {

struct ZipEntry {
  std::string name;  // path inside the archive, '/'-separated, relative
  std::string data;
  bool executable = false;  // unix mode 0755 instead of 0644
};

std::uint32_t crc32(const std::string& data);
// The whole archive as bytes.
std::string zip_bytes(const std::vector<ZipEntry>& entries);
// The entries of an archive; throws std::runtime_error saying what is wrong (not a zip, an
// unsupported compression method, a CRC mismatch, a name that leaves the folder: absolute or
// with a ".." part).
std::vector<ZipEntry> unzip_bytes(const std::string& bytes);

}  // namespace fjr::fmi
