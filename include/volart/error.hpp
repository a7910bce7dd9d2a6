// The one error hierarchy of volart. Every failure a user can cause or meet (bad arguments, bad
// files, a missing device feature, an OpenCL failure, a kernel that does not build) is one of
// these, with a message that names the problem. Raw OpenCL errors never escape the library.
#pragma once

#include <stdexcept>
#include <string>

namespace volart {

class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A parameter or input that cannot be right; thrown before any device work is enqueued.
class InvalidArgument : public Error {
  public:
    using Error::Error;
};

// Something valid that this build or this device does not support.
class Unsupported : public Error {
  public:
    using Error::Error;
};

// A file that cannot be read or written, or whose content is malformed. The message names the file
// and, where it applies, the field or byte offset.
class IoError : public Error {
  public:
    using Error::Error;
};

// A failed OpenCL call: `call` is the API function, `status` the OpenCL status code.
class OpenCLError : public Error {
  public:
    OpenCLError(const std::string& call, int status, const std::string& detail = {});
    const std::string& call() const { return call_; }
    int status() const { return status_; }

  private:
    std::string call_;
    int status_;
};

// A kernel that failed to compile: names the kernel file, device and options, and carries the log.
class BuildError : public Error {
  public:
    BuildError(const std::string& program, const std::string& device, const std::string& options,
               const std::string& log);
    const std::string& program() const { return program_; }
    const std::string& log() const { return log_; }

  private:
    std::string program_;
    std::string log_;
};

// The name of an OpenCL status code, e.g. "CL_OUT_OF_RESOURCES".
const char* OpenCLStatusName(int status);

}  // namespace volart
