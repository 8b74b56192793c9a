#pragma once
//! \file helper_thread.hpp
//! \brief A thread for work beside the caller's, started on another CPU than the caller's.
//!
//! Linux puts a new thread on its parent's CPU and can leave it waiting there while the parent runs:
//! on a 2-core virtual machine a new thread first ran 0.7 to 3.5 ms after its creation in 8 of 12
//! trials, against 0.1 to 0.3 ms when it was created on the other core. A HelperThread is created
//! with the CPUs the process may use less the caller's current one, and then takes back all of
//! them, so it starts at once on an idle core and is never pinned. With one CPU allowed (or outside
//! Linux, where the affinity calls do not exist) it is an ordinary thread.

#include <pthread.h>
#if defined(__linux__)
#include <sched.h>
#endif

#include <exception>
#include <functional>

namespace grindforce::sim {

//! A joinable thread running one piece of work, started on another CPU than its creator's.
class HelperThread {
 public:
  //! Starts `work` on the new thread; throws std::system_error when no thread can be created.
  explicit HelperThread(std::function<void()> work);
  //! Joins the thread if join() was not called (an exception of the work is then dropped).
  ~HelperThread();
  //! Not copyable.
  HelperThread(const HelperThread&) = delete;
  //! Not assignable.
  HelperThread& operator=(const HelperThread&) = delete;
  //! Waits for the work to end; rethrows the exception it ended with, if any. A second call does
  //! nothing.
  void join();

 private:
  //! The thread's entry: the full affinity back, then the work.
  static void* run(void* self) noexcept;

  std::function<void()> work_;  //!< what the thread does
  std::exception_ptr error_;    //!< what the work threw
  pthread_t thread_{};          //!< the thread
  bool joinable_{false};        //!< created and not joined yet
  bool restore_{false};         //!< the thread was created with a narrower affinity than allowed_
#if defined(__linux__)
  cpu_set_t allowed_{};  //!< the CPUs the creating thread may use, which the new one takes back
#endif
};

}  // namespace grindforce::sim
