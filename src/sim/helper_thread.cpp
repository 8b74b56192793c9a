#include "grindforce/sim/helper_thread.hpp"

#include <cerrno>
#include <system_error>
#include <utility>

namespace grindforce::sim {

HelperThread::HelperThread(std::function<void()> work) : work_(std::move(work)) {
  pthread_attr_t attr;
  if (const int e = ::pthread_attr_init(&attr); e != 0) throw std::system_error(e, std::generic_category(), "thread");
#if defined(__linux__)
  // the CPUs allowed, less the one this thread runs on, when another one is left
  CPU_ZERO(&allowed_);
  const int here = ::sched_getcpu();
  if (::sched_getaffinity(0, sizeof allowed_, &allowed_) == 0 && here >= 0 && CPU_ISSET(here, &allowed_) &&
      CPU_COUNT(&allowed_) > 1) {
    cpu_set_t others = allowed_;
    CPU_CLR(here, &others);
    restore_ = ::pthread_attr_setaffinity_np(&attr, sizeof others, &others) == 0;
  }
#endif
  // the thread, which takes all of allowed_ back as it starts
  const int e = ::pthread_create(&thread_, &attr, &HelperThread::run, this);
  ::pthread_attr_destroy(&attr);
  if (e != 0) throw std::system_error(e, std::generic_category(), "thread");
  joinable_ = true;
}

HelperThread::~HelperThread() {
  if (joinable_) ::pthread_join(thread_, nullptr);
}

void HelperThread::join() {
  if (!joinable_) return;
  ::pthread_join(thread_, nullptr);
  joinable_ = false;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void* HelperThread::run(void* self) noexcept {
  auto* h = static_cast<HelperThread*>(self);
#if defined(__linux__)
  if (h->restore_) (void)::pthread_setaffinity_np(::pthread_self(), sizeof h->allowed_, &h->allowed_);
#endif
  try {
    h->work_();
  } catch (...) {
    h->error_ = std::current_exception();
  }
  return nullptr;
}

}  // namespace grindforce::sim
