// The env server's contract (GetSpec, Reset, Step, StepBatch) as a C++ interface, for a client
// in the same process as the server: a trainer nodelet loaded into the nodelet manager that also
// holds the env server nodelet calls the server through this handle, with the services' own
// request and response types and status codes, and no serialisation or TCP round trip.
//
// The services stay the contract for every other client; a handle answers exactly what the
// service of the same name answers (the env server's service callbacks are these methods).
// Each method returns false only when the server cannot answer at all (as a failed service call).
// `caller` names the client (its node name, as a service call's callerid does): the server lends
// its slots to one client at a time.
// A server that has handles looked up by name registers itself in cemsac_common's in-process
// registry (cemsac_common/in_process.hpp) under its namespace (for example "/env").
#pragma once

#include <string>

#include <cemsac_msgs/GetSpec.h>
#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/Step.h>
#include <cemsac_msgs/StepBatch.h>

namespace cemsac_msgs {

class EnvServerHandle {
 public:
  // the registry's kind of this interface: a server and a client built against different
  // versions of it do not meet
  static constexpr const char* kKind = "cemsac_msgs::EnvServerHandle/1";

  virtual ~EnvServerHandle() = default;
  virtual bool getSpec(const GetSpec::Request& req, GetSpec::Response& res) = 0;
  virtual bool reset(const std::string& caller, const Reset::Request& req, Reset::Response& res) = 0;
  virtual bool step(const std::string& caller, const Step::Request& req, Step::Response& res) = 0;
  virtual bool stepBatch(const std::string& caller, const StepBatch::Request& req, StepBatch::Response& res) = 0;
};

}  // namespace cemsac_msgs
