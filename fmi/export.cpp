#include "fjr/fmi/export.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fjr/fmi/model_description.hpp"
#include "fjr/fmi/start_values.hpp"
#include "fjr/fmi/zip.hpp"

namespace fs = std::filesystem;

namespace fjr::fmi {

std::string export_problem(const EpisodeSpec& spec) {
  if (spec.hold != Hold::zoh)
    return "hold: affine cannot be exported: an FMU exchanges u at the communication points "
           "(zero-order hold); use hold: zoh";
  if (spec.disturbances != Disturbances{})
    return "disturbances cannot be exported: the plant FMU takes its disturbance torques as the "
           "inputs tau_motor and tau_link";
  return "";
}

EpisodeSpec fmu_spec_of(const EpisodeSpec& spec) {
  EpisodeSpec s = spec;
  s.plant = spec.plant_of(0);
  s.model = spec.model_of(0);
  MemberSpec m;
  m.gains = spec.members.at(0).gains;
  s.members = {m};
  return s;
}

std::string fmu_file_name(const std::string& name, FmuRole role) {
  std::string stem;
  for (unsigned char c : name)
    stem += (std::isalnum(c) != 0 && c < 0x80) || c == '-' || c == '_' ? static_cast<char>(c) : '_';
  if (stem.empty()) stem = "fjr";
  return stem + "_" + to_string(role) + ".fmu";
}

namespace {
std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the FMU library " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::string export_fmu(const ExportRequest& r) {
  DescriptionInput d{r.role, r.fmi_version, r.name, fmu_spec_of(r.spec)};
  const std::string token = description_token(d);
  const std::string platform = r.fmi_version == 3 ? "x86_64-linux" : "linux64";
  const std::vector<ZipEntry> entries{
      {"modelDescription.xml", model_description_xml(d, token), false},
      {"binaries/" + platform + "/" + model_identifier(r.role) + ".so", read_file(r.binary), true},
      {std::string("resources/") + kStartFile, start_values_text(r.role, d.spec, token), false}};
  std::error_code ec;
  fs::create_directories(r.out_dir, ec);
  const std::string path = (fs::path(r.out_dir) / fmu_file_name(r.name, r.role)).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const std::string bytes = zip_bytes(entries);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

}  // namespace fjr::fmi
