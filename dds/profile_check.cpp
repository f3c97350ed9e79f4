// Checking a Fast DDS XML profile before anything starts (profile_check.hpp).
#include "fjr/dds/profile_check.hpp"

#include <tinyxml2.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

#include "fjr/core/text.hpp"

namespace fjr {

namespace dds = eprosima::fastdds::dds;

namespace {

// A profile is a few kilobytes; anything this large is not one.
constexpr std::size_t kMaxProfileBytes = 16 << 20;

// Collects what Fast DDS logs while it loads the file (its parser says why it refuses one only
// in its log, which is written by another thread, and not before the process would have ended).
class Collect : public dds::LogConsumer {
 public:
  explicit Collect(std::shared_ptr<std::vector<std::string>> to) : to_(std::move(to)) {}
  void Consume(const dds::Log::Entry& e) override {
    if (e.kind == dds::Log::Kind::Error) to_->push_back(e.message);
  }

 private:
  std::shared_ptr<std::vector<std::string>> to_;
};

std::string one_line_text(const std::string& s) {
  return safe_text(s, 300);
}

}  // namespace

std::string profile_problem(const std::string& profile) {
  namespace fs = std::filesystem;
  const auto hash = profile.rfind('#');
  const std::string file = profile.substr(0, hash);
  const std::string name = hash == std::string::npos ? std::string() : profile.substr(hash + 1);
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return "no such file";
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::string("cannot read it: ") + std::strerror(errno);
  const auto size = fs::file_size(file, ec);
  if (!ec && size > kMaxProfileBytes)
    return "not a profile: " + std::to_string(size) + " bytes (a profile has a few kilobytes)";
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) return "cannot read it: read error";
  const std::string text = buf.str();
  if (text.empty()) return "the file is empty";
  // A text file: no NUL or other control bytes besides tab, newline and carriage return.
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    if ((u < 0x20 && u != '\t' && u != '\n' && u != '\r') || u == 0x7f) {
      char m[96];
      std::snprintf(m, sizeof m, "not a text file: byte 0x%02x at byte %zu", u, i);
      return m;
    }
  }
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    return "not XML: " + one_line_text(doc.ErrorStr());
  const tinyxml2::XMLElement* root = doc.RootElement();
  const std::string root_name = root && root->Name() ? root->Name() : "";
  if (root_name != "dds" && root_name != "profiles")
    return "not a Fast DDS profile file: its root element is <" + one_line_text(root_name) +
           ">, not <dds> or <profiles>";

  // Fast DDS's own parser. One check at a time: the log's consumers are process-wide.
  static std::mutex mu;
  std::lock_guard<std::mutex> g(mu);
  auto* f = dds::DomainParticipantFactory::get_instance();
  auto errors = std::make_shared<std::vector<std::string>>();
  dds::Log::Flush();
  dds::Log::ClearConsumers();
  dds::Log::RegisterConsumer(std::make_unique<Collect>(errors));
  const bool loaded = f->load_XML_profiles_file(file) == ReturnCode_t::RETCODE_OK;
  dds::DomainParticipantQos q;
  const bool named = !loaded || name.empty() ||
                     f->get_participant_qos_from_profile(name, q) == ReturnCode_t::RETCODE_OK;
  dds::Log::Flush();
  dds::Log::Reset();  // the default consumer again
  if (!loaded) {
    std::string why;
    for (const auto& e : *errors) why += (why.empty() ? "" : "; ") + e;
    return "Fast DDS refused it: " +
           (why.empty() ? std::string("its parser gave no reason") : one_line_text(why));
  }
  if (!named) return "no participant profile named '" + one_line_text(name) + "' in it";
  return {};
}

}  // namespace fjr
