#pragma once
// Errors for bad input and failed system calls. The message is one line that names the file,
// the line or frame, and what was wrong; the CLI prints it and exits non-zero. Per-frame
// outcomes (tracking lost, map full) are values, not exceptions.
#include <sstream>
#include <stdexcept>
#include <string>

namespace vklabel {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Builds an Error message with stream syntax: throw VKL_ERROR() << path << ":" << line << ": ...";
class ErrorBuilder {
 public:
  template <typename T>
  ErrorBuilder& operator<<(const T& v) {
    os_ << v;
    return *this;
  }
  operator Error() const { return Error(os_.str()); }  // NOLINT: implicit by design
  [[noreturn]] void raise() const { throw Error(os_.str()); }

 private:
  std::ostringstream os_;
};

// Usage: VKL_CHECK(cond) << "what went wrong";  -- throws vklabel::Error when cond is false.
struct CheckRaiser {
  [[noreturn]] void operator&(const ErrorBuilder& b) const { b.raise(); }
};

}  // namespace vklabel

#define VKL_CHECK(cond) \
  if (cond) {           \
  } else                \
    ::vklabel::CheckRaiser{} & ::vklabel::ErrorBuilder()

#define VKL_FAIL() ::vklabel::CheckRaiser{} & ::vklabel::ErrorBuilder()
