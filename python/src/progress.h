#pragma once
// Progress callbacks from jobs that run without the GIL. The callback takes the GIL back, and so
// does Python's Ctrl-C check, so a KeyboardInterrupt (or an exception the callback raises) stops
// the job; it is raised once the job has returned.
#include <pybind11/pybind11.h>

#include <exception>
#include <type_traits>
#include <utility>

namespace vklabel::python {

namespace py = pybind11;

// Called on the job's thread without the GIL. Returns false once the job must stop; the reason
// (a Python exception) is kept for rethrow().
class PythonProgress {
 public:
  explicit PythonProgress(py::object callback) : callback_(std::move(callback)) {}

  template <typename... Args>
  bool operator()(Args&&... args) {
    if (error_) return false;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callback_.is_none()) callback_(std::forward<Args>(args)...);
      return true;
    } catch (...) {
      error_ = std::current_exception();
      return false;
    }
  }
  // With the GIL held.
  void rethrow() {
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  py::object callback_;
  std::exception_ptr error_;
};

// Runs job() without the GIL, then (with the GIL held again) raises what stopped it, if anything.
template <typename Job>
std::invoke_result_t<Job&> runWithoutGil(PythonProgress& progress, Job&& job) {
  std::invoke_result_t<Job&> result;
  {
    py::gil_scoped_release release;
    result = job();
  }
  progress.rethrow();
  return result;
}

}  // namespace vklabel::python
