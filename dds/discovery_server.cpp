// `fjr discovery-server`: a Fast DDS Discovery Server (a SERVER participant) of our own, so that
// no wrapper process is involved: the pid printed is the one that serves, and SIGINT/SIGTERM
// stop it cleanly (participant deleted). (`fastdds discovery` from fastdds-tools is a Python
// wrapper around fast-discovery-server; killing the wrapper leaves the real server running.)
#include <unistd.h>

#include <chrono>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <mutex>
#include <ostream>
#include <thread>

#include "fjr/core/exit_codes.hpp"
#include "fjr/core/text.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/dds/shm_cleanup.hpp"

namespace fjr {

namespace {

class ClientLog : public dds::DomainParticipantListener {
 public:
  explicit ClientLog(std::ostream& log) : log_(log) {}
  void on_participant_discovery(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using I = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const char* what = nullptr;
    switch (info.status) {
      case I::DISCOVERED_PARTICIPANT:
        what = "client joined";
        ++clients_;
        break;
      case I::REMOVED_PARTICIPANT:
        what = "client left";
        --clients_;
        break;
      case I::DROPPED_PARTICIPANT:
        what = "client lost (lease expired)";
        --clients_;
        break;
      default:
        return;
    }
    std::lock_guard<std::mutex> g(mu_);
    log_ << "fjr discovery-server: " << what << ": "
         << safe_text(info.info.m_participantName.to_string()) << " (" << clients_ << " now)\n"
         << std::flush;
  }

 private:
  std::ostream& log_;
  std::mutex mu_;
  int clients_ = 0;
};

}  // namespace

int run_discovery_server(const DiscoveryServerOptions& opt, std::ostream& log) {
  dds::DomainParticipantQos q;
  try {
    q = discovery_server_qos(opt);
  } catch (const DdsError& e) {
    log << "fjr: command line: " << e.what() << "\n";
    return exit_code::usage;
  }
  install_stop_handlers();
  clean_stale_shm();
  ClientLog listener(log);
  auto* f = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* dp = f->create_participant(static_cast<dds::DomainId_t>(opt.domain_id), q,
                                                     &listener, dds::StatusMask::none());
  if (!dp) {
    log << "fjr discovery-server: cannot listen on " << opt.listen
        << " (address not on this host, or the port is taken)\n";
    return exit_code::usage;
  }
  std::ostringstream prefix;
  prefix << q.wire_protocol().prefix;
  log << "fjr discovery-server: listening on " << opt.listen << " (udpv4), domain " << opt.domain_id
      << ", server id " << opt.server_id << " (GUID prefix " << prefix.str() << "), pid "
      << getpid() << "; SIGINT/SIGTERM stop it\n"
      << std::flush;
  while (!stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  dp->delete_contained_entities();
  f->delete_participant(dp);
  log << "fjr discovery-server: stopped\n";
  return exit_code::ok;
}

}  // namespace fjr
