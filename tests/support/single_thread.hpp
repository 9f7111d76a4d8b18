#pragma once

#include <omp.h>

namespace hfdem::test {

// Step-heavy tests of tiny systems run on one thread: with two test processes on two
// cores (ctest -j2), every OpenMP parallel region of a few-particle step can cost a
// scheduler time slice, and a test of a second takes minutes. The engine's results do
// not depend on the thread count (MechanicsValidation.OneAndTwoThreadsBitIdentical).
class SingleThread {
  public:
    SingleThread() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
    ~SingleThread() { omp_set_num_threads(saved_); }
    SingleThread(const SingleThread&) = delete;
    SingleThread& operator=(const SingleThread&) = delete;

  private:
    int saved_;
};

} // namespace hfdem::test
